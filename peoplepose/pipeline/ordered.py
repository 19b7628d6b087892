"""Write input and people messages into one MCAP in one deterministic log-time order."""

from __future__ import annotations

import heapq
from collections.abc import Iterable, Iterator
from typing import NamedTuple

from peoplepose.io.formats.source import StoredBatch
from peoplepose.io.mcap.chunks import StoredChunk
from peoplepose.io.output import AtomicMcapWriter
from peoplepose.io.stored import Channel, Payload, RawMessage

INPUT, PEOPLE = 0, 1


class _Item(NamedTuple):
    """A queued message; items order (in C, as tuples) by log time, kind and arrival, the
    arrival number being unique."""

    log_time_ns: int
    kind: int
    seq: int
    channel: int
    publish_time_ns: int
    data: Payload
    sequence: int


class OrderedWriter:
    """Buffers messages and writes them sorted by (log time, input before people, arrival).

    The reader hands input messages over in log-time order while it looks ahead for
    synchronisation, and a frame's people arrive after that look-ahead; ``flush_through(t)``
    writes everything logged up to ``t`` once nothing earlier can still come. The order is a
    function of the messages alone, so slices of a recording written this way and put one
    after another equal the recording written in one piece. Every input channel keeps its
    own output channel (schema, metadata) and every input message its sequence number.
    """

    def __init__(self, writer: AtomicMcapWriter) -> None:
        self.writer = writer
        self._heap: list[_Item] = []
        self._seq = 0
        self._inputs: dict[Channel, int] = {}
        self._topics: dict[str, int] = {}

    def declare_inputs(self, channels: Iterable[Channel], keep_ids: bool = False) -> None:
        """Register the stored input channels before any message, so that every slice of a
        recording gives them the same ids (its parts can then be put together chunk by chunk);
        ``keep_ids`` gives them (and their schemas) their ids in the input, for copying its
        chunks as stored."""
        for channel in channels:
            self._inputs[channel] = self._input_channel(channel, keep_ids)

    def _input_channel(self, channel: Channel, keep_ids: bool = False) -> int:
        """The output channel of a stored input channel, registered on first use."""
        found = self._inputs.get(channel)
        if found is not None:
            return found
        if channel.schema_id == 0:  # a schemaless MCAP channel
            schema_id = 0
        else:
            schema_id = self.writer.schema(
                channel.schema_name,
                channel.schema_encoding,
                channel.schema_data,
                channel.schema_id if keep_ids else None,
            )
        found = self.writer.channel(
            channel.topic,
            channel.message_encoding,
            schema_id,
            channel.metadata,
            channel.channel_id if keep_ids else None,
        )
        self._inputs[channel] = found
        return found

    def copying(
        self, batches: Iterable[StoredBatch], start_ns: int | None, end_ns: int | None
    ) -> Iterator[StoredBatch]:
        """``batches`` passed on as they come, each first copied into the output: its stored
        chunk as it is, or its messages logged in [start_ns, end_ns)."""
        first = -1 if start_ns is None else start_ns  # log times are >= 0
        after = 1 << 64 if end_ns is None else end_ns
        for batch in batches:
            if batch.chunk is not None:
                self.add_chunk(batch.chunk)
            else:
                for message in batch.messages:
                    if first <= message.log_time_ns < after:
                        self.add_input(message)
            yield batch

    def add_chunk(self, stored: StoredChunk) -> None:
        """Write a stored input chunk as it is, after every queued message that must precede
        it: inputs logged up to its first message and people logged before it."""
        start = stored.index.message_start_time
        heap = self._heap
        while heap and (heap[0].log_time_ns, heap[0].kind) < (start, PEOPLE):
            self._write(heapq.heappop(heap))
        self.writer.copy_chunk(stored)

    def add_input(self, message: RawMessage) -> None:
        """Queue one input message, unchanged, on its stored channel's output channel."""
        stored = message.channel
        if stored is not None:
            channel = self._input_channel(stored)
        else:  # a message made without its channel: one output channel per topic
            channel = self._topics.get(message.topic, -1)
            if channel < 0:
                schema_id = self.writer.schema(
                    message.schema_name, message.schema_encoding, message.schema_data
                )
                channel = self.writer.channel(message.topic, message.message_encoding, schema_id)
                self._topics[message.topic] = channel
        self._push(
            message.log_time_ns,
            INPUT,
            channel,
            message.publish_time_ns,
            message.data,
            message.sequence,
        )

    def add(self, channel: int, log_time_ns: int, data: bytes) -> None:
        """Queue one message this package made (a people list or its annotations)."""
        self._push(log_time_ns, PEOPLE, channel, log_time_ns, data, 0)

    def _push(
        self, log_time: int, kind: int, channel: int, publish: int, data: Payload, sequence: int
    ) -> None:
        item = _Item(log_time, kind, self._seq, channel, publish, data, sequence)
        heapq.heappush(self._heap, item)
        self._seq += 1

    def flush_through(self, log_time_ns: int | None = None) -> None:
        """Write every queued message logged at or before ``log_time_ns`` (None: all)."""
        heap = self._heap
        while heap and (log_time_ns is None or heap[0].log_time_ns <= log_time_ns):
            self._write(heapq.heappop(heap))

    def _write(self, item: _Item) -> None:
        self.writer.write(
            item.channel, item.log_time_ns, item.data, item.publish_time_ns, item.sequence
        )
