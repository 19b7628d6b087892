"""The floor from tf: taken over a fit when a detector is told to, carried when tf stops,
written to the frames table and counted in the report."""

from __future__ import annotations

import dataclasses

import numpy as np
import pyarrow as pa
import pytest
from family_scenes import desk_rows, person, render

from peoplepose.detectors import make_detector
from peoplepose.detectors.floor import CARRIED, FITTED, TF, FloorTracker
from peoplepose.frame import FloorPlane, Frame
from peoplepose.metrics.report.sections import floor_section
from peoplepose.metrics.tables import frame_row
from peoplepose.synth.bodies import Activity
from peoplepose.synth.layout import CameraPose


def _with_tf(frame: Frame, height_m: float, pitch_deg: float) -> Frame:
    rotation, _ = CameraPose(height_m, np.radians(pitch_deg)).world_to_camera()
    normal = tuple(float(v) for v in rotation[:, 2])
    plane = FloorPlane((normal[0], normal[1], normal[2]), height_m, "base_footprint")
    return dataclasses.replace(frame, tf_floor=plane, cache={})


def test_a_tracker_told_to_takes_the_tf_floor_over_its_own_fit() -> None:
    people = [person(1, -1.0, 2.5, Activity.SIT), person(2, 1.0, 3.4, Activity.SIT)]
    frames = [_with_tf(f, 2.3, -30.0) for f in render(people, 2.3, -30.0, desk_rows(3, 1.6), 2)]
    tracker = FloorTracker(from_tf=True)
    floor = tracker.floor(frames[0])
    assert floor.source == TF and floor.plane is not None
    assert floor.plane.normal == frames[0].tf_floor.normal  # type: ignore[union-attr]
    assert floor.plane.camera_height_m == 2.3 and floor.plane.found
    assert 0.05 < floor.plane.inlier_fraction < 1.0  # the floor between the desks lies on it
    assert FloorTracker().floor(frames[0]).source == FITTED  # not told: the fit
    assert FloorTracker(from_tf=True).floor(frames[0]).plane is floor.plane  # counted once
    stopped = dataclasses.replace(frames[1], tf_floor=None, cache={})
    held = tracker.floor(stopped)  # tf stops: the tf floor is carried while it fits
    assert held.source == CARRIED and held.plane is floor.plane


def test_fusion_takes_tf_by_default_tabletop_and_ppm_by_option_and_the_table_says_so() -> None:
    frame = _with_tf(render([person(1, 0.4, 2.5)], 1.2, 0.0)[0], 1.2, 0.0)
    assert make_detector("fusion").detect(frame).floor == TF
    assert make_detector("fusion", floor_from_tf=False).detect(frame).floor == FITTED
    for name in ("tabletop", "ppm"):
        assert make_detector(name).detect(frame).floor == FITTED, name  # the paper's fit
        people = make_detector(name, floor_from_tf=True).detect(frame)
        assert people.floor == TF, name
        assert frame_row("rec", 0, 0, name, people, None, 1.0, None)["floor"] == TF


def test_the_report_counts_the_frames_that_got_their_floor_from_tf() -> None:
    frames = pa.table(
        {
            "method": ["fusion", "fusion", "fusion", "ppm", "ppm", "ppm"],
            "floor": ["tf", "tf", "carried", "fitted", "fitted", "none"],
        }
    )
    text = "\n".join(floor_section(frames, ["ppm", "fusion"]))
    assert "| tf | 0 | 2 |" in text
    assert "| fitted | 2 | 0 |" in text and "| carried | 0 | 1 |" in text
    assert text.index("| tf |") < text.index("| fitted |")


@pytest.mark.parametrize("name", ["tabletop", "ppm", "fusion"])
def test_the_option_is_named_with_its_default(name: str) -> None:
    assert make_detector(name).params.floor_from_tf is (name == "fusion")  # type: ignore[attr-defined]
