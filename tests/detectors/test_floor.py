"""The floor: found from high, steep, low and cluttered cameras; carried over frames, refitted."""

from __future__ import annotations

import numpy as np
import pytest
from family_scenes import desk_rows, missing_fraction, near_sofa, person, render

from peoplepose.detectors import geometry as geo
from peoplepose.detectors import make_detector
from peoplepose.detectors.floor import CARRIED, FITTED, NONE, FloorTracker
from peoplepose.detectors.ground import GroundPlane
from peoplepose.frame import Frame
from peoplepose.metrics.tables import frame_row
from peoplepose.synth.bodies import Activity
from peoplepose.synth.furniture import office_desk
from peoplepose.synth.materials import Material
from peoplepose.synth.meshes import Surface, box


def _assert_floor(plane: GroundPlane | None, height_m: float, pitch_deg: float) -> None:
    assert plane is not None and plane.found
    assert plane.camera_height_m == pytest.approx(height_m, abs=0.03)
    assert plane.tilt_deg == pytest.approx(abs(pitch_deg), abs=1.5)


@pytest.mark.parametrize(("height_m", "pitch_deg"), [(2.3, -30.0), (2.3, -38.0), (2.8, -45.0)])
def test_the_floor_of_a_high_camera_pitched_steeply_down(height_m: float, pitch_deg: float) -> None:
    frame = render([person(1, 0.5, 3.0)], height_m, pitch_deg)[0]
    _assert_floor(geo.ground_plane(frame), height_m, pitch_deg)


def test_the_floor_under_rows_of_desks_is_the_floor_not_the_desk_tops() -> None:
    people = [person(1, -1.0, 2.5, Activity.SIT), person(2, 1.0, 3.4, Activity.SIT)]
    frame = render(people, 2.3, -30.0, desk_rows(3, 1.6))[0]
    _assert_floor(geo.ground_plane(frame), 2.3, -30.0)


def _office_rows(first_y: float, rows: int = 3) -> list:
    """Rows of office desks (0.74 m, front panels), two a row, 1.5 m apart, from ``first_y``."""
    return [
        piece
        for r in range(rows)
        for x in (-0.75, 0.75)
        for piece in office_desk(x, first_y + 1.5 * r, x)
    ]


@pytest.mark.parametrize(("height_m", "pitch_deg"), [(1.3, 0.0), (1.5, -10.0)])
def test_the_floor_hidden_by_a_desk_in_front_is_found_below_the_desk_tops(
    height_m: float, pitch_deg: float
) -> None:
    # the desk tops fill the lower image; the floor shows only between legs and panels
    people = [person(1, -0.75, 1.6, Activity.SIT), person(2, 0.75, 3.1, Activity.SIT)]
    frame = render(people, height_m, pitch_deg, _office_rows(1.0))[0]
    plane = geo.ground_plane(frame)
    _assert_floor(plane, height_m, pitch_deg)
    assert plane is not None
    heights = plane.height_image(frame)[240:]
    with np.errstate(invalid="ignore"):  # the desk tops outnumber what is seen of the floor
        assert np.sum(np.abs(heights - 0.74) < 0.03) > 2 * np.sum(np.abs(heights) < 0.03)
    assert 0 < plane.inlier_fraction < 0.1


def test_the_floor_seen_in_a_strip_below_a_wall_that_fills_the_lower_image() -> None:
    # a plane at 60 deg to the wall cuts a band of it that outvotes the floor strip
    wall = Surface(0, Material.WALL, (0.8, 0.8, 0.8))
    extra = [(box((8.0, 0.1, 2.8), (0.0, 4.05, 1.4)), wall)]
    frame = render([person(1, 0.5, 3.8)], 1.0, 8.0, extra)[0]
    _assert_floor(geo.ground_plane(frame), 1.0, 8.0)


def test_the_floor_of_a_living_room_with_40_percent_of_the_depth_missing() -> None:
    frame = render([person(1, 0.6, 2.1)], 1.0, -5.0, near_sofa(0.08, 1.0), room_m=(5.5, 6.5))[0]
    assert missing_fraction(frame) >= 0.4
    _assert_floor(geo.ground_plane(frame), 1.0, -5.0)


def test_the_floor_of_a_small_robot_at_0_3_m_looking_up() -> None:
    frame = render([person(1, 0.3, 2.0), person(2, -1.0, 3.5)], 0.3, 10.0)[0]
    _assert_floor(geo.ground_plane(frame), 0.3, 10.0)
    found = make_detector("tabletop", hold_floor=True).detect(frame)
    assert found.floor == FITTED and len(found) == 2


def _without_depth_below(frame: Frame, row: int) -> Frame:
    assert frame.depth is not None
    depth = frame.depth.copy()
    depth[row:] = np.nan
    return Frame(frame.rgb, depth, frame.camera, stamp_ns=frame.stamp_ns + 1, index=frame.index + 1)


def test_the_floor_is_carried_while_it_fits_and_refitted_when_the_camera_moves() -> None:
    level = render([person(1, 0.4, 2.5)], 1.2, 0.0, frames=2)
    raised = render([person(1, 0.4, 2.5)], 1.5, 0.0)[0]
    tracker = FloorTracker()
    first = tracker.floor(level[0])
    assert first.source == FITTED and first.plane is not None
    assert tracker.floor(level[1]).source == CARRIED  # the same floor still fits
    hidden = _without_depth_below(level[1], 250)  # too little floor left to fit one
    assert geo.ground_plane(hidden) is None
    held = tracker.floor(hidden)
    assert held.source == CARRIED and held.plane is first.plane
    moved = tracker.floor(raised)  # the floor is now 0.3 m below the carried one
    assert moved.source == FITTED and moved.plane is not None
    assert moved.plane.camera_height_m == pytest.approx(1.5, abs=0.03)
    tracker.reset()  # a new recording: nothing to carry
    assert tracker.floor(_without_depth_below(level[1], 250)).source == NONE


def test_each_detector_and_the_frames_table_say_how_the_floor_was_obtained() -> None:
    frames = render([person(1, 0.4, 2.5)], 1.2, 0.0, frames=2)
    for name, params in (("tabletop", {}), ("ppm", {}), ("fusion", None)):
        held = make_detector(name, **({} if params is None else {"hold_floor": True}))
        assert [held.detect(frame).floor for frame in frames] == [FITTED, CARRIED], name
        if params is not None:  # by default a fit per frame, as the paper
            alone = make_detector(name, **params)
            assert [alone.detect(frame).floor for frame in frames] == [FITTED, FITTED], name
    people = make_detector("tabletop").detect(frames[0])
    row = frame_row("rec", 0, 0, "tabletop", people, None, 1.0, None)
    assert row["floor"] == FITTED
    assert make_detector("multimask").detect(frames[0]).floor is None
