"""fusion's faster ways of outlining blobs and fusing groups give what the plain ones give,
bit for bit."""

from __future__ import annotations

import math
from dataclasses import astuple, replace

import numpy as np
from family_scenes import group, render

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.fusion.groups import Group, Hit
from peoplepose.detectors.fusion.shape import (
    HIDDEN_ROWS_FRAC,
    HIPS_M,
    LAYER_M,
    MIN_LAYER_POINTS,
    MIN_STEM_LAYERS,
    NEARER_M,
    STEM_FLOOR_M,
    STEM_QUANTILE,
    Outline,
    _hidden,
    layered_width,
    outline,
    stem_width,
)
from peoplepose.detectors.ppm import PpmDetector, PpmParams
from peoplepose.detectors.tabletop import TabletopDetector, TabletopParams
from peoplepose.frame import CameraModel, Frame
from peoplepose.people import PeoplePose


def _plain_layered(lateral: np.ndarray, below: np.ndarray, top: float, bottom: float) -> float:
    widths = []
    for start in np.arange(top, bottom - 1e-9, LAYER_M):
        layer = lateral[(below >= start) & (below < start + LAYER_M)]
        if len(layer) >= MIN_LAYER_POINTS:
            widths.append(float(layer.max() - layer.min()))
    return float(np.median(widths)) if len(widths) >= 2 else float("nan")


def _plain_stem(lateral: np.ndarray, heights: np.ndarray, top: float) -> float:
    widths = []
    for start in np.arange(STEM_FLOOR_M, top - HIPS_M - 1e-9, LAYER_M):
        layer = lateral[(heights >= start) & (heights < start + LAYER_M)]
        if len(layer) >= MIN_LAYER_POINTS:
            widths.append(float(np.ptp(layer)))
    if len(widths) < MIN_STEM_LAYERS:
        return float("nan")
    return float(np.percentile(widths, STEM_QUANTILE))


def _same(a: float, b: float) -> bool:
    return a == b or (math.isnan(a) and math.isnan(b))


