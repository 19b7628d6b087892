"""Which stream plays which role (rgb, depth, info, labels, ground_truth), by type and encoding."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from peoplepose.errors import StreamError
from peoplepose.io.images import COLOUR_ENCODINGS, DEPTH_ENCODINGS, LABEL_ENCODINGS
from peoplepose.io.messages import foxglove
from peoplepose.io.messages.tf import TF_TYPES

IMAGE = "sensor_msgs/msg/Image"
COMPRESSED = "sensor_msgs/msg/CompressedImage"
CAMERA_INFO = "sensor_msgs/msg/CameraInfo"
PEOPLE = "people_msgs/msg/PeoplePoseList"
GROUND_TRUTH_TOPIC = "/people/ground_truth"
ROLES = ("depth", "rgb", "labels", "info", "ground_truth")
TF_TOPICS = {"tf": "/tf", "tf_static": "/tf_static"}
"""The transform roles and their topics (REP 105 names the two; a namespaced tree is not read)."""
LABEL_WORDS = ("user", "label", "mask")
ROS_KIND = {
    foxglove.RAW_IMAGE: IMAGE,
    foxglove.COMPRESSED_IMAGE: COMPRESSED,
    foxglove.CAMERA_CALIBRATION: CAMERA_INFO,
}
"""The sensor_msgs type that a Foxglove SDK type stands for when roles are chosen."""


def ros_kind(msgtype: str) -> str:
    """``msgtype``, or the sensor_msgs type it stands for (``foxglove.RawImage``: Image)."""
    return ROS_KIND.get(msgtype, msgtype)


@dataclass(frozen=True)
class StreamInfo:
    """One topic of a recording; ``msgtype`` is normalised to ``pkg/msg/Type``."""

    topic: str
    msgtype: str
    role: str | None
    encoding: str | None
    count: int
    first_ns: int
    last_ns: int


def candidate_role(topic: str, msgtype: str, encoding: str | None) -> str | None:
    """The role a stream could play, from its type, image encoding and topic name."""
    enc = (encoding or "").lower()
    msgtype = ros_kind(msgtype)
    if msgtype == CAMERA_INFO:
        return "info"
    if msgtype == PEOPLE:
        return "ground_truth" if topic == GROUND_TRUTH_TOPIC else None
    if msgtype == IMAGE:
        if enc in LABEL_ENCODINGS and any(w in topic.lower() for w in LABEL_WORDS):
            return "labels"
        if enc in DEPTH_ENCODINGS:
            return "depth"
        return "rgb" if enc in COLOUR_ENCODINGS | {"8uc4", "rgba8", "bgra8"} else None
    if msgtype == COMPRESSED:
        if "compresseddepth" in enc:
            return "depth"
        return "rgb" if any(f in enc for f in ("jpeg", "jpg", "png")) else None
    return None


def _score(
    role: str, topic: str, msgtype: str, encoding: str | None, depth: str | None
) -> tuple[int, ...]:
    name = topic.lower()
    words = {"depth": ("depth",), "rgb": ("rgb", "color", "colour", "image")}.get(role, ())
    named = sum(w in name for w in words)
    raw = int(ros_kind(msgtype) == IMAGE)
    colour = int((encoding or "").lower() not in ("mono8", "8uc1"))
    near = 0
    if role == "info" and depth is not None:
        near = len(_common_prefix(topic, depth))
    return (near, named, raw, colour)


def _common_prefix(a: str, b: str) -> str:
    parts = []
    for x, y in zip(a.split("/"), b.split("/"), strict=False):
        if x != y:
            break
        parts.append(x)
    return "/".join(parts)


def tf_roles(streams: Mapping[str, tuple[str, int]]) -> dict[str, str]:
    """Role ("tf", "tf_static") -> topic, for the transform topics of ``streams`` (topic ->
    (msgtype, count)) that hold messages of a transform type."""
    return {
        role: topic
        for role, topic in TF_TOPICS.items()
        if topic in streams and streams[topic][0] in TF_TYPES and streams[topic][1] > 0
    }


def choose_roles(
    path: str | Path,
    streams: Mapping[str, tuple[str, str | None, int]],
    overrides: Mapping[str, str | None],
) -> dict[str, str]:
    """Role -> topic. ``streams`` maps topic -> (msgtype, encoding, count); overrides win."""
    chosen: dict[str, str] = {}
    for role, topic in overrides.items():
        if topic is None:
            continue
        if topic not in streams:
            known = ", ".join(sorted(streams)) or "none"
            raise StreamError(path, f"no topic {topic!r} for {role} (topics: {known})", topic)
        msgtype, encoding, _ = streams[topic]
        found = candidate_role(topic, msgtype, encoding)
        fits = found == role or (
            role in ("labels", "rgb", "depth")
            and found is not None
            and ros_kind(msgtype) in (IMAGE, COMPRESSED)
        )
        if role == "info":
            fits = ros_kind(msgtype) == CAMERA_INFO
        if not fits:
            msg = f"cannot use {msgtype} ({encoding or 'no encoding'}) as the {role} stream"
            raise StreamError(path, msg, topic)
        chosen[role] = topic
    taken = set(chosen.values())
    for role in ROLES:
        if role in chosen:
            continue
        options = [
            t
            for t, (mt, enc, count) in streams.items()
            if t not in taken and count > 0 and candidate_role(t, mt, enc) == role
        ]
        if options:
            best = max(
                sorted(options),
                key=lambda t: _score(role, t, streams[t][0], streams[t][1], chosen.get("depth")),
            )
            chosen[role] = best
            taken.add(best)
    return chosen
