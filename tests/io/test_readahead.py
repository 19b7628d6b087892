"""Chunks read ahead in a thread: same order and errors as reading them in turn, and no thread
or descriptor left behind when the reader stops early."""

from __future__ import annotations

import os
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest
from mcap.reader import make_reader

from peoplepose.errors import ParameterError, RecordingError
from peoplepose.frame import Frame
from peoplepose.io.formats.mcap import McapSource
from peoplepose.io.mcap.guard import PositionalFile
from peoplepose.io.readahead import READ_AHEAD, READ_AHEAD_VARIABLE, prefetched, read_ahead
from peoplepose.io.recording import Recording, open_recording
from peoplepose.synth import write_recording


def prefetch_threads() -> list[threading.Thread]:
    return [t for t in threading.enumerate() if t.name == "peoplepose-prefetch"]


@pytest.mark.parametrize("ahead", [0, 1, 2, 5])
def test_items_come_in_order_with_what_loading_gave(ahead: int) -> None:
    assert list(prefetched(range(20), lambda n: n * n, ahead)) == [(n, n * n) for n in range(20)]
    assert not prefetch_threads()


def test_an_error_in_loading_reaches_the_consumer_at_its_item() -> None:
    loaded: list[int] = []

    def load(n: int) -> int:
        loaded.append(n)
        if n == 3:
            raise ValueError("item 3 is bad")
        return n

    got = []
    with pytest.raises(ValueError, match="item 3 is bad"):
        for item, _ in prefetched(range(10), load, 2):
            got.append(item)
    assert got == [0, 1, 2] and loaded == [0, 1, 2, 3]
    assert not prefetch_threads()


def test_closing_early_stops_loading_and_the_thread() -> None:
    loaded: list[int] = []
    items = prefetched(range(1000), lambda n: loaded.append(n) or n, 2)
    assert next(items) == (0, 0)
    items.close()
    assert not prefetch_threads()
    assert len(loaded) <= 1 + 2 + 1  # the one used, those queued, one waiting to be queued


def test_a_negative_read_ahead_is_refused() -> None:
    with pytest.raises(ValueError, match="ahead must be >= 0"):
        next(prefetched([1], str, -1))


def test_positional_reads_leave_the_file_offset_alone(tmp_path: Path) -> None:
    path = tmp_path / "bytes"
    path.write_bytes(bytes(range(100)))
    with path.open("rb") as handle:
        handle.seek(10)
        view = PositionalFile(handle.fileno(), 50)
        assert view.seek(45) == 45 and view.read(10) == bytes(range(45, 50))
        assert view.read(10) == b""
        assert view.seek(-5, os.SEEK_END) == 45 and view.seek(2, os.SEEK_CUR) == 47
        assert handle.read(3) == bytes([10, 11, 12])
        with pytest.raises(ValueError, match="negative seek"):
            view.seek(-1)


def chunk_offsets(path: Path) -> list[int]:
    with path.open("rb") as handle:
        summary = make_reader(handle).get_summary()
    assert summary is not None
    return sorted(c.chunk_start_offset for c in summary.chunk_indexes)


def test_stopping_a_chunk_read_early_leaves_no_thread_and_no_descriptor(
    tmp_path: Path,
) -> None:
    path = write_recording(tmp_path / "rec.mcap", frames=12, width=320, height=240)
    fds = set(Path("/proc/self/fd").iterdir())
    source = McapSource(path)
    chunks = source.batches(None, (None, None), (None, None))
    first = next(chunks)
    assert first.chunk is not None and first.messages
    chunks.close()
    assert not prefetch_threads()
    source.close()
    assert set(Path("/proc/self/fd").iterdir()) == fds


def test_a_corrupt_chunk_mid_file_ends_the_frames_with_an_error_naming_the_file(
    tmp_path: Path,
) -> None:
    path = write_recording(tmp_path / "rec.mcap", frames=30, width=320, height=240)
    offsets = chunk_offsets(path)
    assert len(offsets) >= 8
    with open_recording(path) as recording:
        whole = [frame.index for frame in copied_frames(recording)]
    data = bytearray(path.read_bytes())
    bad = offsets[-3]
    data[bad + 120 : bad + 160] = bytes(40)  # inside its compressed records
    broken = tmp_path / "broken.mcap"
    broken.write_bytes(bytes(data))
    seen: list[int] = []
    corrupt = pytest.raises(RecordingError, match=r"broken\.mcap: corrupt")
    with corrupt, open_recording(broken) as recording:
        seen.extend(frame.index for frame in copied_frames(recording))
    assert seen == whole[: len(seen)] and 0 < len(seen) < len(whole)
    assert not prefetch_threads()


def test_read_ahead_comes_from_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(READ_AHEAD_VARIABLE, raising=False)
    assert read_ahead() == READ_AHEAD
    monkeypatch.setenv(READ_AHEAD_VARIABLE, "0")
    assert read_ahead() == 0
    monkeypatch.setenv(READ_AHEAD_VARIABLE, "-1")
    with pytest.raises(ParameterError, match="PEOPLEPOSE_READ_AHEAD='-1'"):
        read_ahead()


def copied_frames(recording: Recording) -> Iterator[Frame]:
    """The frames as a run reads them: from every stored chunk (the path that reads chunks
    ahead)."""
    assert recording.copies_chunks
    return recording.frames(stored=recording.stored(every_topic=True))


def frame_bytes(path: Path, monkeypatch: pytest.MonkeyPatch) -> tuple[list[bytes], bool]:
    """Every frame's stamp and pixels, and whether a prefetch thread was started to read them.

    Started, not seen alive: a thread that has read every chunk ahead may end before the first
    frame is looked at, as it does when the machine is busy."""
    started: list[str] = []
    start = threading.Thread.start

    def counting_start(thread: threading.Thread) -> None:
        started.append(thread.name)
        start(thread)

    frames = []
    with monkeypatch.context() as patch:
        patch.setattr(threading.Thread, "start", counting_start)
        with open_recording(path) as recording:
            for frame in copied_frames(recording):
                assert frame.depth is not None and frame.rgb is not None
                stamp = frame.stamp_ns.to_bytes(8)
                frames.append(stamp + frame.depth.tobytes() + frame.rgb.tobytes())
    return frames, "peoplepose-prefetch" in started


@pytest.mark.parametrize("ahead", ["0", "1", "4"])
def test_frames_do_not_depend_on_the_read_ahead(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, ahead: str
) -> None:
    path = write_recording(tmp_path / "rec.mcap", frames=12, width=320, height=240)
    monkeypatch.delenv(READ_AHEAD_VARIABLE, raising=False)
    default, threaded = frame_bytes(path, monkeypatch)
    assert threaded and len(default) == 12
    monkeypatch.setenv(READ_AHEAD_VARIABLE, ahead)
    assert frame_bytes(path, monkeypatch) == (default, ahead != "0")
