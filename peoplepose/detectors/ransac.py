"""Vectorised RANSAC for a plane of constrained orientation, refined by least squares."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from peoplepose.detectors.stats import column_counts

F64 = npt.NDArray[np.float64]

BATCH = 50
"""Hypotheses drawn and scored at once."""
SCORE_POINTS = 1000
"""Hypotheses are scored on a strided subset of at most this many points."""
REFINE_ROUNDS = 2
"""Least-squares refinements of the winning plane on its inliers among all points."""
BELOW_SIGMAS = 3.0
"""Points this many inlier distances below a fitted plane are under it (not its noise)."""


@dataclass(frozen=True)
class PlaneFit:
    """A plane ``normal . p + offset = 0`` (unit normal, ``offset >= 0``) and its inliers;
    ``hypothesis``: the winning hypothesis's normal and offset, before refinement."""

    normal: F64
    offset: float
    inliers: npt.NDArray[np.intp]
    hypothesis: tuple[F64, float] | None = None


def _oriented(normals: F64, offsets: F64) -> tuple[F64, F64]:
    """Normals flipped so that the origin (the camera) lies on the positive side."""
    sign = np.where(offsets < 0, -1.0, 1.0)
    return normals * sign[:, None], offsets * sign


def _hypotheses(points: F64, count: int, rng: np.random.Generator) -> tuple[F64, F64]:
    """Unit normals (k, 3) and offsets (k,) of planes through random point triples."""
    a, b, c = (points[i] for i in rng.integers(0, len(points), (3, count)))
    normals = _cross(b - a, c - a)
    norms = np.sqrt(np.add.reduce(normals * normals, axis=1))  # np.linalg.norm's arithmetic
    good = norms > 1e-9
    normals = normals[good] / norms[good, None]
    return _oriented(normals, -np.einsum("ij,ij->i", normals, a[good]))


def _cross(u: F64, v: F64) -> F64:
    """Row-wise cross products of (k, 3) vectors, with ``np.cross``'s arithmetic (a product
    minus a product per component) and none of its per-call checks."""
    out = np.empty_like(u)
    out[:, 0] = u[:, 1] * v[:, 2] - u[:, 2] * v[:, 1]
    out[:, 1] = u[:, 2] * v[:, 0] - u[:, 0] * v[:, 2]
    out[:, 2] = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    return out


def _least_squares(points: F64) -> tuple[F64, float]:
    """The total-least-squares plane of points (N >= 3): centroid and smallest eigenvector."""
    centre = points.mean(axis=0)
    spread = points - centre
    _, vectors = np.linalg.eigh(spread.T @ spread)
    normal = vectors[:, 0]
    offset = -float(normal @ centre)
    if offset < 0:
        normal, offset = -normal, -offset
    return normal, offset


def ransac_plane(
    points: npt.ArrayLike,
    distance_m: float,
    up: npt.ArrayLike,
    max_tilt_deg: float,
    min_offset_m: float,
    hypotheses: int = 200,
    seed: int = 0,
    early_frac: float = 0.6,
) -> PlaneFit | None:
    """The plane with most inliers among those within ``max_tilt_deg`` of ``up`` and at least
    ``min_offset_m`` from the origin, or None.

    Hypotheses from random triples (fixed ``seed``: reproducible) are drawn ``BATCH`` at a
    time, filtered by orientation, and scored on ``SCORE_POINTS``; drawing stops once the best
    explains ``early_frac`` of that subset. The winner is refined ``REFINE_ROUNDS`` times.
    """
    pts = np.asarray(points, np.float64)
    if len(pts) < 3:
        return None
    up_vec = np.asarray(up, np.float64)
    min_cos = float(np.cos(np.radians(max_tilt_deg)))
    rng = np.random.default_rng(seed)
    subset = pts[:: max(1, len(pts) // SCORE_POINTS)]
    best: tuple[int, F64, float] | None = None
    for start in range(0, hypotheses, BATCH):
        normals, offsets = _hypotheses(pts, min(BATCH, hypotheses - start), rng)
        keep = (normals @ up_vec >= min_cos) & (offsets >= min_offset_m)
        if not keep.any():
            continue
        normals, offsets = normals[keep], offsets[keep]
        distances = subset @ normals.T
        distances += offsets
        votes = column_counts(np.abs(distances, out=distances) < distance_m)
        top = int(np.argmax(votes))
        if best is None or votes[top] > best[0]:
            best = (int(votes[top]), normals[top], float(offsets[top]))
        if best[0] >= early_frac * len(subset):
            break
    if best is None:
        return None
    _, normal, offset = best
    hypothesis = (normal, offset)
    inliers = np.flatnonzero(np.abs(pts @ normal + offset) < distance_m)
    for _ in range(REFINE_ROUNDS):
        if len(inliers) < 3:
            return None
        normal, offset = _least_squares(pts[inliers])
        inliers = np.flatnonzero(np.abs(pts @ normal + offset) < distance_m)
    if normal @ up_vec < min_cos or offset < min_offset_m:
        return None
    return PlaneFit(normal, offset, inliers, hypothesis)


def wins_within(fit: PlaneFit, up: npt.ArrayLike, max_tilt_deg: float, min_offset_m: float) -> bool:
    """True when :func:`ransac_plane` with ``max_tilt_deg`` and ``min_offset_m`` on the points,
    seed and hypotheses that gave ``fit`` under looser limits (or none) gives ``fit`` too: its
    winning hypothesis and refined plane both pass the tighter limits. The same seed draws the
    same hypotheses; the tighter search scores only those within its limits, the winner among
    them (the first of most votes), and the batches up to it, so it stops at the same one."""
    if fit.hypothesis is None:
        return False
    up_vec = np.asarray(up, np.float64)
    min_cos = float(np.cos(np.radians(max_tilt_deg)))
    normal, offset = fit.hypothesis
    seeded = normal @ up_vec >= min_cos and offset >= min_offset_m
    return bool(seeded and fit.normal @ up_vec >= min_cos and fit.offset >= min_offset_m)
