"""The five people detectors of Ramey et al. (2017) behind one interface."""

from peoplepose.detectors.base import (
    REGISTRY,
    Detector,
    DetectorSpec,
    available_detectors,
    describe_detectors,
    make_detector,
)
from peoplepose.detectors.config import load_config

__all__ = [
    "REGISTRY",
    "Detector",
    "DetectorSpec",
    "available_detectors",
    "describe_detectors",
    "load_config",
    "make_detector",
]
