"""What every recording format offers: the ``Source`` protocol, and the parts they share."""

from __future__ import annotations

import dataclasses
from collections.abc import Collection, Iterable, Iterator
from pathlib import Path
from typing import NamedTuple, Protocol

import numpy as np
import numpy.typing as npt
from rosbags.typesys.msg import normalize_msgtype

from peoplepose.io.mcap.chunks import FileRecords, StoredChunk
from peoplepose.io.stored import Channel, RawMessage

Window = tuple[int | None, int | None]
"""A log-time range [start, end) in ns; None leaves that side open."""


class StoredBatch(NamedTuple):
    """Messages read together, in log-time order: one stored chunk's (``chunk`` given when
    the chunk may be copied as it is stored), or a single message (``chunk`` None)."""

    chunk: StoredChunk | None
    messages: list[RawMessage]


class Source(Protocol):
    """A recording file (or bag folder) of one format: its channels and stored messages.

    A source knows nothing of images or roles. Every method raises RecordingError, naming the
    file, when the bytes it reads are broken.
    """

    path: Path
    channels: dict[str, Channel]
    """Per topic: its first stored channel, with the log times of all the topic's channels."""
    stored_channels: list[Channel]
    """Every stored channel (an MCAP's channel records, a bag's connection types), by id."""

    @property
    def copies_chunks(self) -> bool:
        """Whether ``batches`` hands out stored chunks that a copy may take as they are."""
        ...

    def read(
        self, topics: Collection[str] | None, start_ns: int | None, end_ns: int | None
    ) -> Iterator[RawMessage]:
        """Messages of ``topics`` (all when None) with log time in [start, end), in order."""
        ...

    def batches(
        self, topics: Collection[str] | None, window: Window, copy: Window
    ) -> Iterator[StoredBatch]:
        """The messages of ``read(topics, *window)`` in batches: a stored chunk's (with the
        chunk itself when it lies wholly in ``copy``), or one message each."""
        ...

    def first_messages(self, topics: Collection[str], peek: bool) -> dict[str, RawMessage]:
        """The first message (by log time) of each of ``topics`` that has messages; ``peek``:
        read as little as it can and keep nothing for a later read."""
        ...

    def file_records(self) -> FileRecords:
        """The file's metadata and attachment records (an MCAP's; none elsewhere)."""
        ...

    def close(self) -> None:
        """Release the files."""
        ...


def normalise_type(name: str) -> str:
    """``pkg/Type`` or ``pkg/msg/Type`` to ``pkg/msg/Type``."""
    return normalize_msgtype(name) if name.count("/") == 1 else name


def by_topic(stored: Iterable[Channel]) -> dict[str, Channel]:
    """Per topic, its first stored channel (by id), with the log times of all its channels
    (the very channel where the topic has one)."""
    found: dict[str, list[Channel]] = {}
    for channel in sorted(stored, key=lambda c: c.channel_id or 0):
        found.setdefault(channel.topic, []).append(channel)
    return {
        topic: (
            channels[0]
            if len(channels) == 1
            else dataclasses.replace(
                channels[0], times=sorted_times(np.concatenate([c.times for c in channels]))
            )
        )
        for topic, channels in found.items()
    }


def sorted_times(values: Collection[int] | npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
    """Log times as a sorted int64 array."""
    array = values if isinstance(values, np.ndarray) else list(values)
    return np.sort(np.asarray(array, dtype=np.int64))


def one_by_one(
    source: Source, topics: Collection[str] | None, window: Window
) -> Iterator[StoredBatch]:
    """``Source.batches`` of a source without chunks to copy: one message a batch."""
    for raw in source.read(topics, *window):
        yield StoredBatch(None, [raw])


def first_by_reading(source: Source, topics: Collection[str]) -> dict[str, RawMessage]:
    """``Source.first_messages`` by reading from the earliest first message on (topics whose
    first messages lie together, as they usually do, cost one pass)."""
    channels = source.channels
    first = {t: int(channels[t].times[0]) for t in topics if len(channels[t].times)}
    found: dict[str, RawMessage] = {}
    for topic in sorted(first, key=lambda t: (first[t], t)):
        if topic in found:
            continue
        wanted = [t for t in first if t not in found and first[t] >= first[topic]]
        for raw in source.read(wanted, first[topic], None):
            if raw.topic not in found and raw.log_time_ns == first[raw.topic]:
                found[raw.topic] = raw
            if topic in found:
                break
    return found
