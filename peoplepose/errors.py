"""The package's exceptions: one root, one leaf per concern."""

from __future__ import annotations

from pathlib import Path


class PeopleposeError(Exception):
    """Root of every error this package raises on purpose."""


class RecordingError(PeopleposeError):
    """A recording cannot be read: missing, truncated, corrupt or not a recording."""

    def __init__(self, path: str | Path, what: str, topic: str | None = None) -> None:
        self.path = str(path)
        self.topic = topic
        self.what = " ".join(what.split()) if "\n" in what else what  # an error is one line
        where = f"{self.path} [{topic}]" if topic else self.path
        super().__init__(f"{where}: {self.what}")


class StreamError(RecordingError):
    """A stream the work needs is missing, ambiguous or has an unusable encoding."""


class DecodeError(RecordingError):
    """A message could not be decoded into an image, camera model or people list."""


class ParameterError(PeopleposeError, ValueError):
    """A parameter or configuration value is unknown or out of its allowed range."""


class DetectorError(PeopleposeError):
    """A detector failed on a frame."""


class IncompatiblePartsError(RecordingError):
    """Slice parts to be joined give one channel or schema id different meanings."""


class ChunkFormatError(ValueError):
    """A stored MCAP chunk record that does not parse (the readers make it a RecordingError)."""


class OutputError(PeopleposeError):
    """An output cannot be written (permissions, disk full, would overwrite an input)."""

    def __init__(self, path: str | Path, what: str) -> None:
        self.path = str(path)
        self.what = what
        super().__init__(f"{self.path}: {what}")


def write_failed(path: str | Path, err: OSError, doing: str = "write failed") -> OutputError:
    """The OutputError for an OSError while writing ``path``."""
    return OutputError(path, f"{doing}: {err.strerror or err}")


class TableError(PeopleposeError):
    """A table is missing its schema version, has another version, or lacks a column."""


def describe_failure(err: BaseException, path: str | Path) -> str:
    """One line for a failure on ``path``: the package's own message, or type, message, place."""
    if isinstance(err, PeopleposeError | OSError) and str(path) in str(err):
        return str(err)
    if isinstance(err, PeopleposeError):
        return f"{path}: {err}"
    import traceback

    frames = traceback.extract_tb(err.__traceback__)
    where = f" ({Path(frames[-1].filename).name}:{frames[-1].lineno})" if frames else ""
    return f"{path}: {type(err).__name__}: {err}{where}"
