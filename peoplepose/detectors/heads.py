"""People who touch, split at their heads (Munaro, Basso, Menegatti, IROS 2012).

A blob of depth points standing on the floor is seen from above as a height map (the highest
point over each floor cell). Each local maximum at a person's height, standing or seated, is
a head; two maxima are two heads only when they stand apart and the height falls between
them (the shoulders are below the head and neck). The blob is then divided between its
heads: every point goes to the nearest head on the floor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

import cv2
import numpy as np
import numpy.typing as npt

from peoplepose.detectors.ground import GroundPlane
from peoplepose.detectors.stats import column_extents, column_minima

F64 = npt.NDArray[np.float64]
MAX_MAP_POINTS = 8000
MAX_CANDIDATES = 12  # the highest maxima tried as heads: more people than fit side by side in view


@dataclass(frozen=True)
class HeadSplit:
    """How heads are found; every constant comes from the human body, not from a scene."""

    cell_m: float = 0.05  # height-map cell: a third of a head's width (0.15-0.2 m)
    min_head_m: float = 0.9  # a seated child's head top; standing adults 1.5-2.0 m
    max_head_m: float = 2.3  # above the tallest people (a head higher is not a head)
    min_gap_m: float = 0.3  # head centres of two people side by side: a head width apart
    min_drop_m: float = 0.15  # head and neck stand 0.25-0.3 m above the shoulders
    min_share_frac: float = 0.3  # a head with under 30 % of a fair share of points is a hand
    ring_m: tuple[float, float] = (0.15, 0.25)  # head radius to shoulder: half a body's width
    min_group_m: float = 0.6  # two people side by side: twice the narrowest shoulders (0.3 m)

    def heads(self, floor_xy: F64, heights: F64) -> F64:
        """The heads (K, 2: floor coordinates) of points (N, 2) with their heights (N,)."""
        if len(heights) < 3:
            return np.zeros((0, 2))
        step = max(1, len(heights) // MAX_MAP_POINTS)
        xy, h = floor_xy[::step], heights[::step]
        origin = column_minima(xy)
        cells = np.floor((xy - origin) / self.cell_m).astype(np.intp)
        rows, cols = int(cells[:, 1].max()) + 1, int(cells[:, 0].max()) + 1
        flat = np.zeros(rows * cols, np.float32)  # the highest point over each cell
        np.maximum.at(flat, cells[:, 1] * cols + cells[:, 0], h.astype(np.float32))
        height_map = flat.reshape(rows, cols)
        radius = max(1, round(self.min_gap_m / 2 / self.cell_m))
        peaks = (height_map >= cv2.dilate(height_map, _disk(radius))) & (
            height_map >= self.min_head_m
        )
        peaks &= height_map <= self.max_head_m
        kept: list[tuple[float, int, int]] = []
        for candidate in self._candidates(height_map, peaks):
            apart = all(self._apart(height_map, candidate, other) for other in kept)
            if apart and self._head_shaped(height_map, candidate):
                kept.append(candidate)
        centres = np.array([(c + 0.5, r + 0.5) for _, r, c in kept], np.float64).reshape(-1, 2)
        heads: F64 = centres * self.cell_m + np.asarray(origin, np.float64)
        return heads

    def _candidates(
        self, height_map: npt.NDArray[np.float32], peaks: npt.NDArray[np.bool_]
    ) -> list[tuple[float, int, int]]:
        """The top cell (height, row, col) of each connected patch of ``peaks``, the first in
        raster order where a patch is flat, highest first, at most ``MAX_CANDIDATES``."""
        # BBDT: the labels of the default (Spaghetti) at about half its time, geometry.components
        _, labels = cv2.connectedComponentsWithAlgorithm(
            peaks.view(np.uint8), 8, cv2.CV_32S, cv2.CCL_GRANA
        )
        rows, cols = np.nonzero(peaks)  # raster order
        values = height_map[rows, cols]
        order = np.argsort(-values, kind="stable")
        _, first = np.unique(labels[rows, cols][order], return_index=True)
        tops = order[first]
        tops = tops[np.argsort(-values[tops], kind="stable")][:MAX_CANDIDATES]
        return [(float(values[t]), int(rows[t]), int(cols[t])) for t in tops]

    def _head_shaped(
        self, height_map: npt.NDArray[np.float32], peak: tuple[float, int, int]
    ) -> bool:
        """True when the height map falls by ``min_drop_m`` all around ``peak`` (height, row,
        col; 90 % of the cells) between a head's radius and a shoulder's (``ring_m``) from the
        centre of the cells at head height near it: a head,
        not the top of a wall or a cupboard (a plateau) nor a lone spike (nothing around it)."""
        height, r, c = peak
        inner, outer = self.ring_m
        reach = math.ceil(outer / self.cell_m) + 1
        rows, cols = height_map.shape
        r0, r1 = max(r - reach, 0), min(r + reach + 1, rows)
        c0, c1 = max(c - reach, 0), min(c + reach + 1, cols)
        window = height_map[r0:r1, c0:c1]
        dr = np.arange(r0 - r, r1 - r, dtype=np.float64)[:, None]
        dc = np.arange(c0 - c, c1 - c, dtype=np.float64)[None, :]
        near = dr**2 + dc**2 <= (inner / self.cell_m) ** 2
        hr, hc = np.nonzero(near & (window >= height - self.min_drop_m / 2))
        radius = np.sqrt((dr - (hr.mean() + r0 - r)) ** 2 + (dc - (hc.mean() + c0 - c)) ** 2)
        radius *= self.cell_m
        ring = window[(radius >= inner) & (radius <= outer) & (window > 0)]
        return ring.size > 0 and _percentile_90(ring) <= height - self.min_drop_m

    def _apart(
        self,
        height_map: npt.NDArray[np.float32],
        a: tuple[float, int, int],
        b: tuple[float, int, int],
    ) -> bool:
        """True when heads ``a`` and ``b`` (height, row, col) are two people: far enough apart
        and with the height map falling by ``min_drop_m`` somewhere between them."""
        (ha, ra, ca), (hb, rb, cb) = a, b
        if np.hypot(ra - rb, ca - cb) * self.cell_m < self.min_gap_m:
            return False
        samples = max(2, int(np.hypot(ra - rb, ca - cb)) * 2)
        t = np.linspace(0.0, 1.0, samples)
        line = height_map[
            np.rint(ra + t * (rb - ra)).astype(np.intp), np.rint(ca + t * (cb - ca)).astype(np.intp)
        ]
        return bool(line.min() <= min(ha, hb) - self.min_drop_m)

    def split(self, floor_xy: F64, heights: F64) -> npt.NDArray[np.intp] | None:
        """Each point's head index (N,), or None when the points hold fewer than two heads."""
        if len(heights) < 3 or column_extents(floor_xy).max() < self.min_group_m:
            return None
        return self.assign(floor_xy, self.heads(floor_xy, heights))

    def assign(self, floor_xy: F64, heads: F64) -> npt.NDArray[np.intp] | None:
        """Each point's nearest head (N,) on the floor, heads with too few points dropped;
        None when fewer than two heads remain."""
        while len(heads) >= 2:
            gaps = ((floor_xy[:, None, :] - heads[None, :, :]) ** 2).sum(axis=2)
            owner = np.argmin(gaps, axis=1)
            shares = np.bincount(owner, minlength=len(heads))
            weak = shares < self.min_share_frac * len(floor_xy) / len(heads)
            if not weak.any():
                return np.asarray(owner, np.intp)
            heads = heads[~weak]
        return None


@cache
def _disk(radius: int) -> npt.NDArray[np.uint8]:
    """The elliptic structuring element of ``radius`` cells (made once; read-only)."""
    disk = np.asarray(
        cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1)), np.uint8
    )
    disk.setflags(write=False)
    return disk


def _percentile_90(values: npt.NDArray[np.float32]) -> float:
    """The 90th percentile of ``values`` as ``np.percentile`` gives it (linear), by partition."""
    at = 0.9 * (len(values) - 1)
    low = int(at)
    high = min(low + 1, len(values) - 1)
    part = np.partition(values, (low, high))
    return float(part[low] + (at - low) * (float(part[high]) - float(part[low])))


def floor_coordinates(points: npt.ArrayLike, plane: GroundPlane) -> tuple[F64, F64]:
    """Camera points (N, 3) as floor coordinates (N, 2: right, forward) and heights (N,)."""
    local = np.asarray(points, np.float64) @ plane.floor_basis()  # one product, 3 axes
    return local[:, :2], local[:, 2] + plane.offset
