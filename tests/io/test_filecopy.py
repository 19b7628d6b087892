"""Byte ranges copied in the kernel, or in blocks where the kernel cannot, give the same file."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from peoplepose.io import filecopy
from peoplepose.io.output import WritebackWriter


def copy_twice(tmp_path: Path, data: bytes, start: int, length: int) -> bytes:
    source = tmp_path / "source.bin"
    source.write_bytes(data)
    out = tmp_path / "out.bin"
    with source.open("rb") as src, WritebackWriter(out) as dst:
        dst.write(b"head")
        filecopy.copy_range(src, start, length, dst)
        filecopy.copy_range(src, 0, 3, dst)
        dst.write(b"tail")
    return out.read_bytes()


@pytest.fixture(params=["kernel", "blocks"])
def copy_mode(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> str:
    """Each test runs with copy_file_range, and as on a system without it."""
    if request.param == "blocks":
        monkeypatch.delattr(os, "copy_file_range", raising=False)
    monkeypatch.setattr(filecopy, "COPY_BLOCK", 4096)
    return str(request.param)


def test_ranges_land_where_the_writer_is(tmp_path: Path, copy_mode: str) -> None:
    data = os.urandom(3 * 4096 + 17)
    got = copy_twice(tmp_path, data, 5, len(data) - 9)
    assert got == b"head" + data[5:-4] + data[:3] + b"tail"


def test_a_range_past_the_end_of_the_source_is_an_eof_error(tmp_path: Path, copy_mode: str) -> None:
    with pytest.raises(EOFError, match="source ends"):
        copy_twice(tmp_path, b"0123456789", 4, 20)
