"""Building PeoplePose results from a full-image mask: crops, offsets and attributes."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable

import numpy as np
import numpy.typing as npt

from peoplepose.frame import Frame
from peoplepose.people import PeoplePose, PeoplePoseList

Box = tuple[int, int, int, int]


def unavailable(name: str, frame: Frame) -> PeoplePoseList:
    """The result of a detector that could not run on the frame (a stream it needs is missing)."""
    return PeoplePoseList(
        method=name, available=False, stamp_ns=frame.stamp_ns, frame_id=frame.frame_id
    )


def missing_stream(frame: Frame, requires: frozenset[str]) -> bool:
    """True when one of the streams in ``requires`` is None in the frame."""
    return any(getattr(frame, stream) is None for stream in requires)


def confirmed(
    name: str,
    frame: Frame,
    found: Iterable[tuple[Box, float]],
    check: Callable[[Frame, Box, float], PeoplePose | None],
) -> PeoplePoseList:
    """Detector ``name``'s people: the image boxes ``found`` (x, y, w, h and a weight) that
    ``check`` confirms in the frame's depth, in their order."""
    out = PeoplePoseList(name, stamp_ns=frame.stamp_ns, frame_id=frame.frame_id)
    for box, weight in found:
        pose = check(frame, box, weight)
        if pose is not None:
            out.poses.append(pose)
    return out


class BoxConfirmingDetector(ABC):
    """Base of the detectors that find boxes in the image and confirm each in the depth."""

    name: str
    requires: frozenset[str]

    def detect(self, frame: Frame) -> PeoplePoseList:
        """The frame's image boxes that the depth confirms, in their order."""
        if missing_stream(frame, self.requires):
            return unavailable(self.name, frame)
        return confirmed(self.name, frame, self.image_boxes(frame), self.confirm)

    @abstractmethod
    def image_boxes(self, frame: Frame) -> list[tuple[Box, float]]:
        """The boxes (x, y, w, h in the full image) found in the frame and their weights."""

    @abstractmethod
    def confirm(self, frame: Frame, box: Box, weight: float) -> PeoplePose | None:
        """The person the depth confirms in ``box``, or None."""


def pose_from_mask(
    frame: Frame,
    mask: npt.NDArray[np.bool_],
    position: npt.ArrayLike,
    confidence: float,
    attributes: dict[str, str] | None = None,
    bbox: tuple[int, int, int, int] | None = None,
) -> PeoplePose:
    """A PeoplePose with the user mask, rgb and depth cropped to the mask's bounding box.

    ``mask`` is full-image (HxW bool) or, with ``bbox = (x, y, w, h)``, already the crop.
    """
    if bbox is None:  # the rows, then the columns of those rows, that hold mask pixels
        rows = np.flatnonzero(mask.any(axis=1))
        if len(rows) == 0:
            x0 = y0 = 0
            crop = np.zeros((0, 0), np.bool_)
        else:
            y0, y1 = int(rows[0]), int(rows[-1]) + 1
            cols = np.flatnonzero(mask[y0:y1].any(axis=0))
            x0 = int(cols[0])
            crop = mask[y0:y1, x0 : int(cols[-1]) + 1]
    else:
        x0, y0, w, h = bbox
        crop = mask if mask.shape == (h, w) else mask[y0 : y0 + h, x0 : x0 + w]
    h, w = crop.shape
    pos = np.asarray(position, np.float64)
    return PeoplePose(
        position=(float(pos[0]), float(pos[1]), float(pos[2])),
        confidence=min(max(float(confidence), 0.0), 1.0),  # np.clip's, without its call cost
        rgb=None if frame.rgb is None else frame.rgb[y0 : y0 + h, x0 : x0 + w].copy(),
        depth=None if frame.depth is None else frame.depth[y0 : y0 + h, x0 : x0 + w].copy(),
        user=np.where(crop, np.uint8(255), np.uint8(0)),
        offset_x=x0,
        offset_y=y0,
        attributes=dict(attributes or {}),
    )


def fmt(value: float) -> str:
    """A float attribute value as text, centimetre precision."""
    return f"{value:.2f}"
