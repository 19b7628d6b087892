"""The MCAP record layouts this package reads and writes with ``struct``, each written once.

Opcodes come from ``mcap.opcode``; the few records read rarely (header, schema, channel,
statistics, metadata and attachment indexes) are left to ``mcap.records``. A layout named
``*_HEAD`` starts with the record's opcode and length; ``*_FIELDS`` is the body alone.
"""

from __future__ import annotations

import struct

from mcap.opcode import Opcode

MAGIC = b"\x89MCAP0\r\n"
MAX_CHUNK_BYTES = 512 * 2**20
"""The most a chunk may decompress to: a larger claim is refused before anything is allocated."""
COMPRESSIONS = ("", "zstd", "lz4")

RECORD_HEAD = struct.Struct("<BQ")  # opcode, body length: the start of every record
CHUNK_FIELDS = struct.Struct("<QQQII")  # message start, end, uncompressed size, crc, name length
CHUNK_HEAD = struct.Struct("<BQ" + CHUNK_FIELDS.format[1:])
CHUNK_DATA_LENGTH = struct.Struct("<Q")  # after the compression name: the stored bytes' length
MESSAGE_FIELDS = struct.Struct("<HIQQ")  # channel id, sequence, log time, publish time
MESSAGE_HEAD = struct.Struct("<BQ" + MESSAGE_FIELDS.format[1:])
MESSAGE_INDEX_HEAD = struct.Struct("<BQHI")  # opcode, length, channel id, entries' bytes
MESSAGE_INDEX_ENTRY_BYTES = 16  # a log time and an offset
FOOTER = struct.Struct("<BQQQI")  # opcode, length, summary start, summary offsets start, crc
FOOTER_CRC_PART = struct.Struct("<BQQQ")  # the footer bytes its CRC covers
CHUNK_INDEX_HEAD = struct.Struct("<QQQQI")  # start, end, chunk offset, length, offsets' bytes
CHUNK_INDEX_OFFSET = struct.Struct("<HQ")  # channel id, message index offset
CHUNK_INDEX_TAIL = struct.Struct("<QI")  # message index length, compression name length
CHUNK_INDEX_SIZES = struct.Struct("<QQ")  # compressed size, uncompressed size

CHUNK = int(Opcode.CHUNK)
MESSAGE = int(Opcode.MESSAGE)
MESSAGE_INDEX = int(Opcode.MESSAGE_INDEX)
FOOTER_OPCODE = int(Opcode.FOOTER)


def message_index_times(block: bytes | memoryview, start: int, size: int) -> tuple[int, ...]:
    """The log times of a message index record's entries (``size`` bytes from ``start``)."""
    entries = struct.unpack_from(f"<{size // 8}Q", block, start)
    return entries[0::2]  # (log time, offset) pairs
