"""PeoplePose / PeoplePoseList: the in-memory results every detector returns."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

NO_RECOGNITION_MADE = "NOREC"
RECOGNITION_FAILED = "RECFAIL"


@dataclass
class PeoplePose:
    """One person seen in one frame.

    ``position`` is metres in the camera optical frame (x right, y down, z forward).
    The crops ``rgb`` (HxWx3 uint8), ``depth`` (HxW float32 metres) and ``user``
    (HxW uint8, >0 = person) share one size and sit at ``offset_x, offset_y`` in the
    full image. Raises ValueError when ``confidence`` is not in 0..1 (NaN included) or the
    crops differ in size.
    """

    position: tuple[float, float, float]
    confidence: float = 1.0
    std_dev: float = 0.0
    orientation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    rgb: npt.NDArray[np.uint8] | None = None
    depth: npt.NDArray[np.float32] | None = None
    user: npt.NDArray[np.uint8] | None = None
    offset_x: int = 0
    offset_y: int = 0
    attributes: dict[str, str] = field(default_factory=dict)
    person_name: str = NO_RECOGNITION_MADE

    def __post_init__(self) -> None:
        self.position = (float(self.position[0]), float(self.position[1]), float(self.position[2]))
        if not 0.0 <= self.confidence <= 1.0:  # NaN fails the comparison too
            msg = f"confidence must be in 0..1, but got {self.confidence}"
            raise ValueError(msg)
        if self.rgb is None and self.depth is None and self.user is None:
            return
        shapes = {
            n: a.shape[:2]
            for n, a in (("rgb", self.rgb), ("depth", self.depth), ("user", self.user))
            if a is not None
        }
        if len(set(shapes.values())) > 1:
            msg = f"rgb, depth and user crops must share one size, but got {shapes}"
            raise ValueError(msg)

    @property
    def bbox(self) -> tuple[int, int, int, int]:
        """(x, y, w, h) of the crops in the full image; (0, 0, 0, 0) without crops."""
        for crop in (self.user, self.depth, self.rgb):
            if crop is not None:
                return self.offset_x, self.offset_y, int(crop.shape[1]), int(crop.shape[0])
        return 0, 0, 0, 0

    @property
    def mask_pixels(self) -> int:
        """Number of pixels in the user mask (0 without a mask)."""
        return 0 if self.user is None else int(np.count_nonzero(self.user))


@dataclass
class PeoplePoseList:
    """The people one method found in one frame.

    ``available`` is False when the method could not run on the frame (a stream it
    needs was missing): scoring then counts the frame as "not run", not as "nobody".
    ``floor`` says how the method got the frame's floor (``tf``: from the recording's
    transforms, ``fitted``, ``carried`` from earlier frames, ``none``), None for a method
    that uses no floor.
    """

    method: str
    poses: list[PeoplePose] = field(default_factory=list)
    stamp_ns: int = 0
    frame_id: str = "camera"
    available: bool = True
    floor: str | None = None

    def __len__(self) -> int:
        return len(self.poses)

    def positions(self) -> npt.NDArray[np.float64]:
        """Positions as an (N, 3) array."""
        if not self.poses:
            return np.zeros((0, 3))
        return np.array([p.position for p in self.poses], dtype=np.float64)
