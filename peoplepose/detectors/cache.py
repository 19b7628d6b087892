"""The detectors' per-frame cache: work several detectors share on one frame, typed.

One :class:`FrameCache` rides on each frame (in ``frame.cache``, under one key); the
detectors read and fill its fields, so reprojections, depth edges and the floor are computed
once per frame whatever the number of detectors that need them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from peoplepose.frame import Frame

if TYPE_CHECKING:
    from peoplepose.detectors.floor import Floor
    from peoplepose.detectors.ground import FloorSettings, GroundPlane

CACHE_KEY = "peoplepose.detectors"
Canny = tuple[float, float]


@dataclass
class FrameCache:
    """What the detectors computed on one frame.

    ``points``: reprojections by pixel step (step > 1); ``free`` and ``free_labels``: the
    depth-Canny non-edge area and its components, by thresholds; ``planes``: the ground plane
    fitted with each floor setting (None: no floor seen); ``floors``: by setting, the floor
    the first detector holding one over the recording settled on for this frame; ``tf_planes``:
    by setting, the frame's floor from tf with its inliers counted; ``heights``: each pixel's
    height over a plane, by the plane's normal and offset; ``forward``: each pixel's distance
    along a plane's forward axis, by its normal.
    """

    points: dict[int, npt.NDArray[np.float32]] = field(default_factory=dict)
    free: dict[Canny, npt.NDArray[np.uint8]] = field(default_factory=dict)
    free_labels: dict[Canny, npt.NDArray[np.int32]] = field(default_factory=dict)
    planes: dict[FloorSettings, GroundPlane | None] = field(default_factory=dict)
    floors: dict[FloorSettings, Floor] = field(default_factory=dict)
    tf_planes: dict[FloorSettings, GroundPlane] = field(default_factory=dict)
    heights: dict[tuple[tuple[float, float, float], float], npt.NDArray[np.float32]] = field(
        default_factory=dict
    )
    forward: dict[tuple[float, float, float], npt.NDArray[np.float32]] = field(default_factory=dict)


def cache_of(frame: Frame) -> FrameCache:
    """The frame's detector cache, created on first use."""
    cache = frame.cache.get(CACHE_KEY)
    if not isinstance(cache, FrameCache):
        cache = FrameCache()
        frame.cache[CACHE_KEY] = cache
    return cache
