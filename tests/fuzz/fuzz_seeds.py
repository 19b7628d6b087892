"""Seed recordings for the fuzz suite: real third-party files and small generated ones."""

from __future__ import annotations

import os
import shutil
import signal
import time
from collections import Counter
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from types import FrameType

from bagmaker import write_bag
from hypothesis import HealthCheck, settings
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer
from mcaptools import copy_messages
from shared_data import SHARED_DATA, shared_data_present

from peoplepose.commands.info import describe
from peoplepose.errors import PeopleposeError
from peoplepose.io.importers import import_uc3m
from peoplepose.io.recording import open_recording
from peoplepose.synth import write_recording

REAL_FILES = (
    "recordings/mcap/amber_soccer_goal_12.mcap",
    "recordings/mcap/rosbag2_talker.mcap",
    "recordings/ros1/example-lz4.bag",
    "recordings/ros1/example-bz2.bag",
    "recordings/ros1/example-unsorted-chunks.bag",
    "recordings/ros1/no-messages.bag",
    "recordings/ros1/uc3m_ar_markers.bag",
)
CASE_SECONDS = 20
CASES: Counter[str] = Counter()


def fuzz_settings(default: int) -> settings:
    """Settings of a fuzz test: PEOPLEPOSE_FUZZ_EXAMPLES cases when set, else ``default``."""
    examples = int(os.environ.get("PEOPLEPOSE_FUZZ_EXAMPLES") or default)
    return settings(
        max_examples=examples, deadline=None, database=None, suppress_health_check=list(HealthCheck)
    )


class CaseTimeoutError(Exception):
    """A fuzz case ran past its time bound."""


@contextmanager
def time_bound(seconds: int = CASE_SECONDS) -> Iterator[None]:
    """Raise CaseTimeoutError in the main thread when the block runs longer than ``seconds``."""

    def expire(signum: int, frame: FrameType | None) -> None:
        raise CaseTimeoutError(f"case ran longer than {seconds} s")

    previous = signal.signal(signal.SIGALRM, expire)
    outer, _ = signal.getitimer(signal.ITIMER_REAL)  # pytest-timeout's timer, if any
    started = time.monotonic()
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
        if outer:
            signal.setitimer(signal.ITIMER_REAL, max(0.01, outer - (time.monotonic() - started)))


def exercise(path: Path) -> int:
    """Open, describe, read the file records, frames and messages of ``path``; the package's
    errors only.

    Returns how many file records, frames and messages were read. Any exception other than a
    PeopleposeError naming ``path`` on one line (or FileNotFoundError) fails the case.
    """
    count = 0
    try:
        with time_bound():
            describe(path)
            with open_recording(path) as rec:
                records = rec.file_records()
                count += len(records.metadata) + len(records.attachments)
                if "depth" in rec.roles:
                    for frame in rec.frames():
                        assert frame.depth.ndim == 2
                        count += 1
                for _ in rec.messages():
                    count += 1
    except PeopleposeError as err:
        assert str(path) in str(err), f"error does not name the file: {err}"
        assert "\n" not in str(err), f"error is more than one line: {err!r}"
    return count


def recompress(
    src: Path, out: Path, compression: CompressionType, chunk_size: int, records: bool = False
) -> Path:
    """A copy of an MCAP file with another chunk compression and chunk size; with
    ``records``, a metadata record and an attachment ahead of the messages."""
    with src.open("rb") as handle, out.open("wb") as sink:
        writer = Writer(sink, compression=compression, chunk_size=chunk_size)
        writer.start(profile="ros2", library="fuzz-seed")
        if records:
            writer.add_metadata("robot", {"name": "fuzz", "site": "lab"})
            writer.add_attachment(1, 2, "calibration.yaml", "application/yaml", b"fx: 525\n")
        copy_messages(writer, make_reader(handle).iter_messages())
        writer.finish()
    return out


def make_seeds(root: Path) -> dict[str, Path]:
    """Every seed by name: generated ones under ``root``, real ones if ../shared/data is there."""
    seeds: dict[str, Path] = {}
    synth = write_recording(root / "synth.mcap", scene="lab", frames=3, width=160, height=120)
    seeds["synth_zstd"] = synth
    seeds["synth_none"] = recompress(synth, root / "synth_none.mcap", CompressionType.NONE, 4096)
    seeds["synth_lz4"] = recompress(
        synth, root / "synth_lz4.mcap", CompressionType.LZ4, 16384, records=True
    )
    if shared_data_present():
        uc3m = root / "uc3m_src"
        uc3m.mkdir()
        for part in (
            "alberto1_rgb.png",
            "alberto1_depth.png",
            "alberto1_depth_params.yaml",
            "alberto1_user_mask.png",
        ):
            shutil.copy(SHARED_DATA / "uc3m" / "depth" / part, uc3m / part)
        seeds["uc3m"] = import_uc3m(uc3m, root / "uc3m.mcap")
    seeds["bag_ros1"] = write_bag(root / "small.bag", "ros1", frames=3, lz4=True)
    seeds["bag_ros2_sqlite"] = write_bag(root / "small_sqlite", "ros2-sqlite3", frames=3, lz4=True)
    seeds["bag_ros2_mcap"] = write_bag(root / "small_ros2mcap", "ros2-mcap", frames=3, lz4=True)
    for rel in REAL_FILES:
        if (SHARED_DATA / rel).is_file():
            seeds[Path(rel).stem] = (SHARED_DATA / rel).resolve()
    return seeds


def storage_file(path: Path) -> Path:
    """The one file of a recording that holds its bytes (a bag folder's storage file)."""
    if path.is_file():
        return path
    return next(p for p in sorted(path.iterdir()) if p.suffix in (".db3", ".mcap"))


def mutated_copy(seed: Path, data: bytes, dest: Path) -> Path:
    """``seed`` copied to ``dest`` with its storage file's bytes replaced by ``data``."""
    if seed.is_file():
        dest.write_bytes(data)
        return dest
    if dest.exists():
        shutil.rmtree(dest)
    shutil.copytree(seed, dest)
    (dest / storage_file(seed).name).write_bytes(data)
    return dest
