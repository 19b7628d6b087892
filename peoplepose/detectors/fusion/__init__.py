"""fusion: the base detectors combined by domain and reliability, with tracks.

Modules: detector (the cascade), params, domain (where each source can see), groups (hits
of one frame), depth (shared depth work), rgb (hog and face on proposals), tracking (Kalman
tracks), tracked (the poses reported of tracks).
"""

from peoplepose.detectors.fusion.detector import FusionDetector
from peoplepose.detectors.fusion.params import FusionParams

__all__ = ["FusionDetector", "FusionParams"]
