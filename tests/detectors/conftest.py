"""Fixtures of the detector tests."""

from __future__ import annotations

import pytest
from detector_scenes import box_scene

from peoplepose.frame import Frame


@pytest.fixture
def scene() -> Frame:
    """The synthetic scene with one person."""
    return box_scene()
