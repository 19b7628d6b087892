"""Byte-level mutations of recordings: record boundaries, truncation, bit flips, lying sizes."""

from __future__ import annotations

import random
import struct

MCAP_MAGIC = b"\x89MCAP0\r\n"
ROSBAG1_MAGIC = b"#ROSBAG V2.0\n"
CHUNK = 0x06
MESSAGE = 0x05


def mcap_records(data: bytes) -> list[tuple[int, int, int]]:
    """(offset, opcode, length) of each top-level MCAP record, as far as the stream parses."""
    records = []
    pos = len(MCAP_MAGIC)
    while pos + 9 <= len(data):
        opcode = data[pos]
        (length,) = struct.unpack_from("<Q", data, pos + 1)
        if pos + 9 + length > len(data):
            break
        records.append((pos, opcode, length))
        pos += 9 + length
    return records


def rosbag1_records(data: bytes) -> list[tuple[int, int]]:
    """(offset, length) of each ROS 1 bag record: header length, header, data length, data."""
    records = []
    pos = len(ROSBAG1_MAGIC)
    while pos + 4 <= len(data):
        (hlen,) = struct.unpack_from("<I", data, pos)
        dpos = pos + 4 + hlen
        if dpos + 4 > len(data):
            break
        (dlen,) = struct.unpack_from("<I", data, dpos)
        end = dpos + 4 + dlen
        if end > len(data):
            break
        records.append((pos, end - pos))
        pos = end
    return records


def boundaries(data: bytes) -> list[int]:
    """Every record boundary offset of an MCAP or ROS 1 bag file (where a cut is clean)."""
    if data.startswith(MCAP_MAGIC):
        cuts = [off for off, _, _ in mcap_records(data)]
        cuts += [off + 9 for off, _, _ in mcap_records(data)]
        return sorted({len(MCAP_MAGIC), *cuts, len(data) - len(MCAP_MAGIC)})
    if data.startswith(ROSBAG1_MAGIC):
        return sorted({len(ROSBAG1_MAGIC), *(off for off, _ in rosbag1_records(data))})
    return [0, len(data) // 2]


def truncate(data: bytes, offset: int) -> bytes:
    """The first ``offset`` bytes."""
    return data[:offset]


def flip_bits(data: bytes, rng: random.Random, count: int) -> bytes:
    """``count`` random bits flipped."""
    out = bytearray(data)
    for _ in range(count):
        i = rng.randrange(len(out))
        out[i] ^= 1 << rng.randrange(8)
    return bytes(out)


def zero_range(data: bytes, rng: random.Random, size: int) -> bytes:
    """``size`` bytes from a random offset set to zero."""
    start = rng.randrange(len(data))
    out = bytearray(data)
    out[start : start + size] = bytes(len(out[start : start + size]))
    return bytes(out)


def shuffle_records(data: bytes, rng: random.Random) -> bytes:
    """Two top-level MCAP records (chunks when there are two) swapped in place."""
    records = mcap_records(data)
    chunks = [r for r in records if r[1] == CHUNK]
    pool = chunks if len(chunks) >= 2 else records
    if len(pool) < 2:
        return data
    a, b = sorted(rng.sample(pool, 2))
    a_end, b_end = a[0] + 9 + a[2], b[0] + 9 + b[2]
    return (
        data[: a[0]] + data[b[0] : b_end] + data[a_end : b[0]] + data[a[0] : a_end] + data[b_end:]
    )


def lie_length(data: bytes, rng: random.Random, value: int) -> bytes:
    """One top-level record's length field replaced by ``value``."""
    records = mcap_records(data)
    if not records:
        return data
    off, _, _ = rng.choice(records)
    return data[: off + 1] + struct.pack("<Q", value & (2**64 - 1)) + data[off + 9 :]


def chunk_field(data: bytes, rng: random.Random, field: str, value: int) -> bytes:
    """A chunk record's ``uncompressed_size`` (u64) or ``crc`` (u32) replaced by ``value``."""
    chunks = [r for r in mcap_records(data) if r[1] == CHUNK]
    if not chunks:
        return data
    off, _, _ = rng.choice(chunks)
    if field == "uncompressed_size":
        at, fmt = off + 9 + 16, "<Q"
    else:
        at, fmt = off + 9 + 24, "<I"
    size = struct.calcsize(fmt)
    return data[:at] + struct.pack(fmt, value % (1 << (8 * size))) + data[at + size :]


def lie_u32(data: bytes, rng: random.Random, value: int) -> bytes:
    """A random aligned u32 (an array or string length inside a message, say) set to ``value``."""
    if len(data) < 8:
        return data
    at = rng.randrange(len(data) // 4) * 4
    return data[:at] + struct.pack("<I", value % 2**32) + data[at + 4 :]


def mutate(data: bytes, rng: random.Random, kind: str) -> bytes:
    """One mutation of ``kind`` drawn with ``rng``."""
    if not data:
        return data
    if kind == "truncate":
        return truncate(data, rng.randrange(len(data)))
    if kind == "boundary":
        return truncate(data, rng.choice(boundaries(data)))
    if kind == "flip":
        return flip_bits(data, rng, rng.randint(1, 8))
    if kind == "zero":
        return zero_range(data, rng, rng.choice([1, 4, 8, 64, 512, 4096]))
    if kind == "shuffle":
        return shuffle_records(data, rng)
    if kind == "length":
        return lie_length(
            data, rng, rng.choice([0, 1, 2**31, 2**40, 2**64 - 1, rng.randrange(2**20)])
        )
    if kind == "size":
        return chunk_field(
            data, rng, "uncompressed_size", rng.choice([0, 1, 2**34, 2**63, 2**64 - 1])
        )
    if kind == "crc":
        return chunk_field(data, rng, "crc", rng.randrange(1, 2**32))
    if kind == "u32":
        return lie_u32(data, rng, rng.choice([2**31, 2**32 - 1, 0x7FFFFFF0, rng.randrange(2**16)]))
    raise ValueError(kind)


KINDS = ("truncate", "boundary", "flip", "zero", "shuffle", "length", "size", "crc", "u32")
