"""Broken and hostile recordings: every case ends in time with data or the package's own error."""

from __future__ import annotations

import random
from pathlib import Path
from typing import NoReturn

import pytest
from fuzz_mutations import KINDS, MCAP_MAGIC, boundaries, mcap_records, mutate
from fuzz_seeds import CASES, exercise, fuzz_settings, mutated_copy, storage_file
from hypothesis import given
from hypothesis import strategies as st
from shared_data import SHARED_DATA, shared_data_dir, shared_data_present

# seeds whose unmutated reading yields this many file records + frames + messages
EXPECTED_READS = {
    "synth_zstd": 18,
    "synth_none": 18,
    "synth_lz4": 20,  # and its metadata record and attachment
    "uc3m": 5,
    "bag_ros1": 12,
    "bag_ros2_sqlite": 12,
    "bag_ros2_mcap": 12,
    "amber_soccer_goal_12": 2,
    "rosbag2_talker": 20,
    "example-lz4": 8647,
    "example-bz2": 8647,
    "example-unsorted-chunks": 3,
    "uc3m_ar_markers": 65,
}
MUTATED_SEEDS = (
    "synth_zstd",
    "synth_none",
    "synth_lz4",
    "uc3m",
    "bag_ros1",
    "bag_ros2_sqlite",
    "bag_ros2_mcap",
    "amber_soccer_goal_12",
    "rosbag2_talker",
    "example-lz4",
    "example-bz2",
    "example-unsorted-chunks",
    "no-messages",
    "uc3m_ar_markers",
)
BOUNDARY_SEEDS = (
    "synth_zstd",
    "synth_none",
    "synth_lz4",
    "uc3m",
    "bag_ros1",
    "bag_ros2_mcap",
    "rosbag2_talker",
    "example-unsorted-chunks",
    "uc3m_ar_markers",
)


def _skip_missing(name: str) -> NoReturn:
    """Skip a test whose seed comes from ../shared/data (the shared reason when it is all gone)."""
    shared_data_dir()
    pytest.skip(f"{name} is not in {SHARED_DATA}")


def _case_path(seed: Path, case_dir: Path, tag: str) -> Path:
    return case_dir / (f"{tag}{seed.suffix}" if seed.is_file() else tag)


def test_every_seed_reads_cleanly(seeds: dict[str, Path]) -> None:
    """The unmutated seeds read in full, so a broad error wrapper hides no bug of ours."""
    missing = set(EXPECTED_READS) - set(seeds)
    assert not {"synth_zstd", "bag_ros1", "bag_ros2_sqlite"} & missing
    assert "uc3m" not in missing or not shared_data_present()
    for name, expected in EXPECTED_READS.items():
        if name in seeds:
            assert exercise(seeds[name]) == expected, name


@pytest.mark.parametrize("name", BOUNDARY_SEEDS)
def test_truncated_at_every_record_boundary(
    seeds: dict[str, Path], case_dir: Path, name: str
) -> None:
    """Cut at every record boundary, and at each boundary with the MCAP end magic put back."""
    if name not in seeds:
        _skip_missing(name)
    seed = seeds[name]
    data = storage_file(seed).read_bytes()
    cuts = boundaries(data)
    assert len(cuts) > 3
    for cut in cuts:
        for tail in (b"", MCAP_MAGIC) if data.startswith(MCAP_MAGIC) else (b"",):
            exercise(mutated_copy(seed, data[:cut] + tail, _case_path(seed, case_dir, "cut")))
            CASES["boundary"] += 1


@pytest.mark.parametrize("name", ("synth_none", "synth_zstd", "bag_ros2_mcap", "rosbag2_talker"))
def test_each_record_removed(seeds: dict[str, Path], case_dir: Path, name: str) -> None:
    """One top-level MCAP record cut out at a time: every offset after it is now wrong."""
    seed = seeds.get(name)
    if seed is None:
        _skip_missing(name)
    data = storage_file(seed).read_bytes()
    for offset, _, length in mcap_records(data):
        cut = data[:offset] + data[offset + 9 + length :]
        exercise(mutated_copy(seed, cut, _case_path(seed, case_dir, "removed")))
        CASES["removed"] += 1


@fuzz_settings(800)
@given(
    name=st.sampled_from(MUTATED_SEEDS),
    kind=st.sampled_from(KINDS),
    rounds=st.integers(1, 3),
    salt=st.integers(0, 2**32 - 1),
)
def test_mutated_recordings_fail_cleanly(
    seeds: dict[str, Path], case_dir: Path, name: str, kind: str, rounds: int, salt: int
) -> None:
    """Random truncation, bit flips, zeroed ranges, shuffled chunks, bad CRCs, lying sizes."""
    seed = seeds.get(name)
    if seed is None:
        return
    rng = random.Random(salt)
    data = storage_file(seed).read_bytes()
    for _ in range(rounds):
        data = mutate(data, rng, kind if rng.random() < 0.7 else rng.choice(KINDS))
    exercise(mutated_copy(seed, data, _case_path(seed, case_dir, "mutated")))
    CASES["mutated"] += 1
