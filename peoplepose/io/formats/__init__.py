"""One ``Source`` per input format, picked from the file's own bytes.

``FORMATS`` is the typed table of them; ``open_source`` sniffs a path (MCAP magic,
``#ROSBAG V2.0``, a folder with ``metadata.yaml``) and opens it with the matching one.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path

from peoplepose.errors import RecordingError
from peoplepose.io.formats.mcap import McapSource
from peoplepose.io.formats.rosbag1 import MAGIC as ROSBAG1_MAGIC
from peoplepose.io.formats.rosbag1 import Rosbag1Source
from peoplepose.io.formats.rosbag2 import Rosbag2Source
from peoplepose.io.formats.source import Source
from peoplepose.io.mcap.chunks import FileRecords
from peoplepose.io.mcap.records import MAGIC as MCAP_MAGIC

FORMATS: Mapping[str, Callable[[Path], Source]] = {
    "mcap": McapSource,
    "rosbag1": Rosbag1Source,
    "rosbag2": Rosbag2Source,
}


def sniff(path: Path) -> str:
    """The format of a recording from its own bytes: 'mcap', 'rosbag1' or 'rosbag2'."""
    if path.is_dir():
        if (path / "metadata.yaml").is_file():
            return "rosbag2"
        raise RecordingError(path, "folder is no ROS 2 bag (no metadata.yaml)")
    with path.open("rb") as handle:
        head = handle.read(16)
    if head.startswith(MCAP_MAGIC):
        return "mcap"
    if head.startswith(ROSBAG1_MAGIC):
        return "rosbag1"
    if not head:
        raise RecordingError(path, "empty file, not a recording")
    raise RecordingError(path, "not a recording (neither MCAP nor ROS 1 bag v2.0)")


def open_source(path: Path) -> Source:
    """Open a recording of any supported format; FileNotFoundError for a missing path,
    RecordingError (naming it) for one that cannot be read or is no recording."""
    if not path.exists():
        raise FileNotFoundError(2, "no such file or directory", str(path))
    try:
        return FORMATS[sniff(path)](path)
    except OSError as err:
        raise RecordingError(path, f"cannot read: {err.strerror or err}") from err


__all__ = ["FORMATS", "FileRecords", "McapSource", "Source", "open_source", "sniff"]
