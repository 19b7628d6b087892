"""An MCAP input's metadata and attachment records reach the output MCAP, sliced or not."""

from __future__ import annotations

import logging
import struct
from collections.abc import Callable
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap.writer import Writer
from mcaptools import rewritten

from peoplepose.jobs.runner import run
from peoplepose.pipeline.settings import RunSettings
from peoplepose.synth import write_recording

SETTINGS = RunSettings(detectors=("multimask",))
CALIBRATION = b"camera_matrix: [525, 0, 319.5, 0, 525, 239.5, 0, 0, 1]\n"


def with_file_records(writer: Writer) -> None:
    writer.add_metadata("robot", {"name": "maggie", "site": "uc3m"})
    writer.add_attachment(5, 7, "calibration.yaml", "application/yaml", CALIBRATION)
    writer.add_metadata("session", {"operator": "ana"})


def file_records(path: Path) -> tuple[list[tuple[str, dict[str, str]]], list[tuple]]:
    """(name, entries) of every metadata record and every attachment's fields, CRCs checked,
    with the counts the summary statistics give."""
    with path.open("rb") as handle:
        reader = make_reader(handle, validate_crcs=True)
        metadata = [(m.name, dict(m.metadata)) for m in reader.iter_metadata()]
        attachments = [
            (a.name, a.media_type, a.log_time, a.create_time, bytes(a.data))
            for a in reader.iter_attachments()
        ]
        summary = reader.get_summary()
    assert summary is not None and summary.statistics is not None
    assert summary.statistics.metadata_count == len(metadata)
    assert summary.statistics.attachment_count == len(attachments)
    return metadata, attachments


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("records")
    plain = write_recording(folder / "plain.mcap", frames=18, seed=4, width=96, height=72)
    return rewritten(plain, folder / "robot.mcap", before=with_file_records)


@pytest.mark.parametrize(("slice_frames", "jobs"), [(500, 1), (5, 1), (5, 2)])
def test_metadata_and_attachments_are_copied_once(
    recording: Path,
    tmp_path: Path,
    slice_frames: int,
    jobs: int,
    nothing_lost: Callable[[Path, Path], None],
) -> None:
    out = tmp_path / "out"
    result = run([recording], out, SETTINGS, jobs=jobs, slice_frames=slice_frames, report=False)
    assert not result.failures
    metadata, attachments = file_records(out / "robot.mcap")
    assert metadata == [
        ("robot", {"name": "maggie", "site": "uc3m"}),
        ("session", {"operator": "ana"}),
    ]
    assert attachments == [("calibration.yaml", "application/yaml", 7, 5, CALIBRATION)]
    assert file_records(recording) == (metadata, attachments)
    nothing_lost(recording, out / "robot.mcap")


def test_a_file_without_records_gets_none(recording: Path, tmp_path: Path) -> None:
    plain = recording.parent / "plain.mcap"
    result = run([plain], tmp_path / "out", SETTINGS, jobs=1, slice_frames=5, report=False)
    assert not result.failures
    assert file_records(tmp_path / "out" / "plain.mcap") == ([], [])


def test_verify_names_the_file_records_an_output_lost(recording: Path, tmp_path: Path) -> None:
    from peoplepose.commands.verify import verify

    plain = recording.parent / "plain.mcap"
    assert not run([plain], tmp_path / "out", SETTINGS, jobs=1, report=False).failures
    problems = verify(recording, tmp_path / "out" / "plain.mcap")
    assert problems[:3] == [
        "metadata record 'robot': missing from the output",
        "attachment 'calibration.yaml': missing from the output",
        "metadata record 'session': missing from the output",
    ]
    # plain.mcap numbers its messages, robot.mcap (mcap's Writer, no sequence given) does not
    assert all(": sequence 0 in the input, " in problem for problem in problems[3:]), problems
    assert verify(plain, tmp_path / "out" / "plain.mcap") == []


def record_bytes(path: Path) -> list[bytes]:
    """The stored bytes of every metadata and attachment record, in file order."""
    data = path.read_bytes()
    with path.open("rb") as handle:
        summary = make_reader(handle).get_summary()
    assert summary is not None
    indexes = [*summary.metadata_indexes, *summary.attachment_indexes]
    return [data[i.offset : i.offset + i.length] for i in sorted(indexes, key=lambda i: i.offset)]


def test_the_records_are_copied_as_stored(recording: Path, tmp_path: Path) -> None:
    assert not run([recording], tmp_path / "out", SETTINGS, jobs=1, report=False).failures
    stored = record_bytes(recording)
    assert len(stored) == 3 and record_bytes(tmp_path / "out" / "robot.mcap") == stored


def test_an_index_pointing_at_no_record_is_skipped_with_a_warning_and_the_record_copied(
    recording: Path, tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    data = bytearray(recording.read_bytes())
    with recording.open("rb") as handle:
        summary = make_reader(handle).get_summary()
    assert summary is not None
    robot = next(i for i in summary.metadata_indexes if i.name == "robot")
    fields = struct.pack("<QQ", robot.offset, robot.length)
    at = data.index(fields, summary.chunk_indexes[-1].chunk_start_offset)  # in the summary
    data[at : at + 8] = struct.pack("<Q", robot.offset + 1)
    data[-8 - 4 : -8] = bytes(4)  # the footer's summary CRC: 0, not computed
    lying = tmp_path / "lying.mcap"
    lying.write_bytes(bytes(data))
    with caplog.at_level(logging.WARNING):
        result = run([lying], tmp_path / "out", SETTINGS, jobs=1, report=False)
    assert not result.failures
    assert "metadata index 'robot' points at offset" in caplog.text and "lying.mcap" in caplog.text
    metadata, attachments = file_records(tmp_path / "out" / "lying.mcap")
    # the record the index misses is found in the data section, and copied once
    robot_record = ("robot", {"name": "maggie", "site": "uc3m"})
    assert metadata == [robot_record, ("session", {"operator": "ana"})] and len(attachments) == 1
