"""Rendered frames: labels match the truth, scenes do what they say, depth is Kinect-like."""

from __future__ import annotations

import numpy as np
import pytest

from peoplepose import Frame
from peoplepose.synth import SCENES, render_frames, synth_frame
from peoplepose.synth.kinect import kinect_depth, projector_shadow
from peoplepose.synth.preview import preview


@pytest.mark.parametrize("scene", ["lab", "crowd", "living_room", "low_robot"])
def test_label_median_lies_near_the_ground_truth_centre(scene: str) -> None:
    checked = 0
    for synth in render_frames(scene, 3, seed=2, width=320, height=240):
        frame = synth.to_frame()
        points = frame.points()
        for pid, centre, visible in zip(
            synth.ids, synth.positions, synth.visible_fraction, strict=True
        ):
            mask = (frame.labels == pid) & np.isfinite(points[..., 2])
            if visible < 0.6 or mask.sum() < 200:
                continue
            median = np.median(points[mask], axis=0)
            assert np.linalg.norm(median - centre) < 0.3, (scene, pid, median, centre)
            checked += 1
    assert checked >= 3


def test_scenes_are_deterministic_per_seed() -> None:
    a = next(render_frames("living_room", 1, seed=7, width=160, height=120))
    b = next(render_frames("living_room", 1, seed=7, width=160, height=120))
    c = next(render_frames("living_room", 1, seed=8, width=160, height=120))
    assert np.array_equal(a.rgb, b.rgb) and np.array_equal(a.depth_mm, b.depth_mm)
    assert np.array_equal(a.positions, b.positions)
    assert not np.array_equal(a.rgb, c.rgb)


def test_partial_scene_cuts_people_at_the_frame_edge() -> None:
    cut = 0
    for synth in render_frames("partial", 3, seed=0, width=160, height=120):
        labels = synth.labels
        border = np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]])
        for pid, visible in zip(synth.ids, synth.visible_fraction, strict=True):
            if (border == pid).any():
                assert visible < 0.95
                cut += 1
    assert cut >= 3


def test_empty_scene_renders_nobody() -> None:
    for synth in render_frames("empty", 2, seed=1, width=160, height=120):
        assert not synth.labels.any()
        assert len(synth.ids) == 0 and synth.positions.shape == (0, 3)
        assert synth.ground_truth().poses == []


def test_crowd_has_four_to_six_people_and_people_vary_in_height() -> None:
    heights: set[float] = set()
    for seed in range(3):
        layout = SCENES["crowd"].layout(seed)
        assert 4 <= len(layout.people) <= 6
        assert [p.pid for p in layout.people] == list(range(1, len(layout.people) + 1))
        heights |= {p.height for p in layout.people}
    assert min(heights) >= 1.1 and max(heights) <= 2.0 and max(heights) - min(heights) > 0.3


def test_walkers_move_between_frames_and_labels_are_stable() -> None:
    frames = list(render_frames("lab", 6, seed=0, fps=5.0, width=160, height=120))
    first, last = frames[0], frames[-1]
    common = set(first.ids) & set(last.ids)
    assert common
    for pid in common:
        a = first.positions[list(first.ids).index(pid)]
        b = last.positions[list(last.ids).index(pid)]
        assert np.linalg.norm(a - b) > 0.3


def test_labels_cover_the_body_where_depth_dropped_out() -> None:
    synth = next(render_frames("crowd", 1, seed=0, width=320, height=240))
    person = synth.labels > 0
    assert (person & (synth.depth_mm == 0)).sum() > 20
    assert (person & (synth.depth_mm > 0)).sum() > 1000


def test_synth_frame_is_a_frame_with_truth_and_nan_holes() -> None:
    frame = synth_frame("lab", seed=0, index=2, width=160, height=120)
    assert isinstance(frame, Frame)
    assert frame.depth is not None and frame.depth.dtype == np.float32
    assert np.isnan(frame.depth).any() and np.nanmax(frame.depth) < 8.5
    assert frame.ground_truth is not None and frame.ground_truth.method == "ground_truth"
    assert frame.index == 2
    again = synth_frame("lab", seed=0, index=2, width=160, height=120)
    assert again.rgb is not None and frame.rgb is not None
    assert np.array_equal(again.rgb, frame.rgb)


def test_depth_noise_and_resolution_grow_with_distance_squared() -> None:
    rng = np.random.default_rng(0)
    shape = (200, 200)
    spread = {}
    for z in (1.0, 4.0):
        mm = kinect_depth(
            np.full(shape, z, np.float32),
            np.ones(shape, np.float32),
            np.zeros(shape, np.float32),
            525.0,
            rng,
        )
        valid = mm[mm > 0].astype(np.float64)
        spread[z] = valid.std()
        steps = np.diff(np.unique(valid))
        assert steps.min() == pytest.approx(z * z / 0.315, rel=0.2)
    assert 10.0 < spread[4.0] / spread[1.0] < 25.0
    assert spread[4.0] < 40.0


def test_projector_shadow_falls_left_of_a_near_object() -> None:
    z = np.full((4, 100), 4.0, np.float32)
    z[:, 50:70] = 1.0
    shadow = projector_shadow(z, 525.0, 0.075)
    columns = np.flatnonzero(shadow[0])
    expected = 525.0 * 0.075 * (1.0 / 1.0 - 1.0 / 4.0)
    assert columns.max() == 49
    assert len(columns) == pytest.approx(expected, abs=1.5)
    assert not shadow[:, 50:].any()


def test_no_reading_beyond_range_or_on_glossy_surfaces() -> None:
    rng = np.random.default_rng(1)
    z = np.array([[0.3, 2.0, 7.5, 9.0, np.inf, 2.0]], np.float32).repeat(3, 0).repeat(10, 1)
    dropout = np.zeros_like(z)
    dropout[:, 50:] = 1.0
    mm = kinect_depth(z, np.ones_like(z), dropout, 525.0, rng)
    row = mm[1]
    assert not row[:10].any() and row[13:17].all() and not row[30:].any()
    assert abs(int(row[15]) - 2000) < 30


def test_preview_puts_rgb_depth_and_labels_side_by_side() -> None:
    synth = next(render_frames("crowd", 1, seed=0, width=160, height=120))
    image = preview(synth.rgb, synth.depth_mm, synth.labels)
    assert image.shape == (120, 480, 3) and image.dtype == np.uint8
    assert np.array_equal(image[:, :160], synth.rgb)
    assert not image[:, 160:320][synth.depth_mm == 0].any()
    assert not image[:, 320:][synth.labels == 0].any()
    assert image[:, 320:][synth.labels > 0].any(axis=-1).all()