def _on_edges(rng: np.random.Generator, values: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """``values`` with a share of them put exactly on layer edges (starts and ends)."""
    if len(edges) == 0:
        return values
    pick = rng.random(len(values)) < 0.2
    values[pick] = rng.choice(np.concatenate([edges, edges + LAYER_M]), int(pick.sum()))
    return values


def test_layer_widths_equal_the_plain_loops() -> None:
    rng = np.random.default_rng(4)
    for _ in range(400):
        n = int(rng.integers(0, 400))
        lateral = rng.normal(size=n) * rng.uniform(0.01, 0.3)
        top, bottom = (float(v) for v in np.sort(rng.uniform(0.0, 0.4, 2)))
        below = rng.uniform(-0.05, 0.5, n)
        below = _on_edges(rng, below, np.arange(top, bottom - 1e-9, LAYER_M))
        got, want = (
            layered_width(lateral, below, top, bottom),
            _plain_layered(lateral, below, top, bottom),
        )
        assert _same(got, want)
        stature = float(rng.uniform(0.5, 2.0))
        heights = rng.uniform(0.0, stature, n)
        heights = _on_edges(rng, heights, np.arange(STEM_FLOOR_M, stature - HIPS_M, LAYER_M))
        assert _same(stem_width(lateral, heights, stature), _plain_stem(lateral, heights, stature))


def _plain_hidden(frame: Frame, rows: np.ndarray, columns: np.ndarray, z: float) -> bool:
    lines, inverse = np.unique(rows, return_inverse=True)
    left = np.full(len(lines), np.iinfo(np.intp).max, np.intp)
    right = np.full(len(lines), -1, np.intp)
    np.minimum.at(left, inverse, columns)
    np.maximum.at(right, inverse, columns)
    depth = geo.depth_of(frame)
    nearer = np.zeros(len(lines), np.bool_)
    for i, (line, lo, hi) in enumerate(zip(lines, left, right, strict=True)):
        for x in [*range(lo - 6, lo), *range(hi + 1, hi + 7)]:
            if 0 <= x < depth.shape[1] and depth[line, x] < z - NEARER_M:
                nearer[i] = True
    return bool(nearer.mean() >= HIDDEN_ROWS_FRAC)


def test_hidden_shoulders_from_raster_order_equal_the_plain_row_ends() -> None:
    rng = np.random.default_rng(6)
    for _ in range(300):
        h, w = (int(v) for v in rng.integers(4, 40, 2))
        depth = rng.uniform(1.0, 4.0, (h, w)).astype(np.float32)
        depth[rng.random((h, w)) < 0.2] = np.nan
        frame = Frame(None, depth, CameraModel.kinect_default(w, h))
        mask = rng.random((h, w)) < rng.uniform(0.05, 0.9)
        rows, columns = geo.mask_pixels(mask)
        if len(rows) == 0:
            continue
        z = float(rng.uniform(1.5, 4.5))
        assert _hidden(frame, rows, columns, z) == _plain_hidden(frame, rows, columns, z)


def _blobs() -> tuple[Frame, list[PeoplePose]]:
    """A group of four side by side and tabletop's and ppm's blobs of them (heads split)."""
    frame = render(group(4, 3.0, 0.1), 1.3, -10.0)[0]
    plane = geo.ground_plane(frame)
    assert plane is not None
    table = TabletopDetector(TabletopParams(split_heads=True)).detect(frame).poses
    poses = table + PpmDetector(PpmParams(split_heads=True)).detect(frame).poses
    return frame, [p for p in poses if p.user is not None]


def _fields(shape: Outline | None) -> tuple[object, ...]:
    assert shape is not None
    return tuple("nan" if isinstance(v, float) and math.isnan(v) else v for v in astuple(shape))


def test_a_memoised_outline_equals_one_measured_on_its_own() -> None:
    frame, poses = _blobs()
    plane = geo.ground_plane(frame)
    assert plane is not None and len(poses) >= 4
    nan = float("nan")
    stems = 0
    for pose in poses:
        # measured alone: every field at once, on a frame that holds no outline yet
        want = outline(pose, replace(frame, cache={}), plane, front=True, stem=True)
        assert want is not None and not math.isnan(want.front_frac)
        stems += not math.isnan(want.stem_m)
        # asked one way after another on one frame: each answer as if measured alone
        for front, stem in ((False, False), (False, True), (True, False), (True, True)):
            got = outline(pose, frame, plane, front=front, stem=stem)
            expected = replace(
                want,
                front_frac=want.front_frac if front else nan,
                stem_m=want.stem_m if stem else nan,
            )
            assert _fields(got) == _fields(expected)
    assert stems >= 2  # legs in view were measured


def test_a_groups_memoised_position_follows_its_hits() -> None:
    rng = np.random.default_rng(8)

    def plain(hits: list[Hit]) -> np.ndarray:
        pts = np.array([h.position for h in hits])
        w = np.array([h.weight for h in hits]) + 1e-6
        return (w[:, None] * pts).sum(0) / w.sum()

    pose = PeoplePose(position=(0.0, 0.0, 2.0), depth=np.ones((2, 2), np.float32))
    for _ in range(100):
        hits = [
            Hit("ppm", pose, float(rng.uniform(0, 1)), rng.normal(size=3))
            for _ in range(int(rng.integers(1, 5)))
        ]
        g = Group(list(hits))
        assert np.array_equal(g.position(), plain(g.hits))
        g.position()[:] = 0.0  # a caller's changes to its copy do not reach the memo
        assert np.array_equal(g.position(), plain(g.hits))
        g.hits.append(Hit("hog", pose, 0.3, rng.normal(size=3)))
        assert np.array_equal(g.position(), plain(g.hits))
        g.hits = [replace(h, weight=h.weight * 0.5) for h in g.hits]
        assert np.array_equal(g.position(), plain(g.hits))
