"""A person's head-and-shoulders profile: a narrow head above wider shoulders.

A strip cut from a wall or a cupboard is as wide at its top as below it; a person seen from
the front or the back is not: the head (0.12-0.25 m wide) stands on shoulders 0.3-0.55 m
wide (up to 0.65 m across the upper arms hanging at a tall man's sides). Widths are measured
across the line of sight, on the floor, in two height bands below the top of the points: the
head's widest part and the shoulders'.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from peoplepose.detectors.stats import percentile, percentiles

F64 = npt.NDArray[np.float64]
MIN_BAND_POINTS = 6  # fewer points in a band than this say nothing about its width
# a detection's "profile" attribute when it was accepted on a head-and-shoulders profile, or
# on a head and one shoulder, the other hidden by something nearer (HeadAndShoulders.fits_one_side)
PROFILE_CHECKED = "head_and_shoulders"
PROFILE_ONE_SIDE = "head_and_one_shoulder"


@dataclass(frozen=True)
class HeadAndShoulders:
    """The profile's bands and widths; every constant comes from the human body."""

    head_band_m: tuple[float, float] = (0.06, 0.18)  # below the top: brow to mouth, the widest
    shoulder_band_m: tuple[float, float] = (0.3, 0.45)  # acromion to upper arm (~0.82 stature)
    head_width_m: tuple[float, float] = (0.06, 0.25)  # head breadth 0.14-0.17, as sampled
    shoulder_width_m: tuple[float, float] = (0.3, 0.65)  # biacromial to across the arms
    max_head_ratio: float = 0.7  # head breadth / biacromial breadth: 0.35-0.45, so well under
    trim: float = 2.0  # percent of each band's points ignored at each side (stray points)

    def widths(self, local: F64) -> tuple[float, float] | None:
        """The (head, shoulder) widths of floor-frame points (N, 3: right, up, forward), None
        when a band holds too few points."""
        ends = self.band_ends(local)
        if ends is None:
            return None
        (head_lo, head_hi), (sh_lo, sh_hi) = ends
        return head_hi - head_lo, sh_hi - sh_lo

    def band_ends(self, local: F64) -> tuple[tuple[float, float], tuple[float, float]] | None:
        """The (left, right) ends across the line of sight (increasing to the camera's right)
        of the head's and the shoulders' bands, None when a band holds too few points."""
        if len(local) < 2 * MIN_BAND_POINTS:
            return None
        centre = local[:, [0, 2]].mean(axis=0)
        norm = float(np.hypot(centre[0], centre[1]))
        across = np.array([1.0, 0.0]) if norm == 0 else np.array([centre[1], -centre[0]]) / norm
        lateral = local[:, [0, 2]] @ across
        out = []
        for band_m in (self.head_band_m, self.shoulder_band_m):
            band = lateral[self.in_band(local, band_m)]
            if len(band) < MIN_BAND_POINTS:
                return None
            lo, hi = percentiles(band, (self.trim, 100.0 - self.trim))
            out.append((float(lo), float(hi)))
        return out[0], out[1]

    def in_band(self, local: F64, band_m: tuple[float, float]) -> npt.NDArray[np.bool_]:
        """Per point, True within ``band_m`` (from, to) below the top of the points."""
        top = percentile(local[:, 1], 100.0 - self.trim / 2)
        low, high = band_m
        inside: npt.NDArray[np.bool_] = (local[:, 1] <= top - low) & (local[:, 1] >= top - high)
        return inside

    def fits(self, local: F64) -> bool:
        """True when the points have a head of a head's width over shoulders of a person's."""
        widths = self.widths(local)
        if widths is None:
            return False
        head, shoulders = widths
        (head_lo, head_hi), (sh_lo, sh_hi) = self.head_width_m, self.shoulder_width_m
        narrower = head <= self.max_head_ratio * shoulders
        return narrower and head_lo <= head <= head_hi and sh_lo <= shoulders <= sh_hi

    def fits_one_side(self, local: F64, right_hidden: bool) -> bool:
        """True when the points have a head of a head's width and, with one shoulder hidden
        (the right one, or the left), the other reaching out from the head's centre half the
        narrowest shoulders (``shoulder_width_m``) at least and no farther than half the widest."""
        ends = self.band_ends(local)
        if ends is None:
            return False
        (head_left, head_right), (sh_left, sh_right) = ends
        head = head_right - head_left
        middle = (head_left + head_right) / 2
        reach = middle - sh_left if right_hidden else sh_right - middle
        sh_lo, sh_hi = self.shoulder_width_m
        in_head = self.head_width_m[0] <= head <= self.head_width_m[1]
        narrower = head <= self.max_head_ratio * 2 * reach
        return in_head and narrower and sh_lo / 2 <= reach <= sh_hi / 2
