"""Scene families: deterministic per seed, cameras within range, truth that matches the pixels."""

from __future__ import annotations

import hashlib
import itertools
import math
from pathlib import Path

import numpy as np
import pytest

from peoplepose.cli import main
from peoplepose.synth import FAMILIES, SCENES, render_frames, write_recording
from peoplepose.synth.bodies import Activity, pose_body
from peoplepose.synth.crowds import GROUP_GAP_M, WALL_GAP_M
from peoplepose.synth.rigs import HEIGHT_RANGE_M, PITCH_RANGE_DEG, ROLL_MAX_DEG, SENSORS
from peoplepose.synth.truth import (
    DEPTH_FRACTION,
    DISTANCE,
    FULL_DEPTH_FRACTION,
    FULL_VIEW_FRACTION,
    GROUP,
    GROUP_SLOT,
    MIN_DEPTH_PX,
    STANDING_RANGE_M,
    STANDING_VISIBLE,
)

SMALL = {"width": 160, "height": 120}
# sha256 of write_recording(scene, frames=2, seed=3, 160x120), made with main's code before
# the families were added: the presets must render exactly as they did
PRESET_SHA256 = {
    "lab": "a43c76e815f3d042baceb84c2cbe07a54543b34377f0da06fa391cc49f750208",
    "living_room": "c2ecc54b41b47f8ed06c771a8c4683cacc480d7cbee495f52fb181abd672037f",
    "low_robot": "42c257e610a4c1c083bb6b330c42f544ac84e7396c4ca7f748876a8f42e40b66",
    "crowd": "2e168562c6d10c5888a565c44dd382d28dc98b651a3980d1062fb39d74b2eda2",
    "empty": "7f5c6799833ad3eb1b326e8b9d5a7c53f2f093808cb1547392d21dec80cfc3be",
    "partial": "c73c23d720a32c60ee2733194261879b58d541f3e239b422933c2a5999f9ea1d",
}


@pytest.mark.parametrize("family", list(FAMILIES))
def test_family_same_seed_same_bytes_other_seed_differs(family: str, tmp_path: Path) -> None:
    a = write_recording(tmp_path / "a.mcap", family, frames=2, seed=7, **SMALL)
    b = write_recording(tmp_path / "b.mcap", family, frames=2, seed=7, **SMALL)
    c = write_recording(tmp_path / "c.mcap", family, frames=2, seed=8, **SMALL)
    assert a.read_bytes() == b.read_bytes()
    assert a.read_bytes() != c.read_bytes()


def test_presets_render_exactly_as_before(tmp_path: Path) -> None:
    assert set(PRESET_SHA256) == set(SCENES)
    for name, digest in PRESET_SHA256.items():
        out = write_recording(tmp_path / f"{name}.mcap", name, frames=2, seed=3, **SMALL)
        assert hashlib.sha256(out.read_bytes()).hexdigest() == digest, name


def test_family_names_do_not_shadow_presets() -> None:
    assert not set(FAMILIES) & set(SCENES)


@pytest.mark.parametrize("family", list(FAMILIES))
def test_drawn_cameras_fall_within_the_ranges(family: str) -> None:
    heights, pitches, rolls, focals = [], [], [], set()
    for seed in range(25):
        layout = FAMILIES[family].layout(seed)
        heights.append(layout.camera.height_m)
        pitches.append(math.degrees(layout.camera.pitch_rad))
        rolls.append(math.degrees(layout.camera.roll_rad))
        focals.add(layout.focal_px)
        assert 1 <= len(layout.people) <= 6
    assert HEIGHT_RANGE_M[0] <= min(heights) and max(heights) <= HEIGHT_RANGE_M[1]
    assert PITCH_RANGE_DEG[0] <= min(pitches) and max(pitches) <= PITCH_RANGE_DEG[1]
    assert max(abs(r) for r in rolls) <= ROLL_MAX_DEG
    assert max(heights) - min(heights) > 1.5 and max(pitches) - min(pitches) > 25
    assert focals == {s.focal_px for s in SENSORS}


@pytest.mark.parametrize("family", list(FAMILIES))
def test_truth_people_have_depth_and_sit_at_their_visible_pixels(family: str) -> None:
    seen = 0
    for seed in (0, 1):
        for synth in render_frames(family, 1, seed, width=320, height=240):
            frame = synth.to_frame()
            assert set(np.unique(synth.labels)) - {0} == set(synth.ids.tolist())
            points = frame.points()
            for pid, centre in zip(synth.ids, synth.positions, strict=True):
                mine = (synth.labels == pid) & (synth.depth_mm > 0)
                assert mine.sum() >= MIN_DEPTH_PX
                median = np.median(points[mine], axis=0)
                assert np.linalg.norm(median - centre) < 0.15 + 0.02 * centre[2] ** 2
                seen += 1
    assert seen > 0


