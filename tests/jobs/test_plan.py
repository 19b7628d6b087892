"""Work units: time slices cover a recording exactly once."""

from __future__ import annotations

import itertools
from pathlib import Path

from peoplepose.jobs.plan import file_fingerprint, slice_bounds


def test_one_slice_is_the_whole_recording() -> None:
    assert slice_bounds(10, 20, 1) == [(None, None)]


def test_slices_are_contiguous_and_open_at_both_ends() -> None:
    bounds = slice_bounds(1_000, 9_999, 4)
    assert bounds[0][0] is None
    assert bounds[-1][1] is None
    for (_, end), (start, _) in itertools.pairwise(bounds):
        assert end == start
    inner = [b for pair in bounds for b in pair if b is not None]
    assert inner == sorted(inner)
    assert all(1_000 < b <= 9_999 for b in inner)


def test_fingerprint_follows_the_content(tmp_path: Path) -> None:
    path = tmp_path / "rec.mcap"
    path.write_bytes(b"a" * 100)
    before = file_fingerprint(path)
    assert file_fingerprint(path) == before
    path.write_bytes(b"b" * 100)
    assert file_fingerprint(path) != before
