"""A chunk whose records do not match its CRC is refused on every read path, naming its offset."""

from __future__ import annotations

import struct
from pathlib import Path

import lz4.frame
import pytest
import zstandard
from mcap.reader import make_reader
from mcap.writer import CompressionType
from mcaptools import rewritten

from peoplepose.cli import main
from peoplepose.errors import ChunkFormatError, RecordingError
from peoplepose.io.mcap.chunks import chunk_messages, chunk_prefix
from peoplepose.io.recording import open_recording
from peoplepose.synth import write_recording

CHUNK_HEAD = 9  # opcode and record length
NAME_LENGTH_AT = CHUNK_HEAD + 28


def _decompressed(compression: CompressionType, stored: bytes) -> bytes | None:
    """The records ``stored`` decompresses to, None where the decompressor refuses it."""
    try:
        if compression is CompressionType.ZSTD:
            return zstandard.ZstdDecompressor().decompressobj().decompress(stored)
        if compression is CompressionType.LZ4:
            return bytes(lz4.frame.decompress(stored))
    except (zstandard.ZstdError, RuntimeError):
        return None
    return stored


def flipped(path: Path, out: Path, compression: CompressionType) -> tuple[Path, int]:
    """``path`` (one chunk) with one byte of the chunk's stored data flipped such that it still
    decompresses to as many bytes, other ones (what a bit flip on a disk can do), and the
    chunk's offset."""
    raw = bytearray(path.read_bytes())
    with path.open("rb") as handle:
        summary = make_reader(handle).get_summary()
    assert summary is not None
    (index,) = summary.chunk_indexes
    start = index.chunk_start_offset
    (name_length,) = struct.unpack_from("<I", raw, start + NAME_LENGTH_AT)
    data_at = start + NAME_LENGTH_AT + 4 + name_length + 8
    stored = bytes(raw[data_at : start + index.chunk_length])
    original = _decompressed(compression, stored)
    assert original is not None and len(original) == index.uncompressed_size
    for at in range(len(stored) // 2, len(stored)):
        changed = bytearray(stored)
        changed[at] ^= 0x20
        found = _decompressed(compression, bytes(changed))
        if found is not None and len(found) == len(original) and found != original:
            raw[data_at + at] ^= 0x20
            out.write_bytes(bytes(raw))
            return out, start
    raise AssertionError("no byte of the chunk flips into other records of the same size")


@pytest.fixture(scope="module")
def source(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("crc")
    return write_recording(folder / "lab.mcap", frames=4, seed=3, width=32, height=24)


COMPRESSIONS = [CompressionType.NONE, CompressionType.ZSTD, CompressionType.LZ4]


@pytest.mark.parametrize("compression", COMPRESSIONS, ids=lambda c: c.name.lower())
def test_a_flipped_byte_in_a_chunk_is_an_error_naming_the_file_and_offset(
    source: Path, tmp_path: Path, compression: CompressionType, capsys: pytest.CaptureFixture[str]
) -> None:
    whole = rewritten(source, tmp_path / "whole.mcap", chunk_size=10**8, compression=compression)
    broken, offset = flipped(whole, tmp_path / "broken.mcap", compression)
    expected = f"chunk at offset {offset}: CRC mismatch"
    with pytest.raises(RecordingError, match=expected) as caught, open_recording(broken) as rec:
        list(rec.messages())
    assert str(broken) in str(caught.value) and "\n" not in str(caught.value)
    with pytest.raises(RecordingError, match=expected), open_recording(broken, peek=True) as rec:
        list(rec.frames())

    assert main(["info", str(broken)]) == 1
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and str(broken) in lines[0] and expected in lines[0]

    with open_recording(whole) as rec:
        assert rec.copies_chunks  # the run copies the chunk as stored: it is checked all the same
    code = main(["run", str(broken), "--out", str(tmp_path / "run"), "--jobs", "1", "--quiet"])
    err = capsys.readouterr().err
    assert code == 1 and str(broken) in err and expected in err
    assert not list((tmp_path / "run").glob("*.mcap"))

    assert main(["info", str(whole)]) == 0


def test_the_chunk_splitters_check_the_crc_only_when_it_is_set(source: Path) -> None:
    with source.open("rb") as handle:
        summary = make_reader(handle).get_summary()
        assert summary is not None
        index = summary.chunk_indexes[0]
        handle.seek(index.chunk_start_offset)
        record = handle.read(index.chunk_length)
    (crc,) = struct.unpack_from("<I", record, CHUNK_HEAD + 24)
    assert crc != 0
    every = chunk_messages(record)
    wrong = bytearray(record)
    struct.pack_into("<I", wrong, CHUNK_HEAD + 24, crc ^ 1)
    with pytest.raises(ChunkFormatError, match="CRC mismatch"):
        chunk_messages(bytes(wrong))
    with pytest.raises(ChunkFormatError, match="CRC mismatch"):
        chunk_prefix(bytes(wrong), lambda found: False, step=1 << 10)
    first = chunk_prefix(bytes(wrong), lambda found: len(found) >= 1, step=1 << 10)
    assert [bytes(m.data) for m in first] == [bytes(m.data) for m in every[: len(first)]]
    struct.pack_into("<I", wrong, CHUNK_HEAD + 24, 0)
    assert [bytes(m.data) for m in chunk_messages(bytes(wrong))] == [bytes(m.data) for m in every]
