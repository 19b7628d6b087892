"""``peoplepose info``: a recording's streams, the role of each, counts, rates and duration."""

from __future__ import annotations

import collections
from pathlib import Path

from peoplepose.io.formats import sniff
from peoplepose.io.recording import open_recording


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
        lines = [
            f"recording  {rec.path}",
            f"encoding   {rec.encoding.value}",
            f"duration   {duration:.3f} s, {total} messages, {len(rec.streams)} topics",
            "",
        ]
        rows = [("topic", "type", "encoding", "count", "rate Hz", "role")]
        for s in rec.streams:
            span = (s.last_ns - s.first_ns) / 1e9
            rate = f"{(s.count - 1) / span:.2f}" if s.count > 1 and span > 0 else "-"
            rows.append((s.topic, s.msgtype, s.encoding or "-", str(s.count), rate, s.role or "-"))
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
        else:
            lines.append("frames     none: no depth stream, this recording cannot be run")
        return "\n".join(lines)
