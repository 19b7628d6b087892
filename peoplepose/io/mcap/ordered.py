"""The messages of an MCAP file in log-time order, across chunks that may overlap in time, or
by a scan of the data section front to back where no chunk is indexed."""

from __future__ import annotations

import heapq
from collections.abc import Collection, Iterator
from typing import Any

from mcap.reader import NonSeekingReader
from mcap.records import ChunkIndex

from peoplepose.io.mcap.chunks import ChunkMessage, Seekable, read_chunk_messages


def scan_messages(handle: Any) -> Iterator[ChunkMessage]:
    """Every message of the data section in stored order, read front to back by ``mcap``'s
    stream reader (a file whose summary indexes no chunk: messages may lie outside chunks)."""
    handle.seek(0)
    for _, channel, message in NonSeekingReader(handle).iter_messages(log_time_order=False):
        data = memoryview(message.data)
        yield ChunkMessage(
            channel.id, message.log_time, message.publish_time, data, message.sequence
        )


def in_log_time_order(
    handle: Seekable,
    chunks: list[ChunkIndex],
    ids: Collection[int | None] | None,
    start_ns: int | None,
    end_ns: int | None,
) -> Iterator[ChunkMessage]:
    """The messages of channels ``ids`` (all: None) in [start, end), merged across ``chunks``
    by (log time, chunk offset, place in the chunk), as ``mcap``'s reader orders them; without
    chunks, from a scan."""

    def keep(message: ChunkMessage) -> bool:
        return (
            (ids is None or message.channel_id in ids)
            and (start_ns is None or message.log_time >= start_ns)
            and (end_ns is None or message.log_time < end_ns)
        )

    if not chunks:
        yield from sorted(filter(keep, scan_messages(handle)), key=lambda m: m.log_time)
        return
    wanted = None if ids is None else set(ids)
    heap: list[tuple[int, int, int, ChunkIndex | ChunkMessage]] = [
        (index.message_start_time, index.chunk_start_offset, -1, index)
        for index in chunks
        if (start_ns is None or index.message_end_time >= start_ns)
        and (end_ns is None or index.message_start_time < end_ns)
        and (
            wanted is None
            or not index.message_index_offsets
            or wanted & index.message_index_offsets.keys()
        )
    ]
    heapq.heapify(heap)
    while heap:
        _, offset, _, item = heapq.heappop(heap)
        if isinstance(item, ChunkIndex):
            messages = read_chunk_messages(handle, item)
            for place, message in enumerate(messages):
                if keep(message):
                    heapq.heappush(heap, (message.log_time, offset, place, message))
        else:
            yield item
