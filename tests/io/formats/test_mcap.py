"""The MCAP source on files the run's own writer never makes: messages outside chunks, and
chunks that overlap in time (read in log-time order, as the mcap library orders them)."""

from __future__ import annotations

from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap.summary import Summary
from mcap.writer import Writer
from mcaptools import copy_messages

from peoplepose.io.recording import open_recording
from peoplepose.synth import write_recording


def _rewrite(src: Path, out: Path, by_topic: bool = False, **options: object) -> Path:
    """``src`` written again by the mcap library's writer with ``options``; ``by_topic``: one
    topic after another, so that the chunks of different topics overlap in time."""
    with src.open("rb") as handle, out.open("wb") as sink:
        writer = Writer(sink, **options)  # type: ignore[arg-type]
        writer.start(profile="ros2", library="test")
        stored = list(make_reader(handle).iter_messages())
        if by_topic:
            stored.sort(key=lambda item: (item[1].topic, item[2].log_time))
        copy_messages(writer, stored)
        writer.finish()
    return out


def _contents(path: Path) -> tuple[list[tuple[str, int, bytes]], list[tuple[int, bytes]]]:
    with open_recording(path) as rec:
        messages = [(m.topic, m.log_time_ns, bytes(m.data)) for m in rec.messages()]
        frames = [(f.stamp_ns, f.depth.tobytes()) for f in rec.frames()]
    return messages, frames


def test_messages_outside_chunks_read_as_the_chunked_file(tmp_path: Path) -> None:
    src = write_recording(tmp_path / "rec.mcap", frames=6, width=160, height=120)
    plain = _rewrite(src, tmp_path / "plain.mcap", use_chunking=False)
    with open_recording(plain) as rec:
        assert not rec.copies_chunks
    messages, frames = _contents(plain)
    assert (messages, frames) == _contents(src) and len(frames) == 6


def test_overlapping_chunks_read_in_log_time_order(tmp_path: Path) -> None:
    src = write_recording(tmp_path / "rec.mcap", frames=6, width=160, height=120)
    mixed = _rewrite(src, tmp_path / "mixed.mcap", by_topic=True, chunk_size=30_000)
    with mixed.open("rb") as handle:
        reader = make_reader(handle)
        expected = [(c.topic, m.log_time, bytes(m.data)) for _, c, m in reader.iter_messages()]
        summary = reader.get_summary()
    assert summary is not None
    starts = [c.message_start_time for c in summary.chunk_indexes]
    assert starts != sorted(starts)  # the chunks really overlap
    with open_recording(mixed) as rec:
        assert not rec.copies_chunks
    messages, frames = _contents(mixed)
    assert messages == expected  # equal log times in file order, as the mcap library has them
    src_messages, src_frames = _contents(src)
    assert frames == src_frames and sorted(messages) == sorted(src_messages)


def test_the_summary_is_parsed_once_and_by_our_reader(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Opening a recording and reading its frames and messages parses the summary section
    once; the mcap library's own summary reader is never asked."""
    from mcap.reader import SeekingReader

    from peoplepose.io.mcap import summary

    path = write_recording(tmp_path / "rec.mcap", frames=4, width=160, height=120)
    parsed: list[int] = []
    real = summary.parse_summary

    def counting(section: bytes) -> Summary:
        parsed.append(len(section))
        return real(section)

    def refuse(self: SeekingReader) -> None:
        raise AssertionError("SeekingReader.get_summary was called")

    monkeypatch.setattr(summary, "parse_summary", counting)
    monkeypatch.setattr(SeekingReader, "get_summary", refuse)
    with open_recording(path) as rec:
        assert len(list(rec.frames())) == 4 and sum(1 for _ in rec.messages())
    assert len(parsed) == 1
