"""People who touch, split at their heads: a group of five, walls and cupboards left whole."""

from __future__ import annotations

import numpy as np
import pytest
from family_scenes import group, render

from peoplepose.detectors import describe_detectors, make_detector
from peoplepose.detectors.heads import HeadSplit, _percentile_90
from peoplepose.metrics.counts import score_frame
from peoplepose.metrics.truth import frame_truth


@pytest.fixture(scope="module")
def five() -> list:
    """Five people side by side 2.5 m away, 5-10 cm between their shoulders."""
    return [
        render(group(5, 2.5, 0.1), 1.2, 0.0)[0],
        render(group(5, 2.2, 0.05), 1.0, -5.0)[0],
    ]


@pytest.mark.parametrize("name", ["fusion", "tabletop", "ppm"])
def test_a_group_of_five_side_by_side_is_five_people_none_merged(five: list, name: str) -> None:
    params = {} if name == "fusion" else {"split_heads": True}
    for frame in five[: 1 if name == "ppm" else 2]:
        truth = frame_truth(frame)
        assert truth is not None and len(truth.positions) == 5
        found = make_detector(name, **params).detect(frame).positions()
        score = score_frame(truth.positions, found, 0.5)
        assert (score.tp, score.fp, score.fn) == (5, 0, 0), name
        nearest = np.linalg.norm(found[:, None] - truth.positions[None], axis=2).argmin(axis=1)
        assert len(set(nearest.tolist())) == 5  # each detection stands for another person


def test_without_the_split_tabletop_merges_neighbours_as_in_the_paper(five: list) -> None:
    truth = frame_truth(five[0])
    assert truth is not None
    found = make_detector("tabletop").detect(five[0]).positions()
    assert score_frame(truth.positions, found, 0.5).tp < 5


def _column(x: float, top: float, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Floor points and heights of a body: shoulders 0.44 m wide up to top - 0.28 m, a head
    0.18 m wide above."""
    body = np.stack([rng.uniform(x - 0.22, x + 0.22, 3000), rng.uniform(-0.1, 0.1, 3000)], 1)
    angle, radius = rng.uniform(0, 2 * np.pi, 600), 0.09 * np.sqrt(rng.random(600))
    head = np.stack([x + radius * np.cos(angle), radius * np.sin(angle)], 1)
    heights = np.r_[rng.uniform(0.0, top - 0.28, 3000), rng.uniform(top - 0.28, top, 600)]
    return np.vstack([body, head]), heights


def test_two_bodies_touching_get_one_head_each_and_every_point_an_owner() -> None:
    rng = np.random.default_rng(0)
    a, ha = _column(-0.24, 1.75, rng)
    b, hb = _column(0.24, 1.6, rng)
    owner = HeadSplit().split(np.vstack([a, b]), np.r_[ha, hb])
    assert owner is not None and set(owner.tolist()) == {0, 1}
    assert (owner[: len(a)] == 0).mean() > 0.95 and (owner[len(a) :] == 1).mean() > 0.95


def test_a_flat_topped_wall_or_cupboard_is_not_split() -> None:
    rng = np.random.default_rng(1)
    xy = np.stack([rng.uniform(-1.5, 1.5, 20000), rng.uniform(-0.02, 0.02, 20000)], 1)
    heights = rng.uniform(0.0, 2.1, 20000)
    assert HeadSplit().split(xy, heights) is None


def test_the_split_option_is_listed_with_its_defaults() -> None:
    text = describe_detectors()
    sections = {block.split()[0]: block for block in text.split("\n\n")}
    for name, default in (("tabletop", "False"), ("ppm", "False"), ("fusion", "True")):
        line = next(row for row in sections[name].splitlines() if "split_heads" in row)
        assert default in line and "head" in line.split(default, 1)[1]


def test_ring_percentile_is_numpys() -> None:
    """The head test's 90th percentile by partition equals np.percentile (linear) on rings of
    every size, ties and float32 heights included."""
    rng = np.random.default_rng(3)
    for size in range(1, 60):
        ring = rng.choice(np.linspace(0.0, 2.0, 9), size).astype(np.float32)
        assert _percentile_90(ring) == pytest.approx(float(np.percentile(ring, 90)), abs=1e-6)
