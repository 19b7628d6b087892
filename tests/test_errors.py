"""The package's errors: one line naming the file, the concern's class, OSError wrapped."""

from __future__ import annotations

import errno
from pathlib import Path

import pytest

from peoplepose.errors import OutputError, PeopleposeError, RecordingError, write_failed


def test_output_error_names_the_path_like_recording_error() -> None:
    err = OutputError(Path("out/a.mcap"), "output folder does not exist")
    assert str(err) == "out/a.mcap: output folder does not exist"
    assert (err.path, err.what) == ("out/a.mcap", "output folder does not exist")
    assert isinstance(err, PeopleposeError) and not isinstance(err, RecordingError)
    assert str(RecordingError("in.bag", "truncated", "/t")) == "in.bag [/t]: truncated"


def test_write_failed_carries_the_os_reason() -> None:
    err = write_failed("out/x.parquet", OSError(errno.ENOSPC, "No space left on device"))
    assert str(err) == "out/x.parquet: write failed: No space left on device"
    with pytest.raises(OutputError, match=r"^d: cannot write: denied$"):
        raise write_failed("d", PermissionError(errno.EACCES, "denied"), "cannot write")


def test_a_recording_error_quoting_a_many_line_reason_stays_one_line() -> None:
    quoted = 'while parsing a flow sequence\n  in "<unicode string>", line 2\n    ^ (line: 2)'
    err = RecordingError("bag/metadata.yaml", f"cannot load: {quoted}")
    assert str(err) == (
        'bag/metadata.yaml: cannot load: while parsing a flow sequence in "<unicode string>",'
        " line 2 ^ (line: 2)"
    )
    assert err.what == str(err).removeprefix("bag/metadata.yaml: ")
