"""``peoplepose verify IN OUT.mcap``: nothing of the input is lost or altered in the output.

Both files are read with the formats' reference libraries (``commands.contents``). Every input
message must be in the output with the same channel (topic, message encoding, metadata),
schema (name, encoding, data), sequence, log and publish time and bytes; where one is not, the
output message most like it (same topic and log time, else same topic and bytes, else same
log time and bytes) names the fields that differ. Every metadata record and attachment must be
there as it was. The output may add only ``/people/*`` channels, each with one message per
depth frame.
"""

from __future__ import annotations

import dataclasses
import struct
from collections import Counter, defaultdict
from collections.abc import Callable, Hashable, Iterable
from pathlib import Path

from mcap.exceptions import McapError
from rosbags.rosbag1 import ReaderError as Rosbag1ReaderError
from rosbags.rosbag2 import ReaderError as Rosbag2ReaderError

from peoplepose.commands.contents import Contents, FileRecord, StoredMessage, read_contents
from peoplepose.errors import RecordingError
from peoplepose.io.recording import open_recording

PEOPLE_PREFIX = "/people/"
MAX_LISTED = 20
UNREADABLE = (
    McapError,
    Rosbag1ReaderError,
    Rosbag2ReaderError,
    OSError,
    ValueError,
    EOFError,
    KeyError,
    AssertionError,
    struct.error,
)
"""What the mcap and rosbags readers raise on a file they cannot read."""

FIELDS: dict[str, Callable[[StoredMessage], object]] = {
    "topic": lambda m: m.channel.topic,
    "message encoding": lambda m: m.channel.message_encoding,
    "channel metadata": lambda m: m.channel.metadata,
    "schema name": lambda m: m.channel.schema_name,
    "schema encoding": lambda m: m.channel.schema_encoding,
    "schema data": lambda m: m.channel.schema_data,
    "sequence": lambda m: m.sequence,
    "log time": lambda m: m.log_time,
    "publish time": lambda m: m.publish_time,
    "bytes": lambda m: m.data,
}
"""The fields of a message that the output must keep, by the name a problem gives them."""
SHOWN = ("topic", "message encoding", "channel metadata", "schema name", "schema encoding")
"""The fields whose values a problem quotes (the others are digests, or numbers it quotes)."""
PAIRING: tuple[tuple[str, ...], ...] = (
    ("topic", "log time"),
    ("topic", "bytes"),
    ("log time", "bytes"),
)
"""How an unmatched input message finds the output message it became, tried in turn."""


def _compared(message: StoredMessage) -> tuple[str, ...]:
    """The fields of an input message that the comparison checks (the format has them)."""
    return tuple(name for name, get in FIELDS.items() if get(message) is not None)


def _key(message: StoredMessage, names: Iterable[str]) -> tuple[object, ...]:
    return tuple(FIELDS[name](message) for name in names)


def _quoted(value: object) -> str:
    if isinstance(value, tuple):
        value = dict(value)
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _difference(source: StoredMessage, output: StoredMessage, names: list[str]) -> str:
    """``names`` (the fields that differ) with the input's and the output's value."""
    parts = []
    for name in names:
        if name in SHOWN or name in ("sequence", "log time", "publish time"):
            before, after = _quoted(FIELDS[name](source)), _quoted(FIELDS[name](output))
            parts.append(f"{name} {before} in the input, {after} in the output")
        else:
            parts.append(f"{name} differ" if name == "bytes" else f"{name} differs")
    return "; ".join(parts)


@dataclasses.dataclass
class Report:
    """Problems found, counted per concern, each with its first example."""

    counts: Counter[Hashable] = dataclasses.field(default_factory=Counter)
    first: dict[Hashable, str] = dataclasses.field(default_factory=dict)

    def add(self, concern: Hashable, line: str) -> None:
        """Count one problem of ``concern``; ``line`` is kept when it is the first."""
        self.counts[concern] += 1
        self.first.setdefault(concern, line)

    def lines(self) -> list[str]:
        """One line per concern (its count and first example), at most MAX_LISTED."""
        found = [
            line if self.counts[concern] == 1 else f"{line} (and {self.counts[concern] - 1} more)"
            for concern, line in self.first.items()
        ]
        if len(found) > MAX_LISTED:
            found = [*found[:MAX_LISTED], f"... {len(found) - MAX_LISTED} more problems"]
        return found


