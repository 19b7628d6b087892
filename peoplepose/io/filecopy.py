"""Byte ranges copied between files in the kernel, and early disk writeback of new data."""

from __future__ import annotations

import errno
import os
from typing import IO

COPY_BLOCK = 8 << 20
_NO_KERNEL_COPY = {errno.EXDEV, errno.ENOSYS, errno.EINVAL, errno.EOPNOTSUPP, errno.EBADF}


def start_writeback(fd: int, start: int, length: int) -> None:
    """Ask the kernel to start writing ``length`` bytes at ``start`` of ``fd`` to disk, so a
    later fsync waits on little (on Linux, POSIX_FADV_DONTNEED starts the writeback of dirty
    pages; pages still dirty or being written stay cached). A no-op where unsupported."""
    if length > 0 and hasattr(os, "posix_fadvise"):
        os.posix_fadvise(fd, start, length, os.POSIX_FADV_DONTNEED)


def copy_range(source: IO[bytes], start: int, length: int, out: IO[bytes]) -> None:
    """Append ``length`` bytes of ``source`` from ``start`` to ``out`` (at its position),
    copied by the kernel (``copy_file_range``) where it can, else read and written in blocks.
    Raises EOFError when ``source`` ends first."""
    out.flush()
    position = out.tell()
    done = 0
    kernel = hasattr(os, "copy_file_range")
    while done < length:
        size = min(COPY_BLOCK, length - done)
        copied = 0
        if kernel:
            try:
                copied = os.copy_file_range(
                    source.fileno(), out.fileno(), size, start + done, position + done
                )
            except OSError as err:
                if err.errno not in _NO_KERNEL_COPY:
                    raise
                kernel = False
        if not kernel:
            source.seek(start + done)
            block = source.read(size)
            out.seek(position + done)
            copied = out.write(block)
            out.flush()
        if copied == 0:
            raise EOFError(f"source ends {length - done} bytes before the range at {start} does")
        done += copied
    out.seek(position + length)
    start_writeback(out.fileno(), position, length)
