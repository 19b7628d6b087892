"""benchmarks/quality.py: its target measures on hand-made frames and on a rendered family."""

from __future__ import annotations

import json
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from benchscripts import load_benchmark

from peoplepose.frame import CameraModel, Frame
from peoplepose.people import PeoplePose, PeoplePoseList
from peoplepose.synth import render_frames
from peoplepose.synth.families import seeds_in
from peoplepose.synth.truth import GROUP, GROUP_SLOT, STANDING_VISIBLE


@pytest.fixture(scope="module")
def quality() -> ModuleType:
    """The benchmark script, imported as a module."""
    return load_benchmark("quality")


def _group_frame(xs: list[float], visible: list[float] | None = None) -> Frame:
    """A depth-less frame whose truth is a group abreast at x = xs, 3 m away (``visible``:
    each one's visible fraction, all in full view by default)."""
    poses = [
        PeoplePose(
            position=(x, 0.0, 3.0),
            attributes={
                "person_id": str(k + 1),
                GROUP: "1",
                GROUP_SLOT: str(k),
                STANDING_VISIBLE: "1",
                "visible_fraction": f"{v:.3f}",
            },
        )
        for k, (x, v) in enumerate(zip(xs, visible or [1.0] * len(xs), strict=True))
    ]
    camera = CameraModel.kinect_default(64, 48)
    return Frame(None, None, camera, ground_truth=PeoplePoseList("ground_truth", poses))


def test_one_detection_between_two_neighbours_is_a_merge(quality: ModuleType) -> None:
    frame = _group_frame([-0.6, 0.0, 0.6])
    tally = quality.Tally()
    quality.score_one(tally, frame, np.array([[-0.3, 0.0, 3.0], [0.6, 0.0, 3.0]]))
    assert (tally.pairs, tally.merged_pairs) == (2, 1)
    assert (tally.group_people, tally.group_found) == (3, 2)
    assert (tally.standing, tally.standing_found) == (3, 2)
    assert (tally.totals.tp, tally.totals.fp, tally.totals.fn) == (2, 0, 1)


def test_a_detection_on_one_person_with_the_other_missed_is_no_merge(quality: ModuleType) -> None:
    frame = _group_frame([-0.3, 0.3])
    tally = quality.Tally()
    quality.score_one(tally, frame, np.array([[-0.3, 0.0, 3.0]]))
    assert (tally.pairs, tally.merged_pairs, tally.group_found) == (1, 0, 1)
    quality.score_one(tally, frame, np.array([[-0.3, 0.0, 3.0], [0.3, 0.0, 3.0]]))
    assert (tally.pairs, tally.merged_pairs, tally.group_found) == (2, 0, 3)


def test_people_mostly_out_of_view_are_counted_apart(quality: ModuleType) -> None:
    frame = _group_frame([-0.6, 0.0, 0.6], visible=[0.2, 1.0, 0.5])
    tally = quality.Tally()
    quality.score_one(tally, frame, np.array([[0.0, 0.0, 3.0], [0.6, 0.0, 3.0]]))
    assert (tally.group_people, tally.group_found) == (3, 2)
    assert (tally.group_in_view, tally.group_in_view_found) == (2, 2)
    quality.score_one(tally, frame, np.array([[-0.6, 0.0, 3.0], [0.0, 0.0, 3.0]]))
    assert (tally.group_in_view, tally.group_in_view_found) == (4, 3)
    row = tally.as_dict()
    assert (row["group_in_view"], row["group_in_view_found"]) == (4, 3)


def test_the_label_oracle_finds_every_person_of_a_rendered_group(quality: ModuleType) -> None:
    frames = [f.to_frame() for f in render_frames("groups", 2, 0, width=320, height=240)]
    tally = quality.score_frames(frames, ["multimask"], stills=False)["multimask"]
    assert tally.group_people >= 6 and tally.group_found == tally.group_people
    assert 0 < tally.group_in_view <= tally.group_people
    assert tally.group_in_view_found == tally.group_in_view
    assert tally.merged_pairs == 0 and tally.pairs >= 4
    assert tally.totals.fp == 0 and tally.totals.fn == 0


def test_seed_ranges_parse(quality: ModuleType) -> None:
    assert seeds_in("0-2,7") == [0, 1, 2, 7]
    assert seeds_in("100-102") == [100, 101, 102]


def test_the_command_prints_tables_and_writes_json(
    quality: ModuleType, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "quality.json"
    argv = ["--families", "groups", "--split", "tune", "--seeds-tune", "0", "--frames", "1"]
    argv += ["--detectors", "multimask", "--no-real", "--jobs", "1", "--json", str(out)]
    assert quality.main(argv) == 0
    printed = capsys.readouterr().out
    assert "| groups |" in printed and "multimask*" in printed and "walking abreast" in printed
    report = json.loads(out.read_text())
    row = report["splits"]["tune"]["rows"]["groups"]["multimask"]
    assert report["splits"]["tune"]["seeds"] == [0]
    assert row["f1"] == 1.0 and row["group_people"] >= 3 and row["merged_pairs"] == 0
    assert quality.main(["--families", "nowhere"]) == 2
