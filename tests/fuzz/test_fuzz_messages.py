"""Valid MCAP containers holding hostile messages: lying sizes, counts and strings in CDR."""

from __future__ import annotations

import random
import struct
from pathlib import Path

import pytest
from fuzz_seeds import CASES, exercise, fuzz_settings
from hypothesis import given
from hypothesis import strategies as st
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

Message = tuple[str, str, bytes, int, bytes]  # topic, schema name, schema, log time, data


class Stored(list[Message]):
    """The seed's messages, with a short repr for failure reports."""

    def __repr__(self) -> str:
        return f"<{len(self)} stored messages>"


@pytest.fixture(scope="session")
def stored(seeds: dict[str, Path]) -> Stored:
    """The messages of the small synthetic recording, with their schemas."""
    out = Stored()
    with seeds["synth_zstd"].open("rb") as handle:
        for schema, channel, message in make_reader(handle).iter_messages():
            assert schema is not None
            out.append((channel.topic, schema.name, schema.data, message.log_time, message.data))
    return out


def write_mcap(path: Path, messages: list[Message]) -> Path:
    """An uncompressed, indexed MCAP of these messages (CDR, ros2msg schemas)."""
    with path.open("wb") as sink:
        writer = Writer(sink, compression=CompressionType.NONE)
        writer.start(profile="ros2", library="fuzz")
        ids: dict[str, int] = {}
        for topic, name, schema, log_time, data in messages:
            if topic not in ids:
                sid = writer.register_schema(name, "ros2msg", schema)
                ids[topic] = writer.register_channel(topic, "cdr", sid)
            writer.add_message(ids[topic], log_time, data, log_time)
        writer.finish()
    return path


def hostile(data: bytes, rng: random.Random) -> bytes:
    """A payload with a lying u32 (size, count or string length), flipped bytes or a cut."""
    choice = rng.randrange(4) if data else 3
    if choice == 0 and len(data) >= 8:
        at = rng.randrange(min(len(data), 96) // 4) * 4
        value = rng.choice([0, 1, 2**31 - 1, 2**32 - 1, 0x40000000, rng.randrange(2**16)])
        return data[:at] + struct.pack("<I", value) + data[at + 4 :]
    if choice == 1:
        out = bytearray(data)
        for _ in range(rng.randint(1, 6)):
            out[rng.randrange(len(out))] = rng.randrange(256)
        return bytes(out)
    if choice == 2:
        return data[: rng.randrange(len(data))]
    return bytes(rng.randrange(256) for _ in range(rng.randrange(64)))


@fuzz_settings(300)
@given(salt=st.integers(0, 2**32 - 1), count=st.integers(1, 4))
def test_hostile_messages_fail_cleanly(
    stored: Stored, case_dir: Path, salt: int, count: int
) -> None:
    """Depth, colour, labels, CameraInfo or ground-truth payloads that lie about themselves."""
    rng = random.Random(salt)
    messages = list(stored)
    for _ in range(count):
        i = rng.randrange(len(messages))
        topic, name, schema, log_time, data = messages[i]
        messages[i] = (topic, name, schema, log_time, hostile(data, rng))
    exercise(write_mcap(case_dir / "hostile.mcap", messages))
    CASES["hostile message"] += 1
