"""``peoplepose verify IN OUT.mcap``: nothing of the input is lost or altered in the output."""

from __future__ import annotations

import hashlib
from collections import Counter
from pathlib import Path

from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Attachment, Metadata

from peoplepose.errors import RecordingError
from peoplepose.io.recording import open_recording
from peoplepose.io.stored import Payload

PEOPLE_PREFIX = "/people/"
GROUND_TRUTH = "/people/ground_truth"
MAX_LISTED = 20


def _key(topic: str, log_time_ns: int, data: Payload) -> tuple[str, int, bytes]:
    return topic, log_time_ns, hashlib.blake2b(data, digest_size=16).digest()


def _file_records(path: Path) -> tuple[list[Metadata], list[Attachment]]:
    """The metadata and attachment records of an MCAP file, read in full."""
    try:
        with path.open("rb") as handle:
            reader = make_reader(handle)
            return list(reader.iter_metadata()), list(reader.iter_attachments())
    except (McapError, OSError, ValueError, EOFError) as err:
        raise RecordingError(path, f"cannot read its metadata or attachments: {err}") from err


def verify(source: Path, output: Path) -> list[str]:
    """Differences between ``source`` and the run output ``output`` (empty: all is well).

    Every input message must be in the output with the same topic, log time and bytes; the
    output may add only ``/people/*`` channels, each with one message per depth frame. An MCAP
    input's metadata and attachment records must be there as they were. Raises what
    ``open_recording`` raises for ``source``, and RecordingError when ``output`` cannot be read.
    """
    expected: Counter[tuple[str, int, bytes]] = Counter()
    with open_recording(source) as recording:
        depth = recording.roles.get("depth")
        frames = 0 if depth is None else depth.count
        for message in recording.messages():
            expected[_key(message.topic, message.log_time_ns, message.data)] += 1
        has_records = bool(recording.file_records())
    input_topics = {topic for topic, _, _ in expected}
    problems: list[str] = []
    people: Counter[str] = Counter()
    try:
        with output.open("rb") as handle:
            reader = make_reader(handle)
            metadata, attachments = _file_records(source) if has_records else ([], [])
            if list(reader.iter_metadata()) != metadata:
                problems.append("the input's metadata records are not in the output as they were")
            if list(reader.iter_attachments()) != attachments:
                problems.append("the input's attachments are not in the output as they were")
            for _, channel, record in reader.iter_messages():
                topic = channel.topic
                if topic.startswith(PEOPLE_PREFIX) and topic not in input_topics:
                    people[topic] += 1
                    continue
                key = _key(topic, record.log_time, record.data)
                if expected[key] > 0:
                    expected[key] -= 1
                elif len(problems) < MAX_LISTED:
                    problems.append(f"extra or altered message on {topic} at {record.log_time}")
    except (McapError, OSError, ValueError, EOFError) as err:
        raise RecordingError(output, f"cannot read the output: {err}") from err
    missing = [(topic, t) for (topic, t, _), n in expected.items() for _ in range(n)]
    problems += [
        f"missing input message on {topic} at {t}" for topic, t in sorted(missing)[:MAX_LISTED]
    ]
    if len(missing) > MAX_LISTED:
        problems.append(f"... {len(missing) - MAX_LISTED} more missing input messages")
    if not people:
        problems.append("no /people/* channels in the output")
    for topic, count in sorted(people.items()):
        if count != frames:
            problems.append(f"{topic} has {count} messages for {frames} depth frames")
    return problems
