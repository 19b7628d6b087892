"""The wall cut's gap bridging in one pass gives what bridging gap by gap gives, bit for bit."""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import numpy.typing as npt

from peoplepose.detectors.walls import bridged

NAN = np.float32(np.nan)


def _gap_by_gap(
    wall_range: npt.NDArray[np.float32], column_rad: float, width_m: float
) -> npt.NDArray[np.float32]:
    """The plain way: each gap between known columns interpolated on its own two ends."""
    known = np.flatnonzero(np.isfinite(wall_range))
    if len(known) < 2:
        return wall_range
    out = wall_range.copy()
    for left, right in pairwise(known):
        near = float(min(wall_range[left], wall_range[right]))
        if right - left > 1 and (right - left) * column_rad * near <= width_m:
            between = np.arange(left + 1, right)
            out[between] = np.interp(between, (left, right), wall_range[[left, right]])
    return out


def test_bridging_all_gaps_at_once_equals_bridging_each_on_its_ends() -> None:
    rng = np.random.default_rng(0)
    bridged_some = left_some = 0
    for _ in range(400):
        n = int(rng.integers(1, 260))
        wall = (0.5 + 7.5 * rng.random(n)).astype(np.float32)
        wall[rng.random(n) < rng.random()] = NAN
        column_rad = float(rng.choice([np.radians(0.3), 0.01, 0.1]))
        width_m = float(rng.choice([0.3, 1.0, 2.0]))
        expected = _gap_by_gap(wall, column_rad, width_m)
        got = bridged(wall, column_rad, width_m)
        assert got.dtype == expected.dtype
        assert np.array_equal(got, expected, equal_nan=True)
        filled = np.isfinite(got) & ~np.isfinite(wall)
        bridged_some += int(filled.any())
        inner = ~np.isfinite(got)
        known = np.flatnonzero(np.isfinite(wall))
        if len(known) >= 2:
            left_some += int(inner[known[0] : known[-1]].any())
    assert bridged_some > 50 and left_some > 50  # both narrow gaps and wide ones were met


def test_a_wall_without_two_known_columns_is_returned_as_it_is() -> None:
    lone = np.array([NAN, 3.0, NAN], np.float32)
    assert np.array_equal(bridged(lone, 0.01, 1.0), lone, equal_nan=True)
    gapless = np.array([2.0, 2.1, 2.2], np.float32)
    assert np.array_equal(bridged(gapless, 0.01, 1.0), gapless)