def _match_messages(
    source: list[StoredMessage], output: list[StoredMessage]
) -> tuple[list[StoredMessage], list[StoredMessage]]:
    """The input messages the output lacks, and the output messages no input message is."""
    expected: dict[tuple[str, ...], Counter[tuple[object, ...]]] = defaultdict(Counter)
    for message in source:
        names = _compared(message)
        expected[names][_key(message, names)] += 1
    extra = []
    for message in output:
        for names, counts in expected.items():
            key = _key(message, names)
            if counts[key] > 0:
                counts[key] -= 1
                break
        else:
            extra.append(message)
    missing = []
    for message in source:
        names = _compared(message)
        key = _key(message, names)
        if expected[names][key] > 0:
            expected[names][key] -= 1
            missing.append(message)
    return missing, extra


def _compare_messages(
    source: list[StoredMessage], output: list[StoredMessage], report: Report
) -> None:
    """Report each input message the output lacks, naming what changed where it can."""
    missing, extra = _match_messages(source, output)
    for pairing in PAIRING:
        if not missing or not extra:
            break
        candidates: dict[tuple[object, ...], list[StoredMessage]] = defaultdict(list)
        for message in reversed(extra):
            candidates[_key(message, pairing)].append(message)
        unpaired = []
        for message in missing:
            found = candidates.get(_key(message, pairing))
            if not found:
                unpaired.append(message)
                continue
            other = found.pop()
            names = [n for n in _compared(message) if FIELDS[n](message) != FIELDS[n](other)]
            line = f"{message.channel.topic} at {message.log_time}: " + _difference(
                message, other, names
            )
            report.add(("altered", message.channel.topic, tuple(names)), line)
        missing = unpaired
        extra = [m for found in candidates.values() for m in reversed(found)]
    for message in missing:
        topic = message.channel.topic
        report.add(("missing", topic), f"{topic} at {message.log_time}: missing from the output")
    for message in extra:
        topic = message.channel.topic
        report.add(("extra", topic), f"{topic} at {message.log_time}: not in the input")


def _compare_records(source: list[FileRecord], output: list[FileRecord], report: Report) -> None:
    """Report each metadata record or attachment of the input that is not in the output as it
    was, and each the output adds."""
    left = Counter(output)
    missing = []
    for record in source:
        if left[record] > 0:
            left[record] -= 1
        else:
            missing.append(record)
    added = list(left.elements())
    for record in missing:
        same = next((r for r in added if (r.kind, r.name) == (record.kind, record.name)), None)
        if same is None:
            line = f"{record.kind} {record.name!r}: missing from the output"
            report.add(("record", record), line)
            continue
        added.remove(same)
        before, after = dict(record.fields), dict(same.fields)
        names = sorted(k for k in before.keys() | after.keys() if before.get(k) != after.get(k))
        changed = "; ".join(
            f"{k} {_quoted(before.get(k))} in the input, {_quoted(after.get(k))} in the output"
            for k in names
        )
        report.add(("record", record), f"{record.kind} {record.name!r} altered: {changed}")
    for record in added:
        report.add(("record", record), f"{record.kind} {record.name!r}: not in the input")


def _read(path: Path, what: str) -> Contents:
    try:
        return read_contents(path)
    except UNREADABLE as err:
        raise RecordingError(path, f"cannot read the {what}: {err}") from err


def verify(source: Path, output: Path) -> list[str]:
    """Differences between ``source`` and the run output ``output`` (empty: all is well).

    Raises what ``open_recording`` raises for ``source`` (which finds its depth stream), and
    RecordingError when either file cannot be read by its format's reference library.
    """
    with open_recording(source) as recording:
        depth = recording.roles.get("depth")
    found, made = _read(source, "input"), _read(output, "output")
    topics = {m.channel.topic for m in found.messages}
    frames = sum(1 for m in found.messages if depth is not None and m.channel.topic == depth.topic)
    people: Counter[str] = Counter()
    kept = []
    for message in made.messages:
        topic = message.channel.topic
        if topic.startswith(PEOPLE_PREFIX) and topic not in topics:
            people[topic] += 1
        else:
            kept.append(message)
    report = Report()
    _compare_records(found.records, made.records, report)
    _compare_messages(found.messages, kept, report)
    for topic in sorted({m.channel.topic for m in kept} - topics):
        report.add(("channel", topic), f"{topic}: a channel the input does not have")
    problems = report.lines()
    if not people:
        problems.append(f"no {PEOPLE_PREFIX}* channels in the output")
    for topic, count in sorted(people.items()):
        if count != frames:
            problems.append(f"{topic} has {count} messages for {frames} depth frames")
    return problems
