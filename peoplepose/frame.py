"""One synchronised RGB-D frame and the pinhole camera model behind it."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    from peoplepose.people import PeoplePoseList

KINECT_FX = 525.0
KINECT_FY = 525.0
KINECT_CX = 319.5
KINECT_CY = 239.5


@dataclass(frozen=True)
class CameraModel:
    """Pinhole intrinsics of the depth camera (pixels), and the image size."""

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int

    @classmethod
    def kinect_default(cls, width: int = 640, height: int = 480) -> CameraModel:
        """The Kinect v1 defaults (525, 525, 319.5, 239.5), scaled to the image size."""
        sx, sy = width / 640.0, height / 480.0
        return cls(
            KINECT_FX * sx,
            KINECT_FY * sy,
            (KINECT_CX + 0.5) * sx - 0.5,
            (KINECT_CY + 0.5) * sy - 0.5,
            width,
            height,
        )

    @cached_property
    def rays(self) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
        """Per-pixel (x/z, y/z) ray slopes, shape (H, W) each, computed once per camera."""
        u = (np.arange(self.width, dtype=np.float32) - np.float32(self.cx)) / np.float32(self.fx)
        v = (np.arange(self.height, dtype=np.float32) - np.float32(self.cy)) / np.float32(self.fy)
        ray_x = np.broadcast_to(u[None, :], (self.height, self.width))
        ray_y = np.broadcast_to(v[:, None], (self.height, self.width))
        return ray_x, ray_y

    def project(self, xyz: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Camera-frame points (N, 3) in metres to pixel coordinates (N, 2)."""
        pts = np.atleast_2d(np.asarray(xyz, dtype=np.float64))
        z = pts[:, 2]
        return np.stack([pts[:, 0] * self.fx / z + self.cx, pts[:, 1] * self.fy / z + self.cy], 1)


@dataclass(frozen=True)
class FloorPlane:
    """The floor in the depth camera's optical frame (REP 103: x right, y down, z forward),
    from the recording's tf: unit ``normal`` pointing up, ``offset_m`` so that
    ``normal . p + offset_m`` is a point's height above the floor in metres (the camera's
    height at p = 0); ``base_frame`` is the tf frame whose z = 0 plane it is."""

    normal: tuple[float, float, float]
    offset_m: float
    base_frame: str


@dataclass
class Frame:
    """Synchronised RGB-D data at one instant.

    ``rgb`` is HxWx3 uint8 in RGB order, ``depth`` HxW float32 metres with NaN where there
    is no reading, ``labels`` an HxW user multimask (0 = nobody, k = person k). Any stream
    missing at this instant is None. ``ground_truth`` holds exact people positions when the
    recording carries them (synthetic recordings). ``log_time_ns`` is when the depth message
    was logged (None for frames not read from a recording). ``tf_floor`` is the floor the
    recording's tf gives at this instant (its transforms chained from ``frame_id`` to a base
    frame, see ``peoplepose.io.transforms``), None where it has none. Arrays read from a recording
    may be read-only views of the message data; copy one before changing it. Raises
    ValueError when an array's size differs from the camera model's, or rgb is not HxWx3
    uint8, or depth not float32.
    """

    rgb: npt.NDArray[np.uint8] | None
    depth: npt.NDArray[np.float32] | None
    camera: CameraModel
    labels: npt.NDArray[np.integer] | None = None
    stamp_ns: int = 0
    frame_id: str = "camera"
    index: int = 0
    ground_truth: PeoplePoseList | None = None
    log_time_ns: int | None = None
    tf_floor: FloorPlane | None = None
    cache: dict[str, object] = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        shape = (self.camera.height, self.camera.width)
        for name in ("rgb", "depth", "labels"):
            array = getattr(self, name)
            if array is not None and array.shape[:2] != shape:
                msg = f"{name} must have shape {shape} like the camera model, but got {array.shape}"
                raise ValueError(msg)
        if self.rgb is not None and (self.rgb.ndim != 3 or self.rgb.shape[2] != 3):
            msg = f"rgb must be HxWx3, but got shape {self.rgb.shape}"
            raise ValueError(msg)
        if self.rgb is not None and self.rgb.dtype != np.uint8:
            msg = f"rgb must be uint8, but got {self.rgb.dtype}"
            raise ValueError(msg)
        if self.depth is not None and self.depth.dtype != np.float32:
            msg = f"depth must be float32 metres, but got {self.depth.dtype}"
            raise ValueError(msg)

    @property
    def shape(self) -> tuple[int, int]:
        """(height, width) of the frame."""
        return self.camera.height, self.camera.width

    def points(self) -> npt.NDArray[np.float32]:
        """Camera-frame 3-D points, HxWx3 float32 metres (NaN where no depth); cached. Raises
        ValueError when the frame has no depth."""
        cached = self.cache.get("points")
        if cached is None:
            if self.depth is None:
                msg = "frame has no depth"
                raise ValueError(msg)
            ray_x, ray_y = self.camera.rays
            cached = np.stack([ray_x * self.depth, ray_y * self.depth, self.depth], axis=-1)
            self.cache["points"] = cached
        assert isinstance(cached, np.ndarray)
        return cached
