"""Outputs that appear only when complete: written under a temporary name beside their final
place (same filesystem), fsynced, then renamed over it; a failure leaves the old file or none."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from types import TracebackType
from typing import Self

from peoplepose.errors import write_failed


def atomic_replace(tmp: Path, final: Path) -> None:
    """fsync ``tmp`` and rename it over ``final``."""
    with tmp.open("rb") as handle:
        os.fsync(handle.fileno())
    tmp.replace(final)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


FILE_MODE = 0o666 & ~_umask()


def temporary_path(final: Path) -> Path:
    """A fresh temporary file beside ``final`` (same filesystem, so the rename is atomic),
    with the permissions an ordinary new file would get (mkstemp's are owner-only)."""
    try:
        fd, name = tempfile.mkstemp(prefix=f".{final.name}.", suffix=".tmp", dir=final.parent)
    except OSError as err:
        raise write_failed(final, err, "cannot write") from err
    try:
        os.fchmod(fd, FILE_MODE)
    finally:
        os.close(fd)
    return Path(name)


@contextlib.contextmanager
def atomic_path(final: Path) -> Iterator[Path]:
    """A temporary path beside ``final`` to write to: renamed over ``final`` (after an fsync)
    when the block ends normally, removed when it raises; an OSError becomes an OutputError
    naming ``final``."""
    tmp = temporary_path(final)
    try:
        yield tmp
        atomic_replace(tmp, final)
    except OSError as err:
        tmp.unlink(missing_ok=True)
        raise write_failed(final, err) from err
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


class AtomicOutput:
    """An output that appears only when complete: ``close()`` on success, ``abort()`` on an
    exception leaving the ``with`` block."""

    def close(self) -> object:
        """Finish the output and move it into place."""
        raise NotImplementedError

    def abort(self) -> None:
        """Drop the unfinished output."""
        raise NotImplementedError

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()
