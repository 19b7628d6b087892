"""``peoplepose info``: a recording's streams, the role of each, counts, rates and duration."""

from __future__ import annotations

import collections
from pathlib import Path

from peoplepose.io.formats import sniff
from peoplepose.io.recording import open_recording
from peoplepose.io.stored import Channel


def _shared_topics(channels: list[Channel]) -> list[str]:
    """A line per channel of each topic that several channels share (the table counts them
    together)."""
    per_topic: dict[str, list[Channel]] = {}
    for channel in channels:
        per_topic.setdefault(channel.topic, []).append(channel)
    return [
        f"{c.topic} #{c.channel_id}: {c.schema_name or '-'} ({c.message_encoding}), "
        f"{len(c.times)} messages"
        for shared in per_topic.values()
        if len(shared) > 1
        for c in shared
    ]


def describe(
    path: Path,
    rgb_topic: str | None = None,
    depth_topic: str | None = None,
    info_topic: str | None = None,
    labels_topic: str | None = None,
) -> str:
    """A readable summary of a recording's streams and the roles chosen for them; raises
    what ``open_recording`` raises (FileNotFoundError, RecordingError, StreamError), and
    RecordingError for a ROS 1 bag any of whose message records is corrupt."""
    with open_recording(
        path,
        rgb_topic=rgb_topic,
        depth_topic=depth_topic,
        info_topic=info_topic,
        labels_topic=labels_topic,
    ) as rec:
        if sniff(rec.path) == "rosbag1":  # opening reads its index, not its records: read them
            collections.deque(rec.messages(), maxlen=0)
        first, last = rec.time_range()
        duration = (last - first) / 1e9
        total = sum(s.count for s in rec.streams)
        channels = rec.stored_channels()
        wire = {c.topic: c.message_encoding for c in reversed(channels)}
        encodings = ", ".join(sorted({c.message_encoding for c in channels})) or "-"
        lines = [
            f"recording  {rec.path}",
            f"encoding   {encodings}",
            f"duration   {duration:.3f} s, {total} messages, {len(rec.streams)} topics",
            "",
        ]
        rows = [("topic", "type", "wire", "encoding", "count", "rate Hz", "role")]
        for s in rec.streams:
            span = (s.last_ns - s.first_ns) / 1e9
            rate = f"{(s.count - 1) / span:.2f}" if s.count > 1 and span > 0 else "-"
            kind = (s.topic, s.msgtype or "-", wire[s.topic], s.encoding or "-")
            rows.append((*kind, str(s.count), rate, s.role or "-"))
        widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
        for row in rows:
            lines.append(
                "  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)).rstrip()
            )
        lines.append("")
        if "depth" in rec.roles:
            missing = [r for r in ("rgb", "labels", "info") if r not in rec.roles]
            note = f" (no {', '.join(missing)})" if missing else ""
            tol = rec.tolerance_ns / 1e6
            lines.append(
                f"frames     {rec.roles['depth'].count}{note}, sync tolerance {tol:.1f} ms"
            )
            if "info" not in rec.roles:
                lines.append("camera     no CameraInfo: Kinect defaults (525, 525, 319.5, 239.5)")
        elif not total:
            lines.append("frames     none: the recording holds no messages")
        else:
            lines.append(
                "frames     none: no depth stream (no RGB-D), this recording cannot be run"
            )
        lines.extend(f"channel    {line}" for line in _shared_topics(channels))
        records = rec.file_records()
        if records:
            lines.append(
                f"records    {len(records.attachments)} attachment, {len(records.metadata)} "
                "metadata (copied into the output)"
            )
        return "\n".join(lines)
