"""peoplepose: people detection in RGB-D robot recordings."""

from typing import TYPE_CHECKING

from peoplepose.errors import (
    DecodeError,
    DetectorError,
    OutputError,
    ParameterError,
    PeopleposeError,
    RecordingError,
    StreamError,
)
from peoplepose.frame import CameraModel, Frame
from peoplepose.people import PeoplePose, PeoplePoseList

if TYPE_CHECKING:
    from peoplepose.detectors import make_detector
    from peoplepose.io.recording import open_recording

__version__ = "0.1.0"

_LAZY = {
    "open_recording": "peoplepose.io.recording",
    "make_detector": "peoplepose.detectors",
}


def __getattr__(name: str) -> object:
    """Import the heavy parts (readers, detectors) only when first used (typed above for mypy)."""
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    msg = f"module 'peoplepose' has no attribute {name!r}"
    raise AttributeError(msg)


__all__ = [
    "CameraModel",
    "DecodeError",
    "DetectorError",
    "Frame",
    "OutputError",
    "ParameterError",
    "PeoplePose",
    "PeoplePoseList",
    "PeopleposeError",
    "RecordingError",
    "StreamError",
    "__version__",
    "make_detector",
    "open_recording",
]
