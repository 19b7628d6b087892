"""peoplepose: people detection in RGB-D robot recordings."""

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

__version__ = "0.1.0"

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
]
