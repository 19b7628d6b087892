"""hog: Dalal-Triggs HOG people checked with depth (detector, banded pyramid scan)."""

from peoplepose.detectors.hog.detector import HogDetector, HogParams

__all__ = ["HogDetector", "HogParams"]
