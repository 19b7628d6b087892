"""face: Viola-Jones frontal faces checked with depth (detector, depth ROI, body below)."""

from peoplepose.detectors.face.detector import FaceDetector, FaceParams

__all__ = ["FaceDetector", "FaceParams"]