def test_standing_visible_tags_follow_their_definition() -> None:
    tagged = 0
    for family in FAMILIES:
        for synth in render_frames(family, 1, 2, width=320, height=240):
            truth = synth.ground_truth()
            for person, visible, activity, pid in zip(
                truth.poses, synth.visible_fraction, synth.activities, synth.ids, strict=True
            ):
                mine = synth.labels == pid
                with_depth = (mine & (synth.depth_mm > 0)).sum() / mine.sum()
                assert float(person.attributes[DEPTH_FRACTION]) == pytest.approx(
                    with_depth, abs=1e-3
                )
                distance = float(person.attributes[DISTANCE])
                expected = (
                    activity != str(Activity.SIT)
                    and visible >= FULL_VIEW_FRACTION
                    and float(person.attributes[DEPTH_FRACTION]) >= FULL_DEPTH_FRACTION
                    and STANDING_RANGE_M[0] <= distance <= STANDING_RANGE_M[1]
                )
                assert person.attributes[STANDING_VISIBLE] == ("1" if expected else "0")
                tagged += expected
    assert tagged >= 5


def test_office_has_people_seated_at_desks() -> None:
    seated = 0
    for seed in range(4):
        layout = FAMILIES["office"].layout(seed)
        seated += sum(p.activity is Activity.SIT for p in layout.people)
        for synth in render_frames("office", 1, seed, width=320, height=240):
            sitting = [a == str(Activity.SIT) for a in synth.activities]
            assert all(v < 0.9 for v, s in zip(synth.visible_fraction, sitting, strict=True) if s)
    assert seated >= 4


def _lateral_extents(spec_list: list, t: float) -> list[tuple[float, float]]:
    first = spec_list[0]
    dx, dy = first.b[0] - first.a[0], first.b[1] - first.a[1]
    right = np.array([dy, -dx]) / math.hypot(dx, dy)
    out = []
    for spec in spec_list:
        body = pose_body(spec, t, 0)
        lateral = np.concatenate([m.vertices[:, :2] for m, _ in body.pieces]) @ right
        out.append((float(lateral.min()), float(lateral.max())))
    return out


def test_groups_walk_abreast_with_the_drawn_gaps() -> None:
    sizes = set()
    for seed in range(6):
        members = [p for p in FAMILIES["groups"].layout(seed).people if p.group > 0]
        members.sort(key=lambda p: p.slot)
        sizes.add(len(members))
        assert [p.slot for p in members] == list(range(len(members)))
        for t in (0.0, 0.7, 1.9):
            extents = sorted(_lateral_extents(members, t))
            gaps = [b[0] - a[1] for a, b in itertools.pairwise(extents)]
            assert min(gaps) >= GROUP_GAP_M[0] - 0.01 and max(gaps) <= GROUP_GAP_M[1] + 0.01
    assert min(sizes) >= 3 and max(sizes) <= 6 and len(sizes) > 1


def test_group_members_are_tagged_with_their_slots() -> None:
    synth = next(render_frames("groups", 1, 0, width=320, height=240))
    slots = [
        int(p.attributes[GROUP_SLOT]) for p in synth.ground_truth().poses if GROUP in p.attributes
    ]
    assert len(slots) >= 3 and len(set(slots)) == len(slots)


def test_wall_family_puts_backs_a_few_centimetres_from_the_wall() -> None:
    for seed in range(4):
        layout = FAMILIES["wall"].layout(seed)
        wall_y = float(layout.static.vertices[:, 1].max()) - 0.5  # floor runs 0.5 m past it
        standers = [p for p in layout.people if p.activity is Activity.STAND]
        assert standers
        for spec in standers:
            gaps = [
                wall_y - max(float(m.vertices[:, 1].max()) for m, _ in pose_body(spec, t, 0).pieces)
                for t in np.linspace(0.0, 9.0, 7)
            ]
            assert WALL_GAP_M[0] - 0.01 <= min(gaps) <= WALL_GAP_M[1] + 0.01
            assert max(gaps) <= WALL_GAP_M[1] + 0.05


def test_home_family_leaves_large_regions_without_depth() -> None:
    missing = [
        float((synth.depth_mm == 0).mean())
        for seed in range(6)
        for synth in render_frames("home", 1, seed, width=160, height=120)
    ]
    assert np.median(missing) >= 0.2


def test_border_family_cuts_people_at_the_image_edge() -> None:
    cut = 0
    for seed in range(3):
        synth = next(render_frames("border", 1, seed, width=160, height=120))
        edges = np.concatenate([synth.labels[:, 0], synth.labels[:, -1]])
        cut += int(np.any(edges > 0))
    assert cut >= 2


def test_cli_lists_families_and_renders_one(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["synth", "--list"]) == 0
    listed = capsys.readouterr().out
    for name, family in FAMILIES.items():
        assert name in listed and family.description in listed
    out = tmp_path / "groups.mcap"
    assert main(["synth", str(out), "--scene", "groups", "--seed", "3", "--frames", "2"]) == 0
    assert out.stat().st_size > 0
