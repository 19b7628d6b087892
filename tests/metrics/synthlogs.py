"""Synthetic recordings for the report tests: labelled, or as a robot log without labels."""

from __future__ import annotations

from pathlib import Path

from mcap.reader import make_reader
from mcap.writer import Writer

from peoplepose.synth import write_recording

LABEL_TOPICS = frozenset({"/camera/user_mask", "/people/ground_truth"})
LAG_NS = 37_000_000


def labelled(out: Path, scene: str = "lab", frames: int = 20, seed: int = 0) -> Path:
    """A small synthetic recording with its labels and ground truth."""
    return write_recording(out, scene=scene, frames=frames, seed=seed, width=320, height=240)


def unlabelled(src: Path, out: Path, lag_ns: int = LAG_NS) -> Path:
    """``src`` without its labels and ground truth, every message logged ``lag_ns`` after its
    stamp, as a recorder does."""
    with src.open("rb") as handle, out.open("wb") as sink:
        writer = Writer(sink)
        writer.start(profile="ros2", library="test")
        ids: dict[str, int] = {}
        for schema, channel, message in make_reader(handle).iter_messages():
            if channel.topic in LABEL_TOPICS:
                continue
            assert schema is not None
            if channel.topic not in ids:
                sid = writer.register_schema(schema.name, schema.encoding, schema.data)
                ids[channel.topic] = writer.register_channel(channel.topic, "cdr", sid)
            writer.add_message(
                ids[channel.topic],
                message.log_time + lag_ns,
                message.data,
                message.publish_time + lag_ns,
            )
        writer.finish()
    return out
