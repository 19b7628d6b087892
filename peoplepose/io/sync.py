"""Pair each depth message with the rgb, labels, CameraInfo and ground truth nearest in stamp.

One frame per depth message. The other roles' messages are paired to it by nearest header
stamp within the sync tolerance, chosen among the messages logged within a fixed margin of the
depth message, so a time slice read with that margin pairs exactly as a full read does. The
dynamic transforms (role ``tf``) have no one stamp: every one logged within that margin goes
with the depth message, for the frame's tf to be taken at its stamp.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field

from peoplepose.io.formats.source import StoredBatch
from peoplepose.io.messages.tf import Transform
from peoplepose.io.stored import Payload

SYNC_MARGIN_NS = 250_000_000
SECONDARY_ROLES = ("rgb", "labels", "info", "ground_truth")
TF_ROLE = "tf"


@dataclass(slots=True)
class Candidate:
    """One message of a role: its header stamp, log time and payload (zstd undone); a
    transform message its log time as stamp, and its transforms."""

    stamp: int
    log_time: int
    data: Payload
    transforms: list[Transform] | None = None


@dataclass(slots=True)
class Pairing:
    """A depth message, its frame index, the best message of each other role so far, and the
    transform messages logged within the margin of it."""

    depth: Candidate
    index: int
    best: dict[str, tuple[int, Candidate]] = field(default_factory=dict)
    tf: list[Candidate] = field(default_factory=list)

    def offer(self, role: str, other: Candidate, tolerance: int) -> None:
        """Keep ``other`` for ``role`` when it is within ``tolerance`` and nearer than before."""
        gap = abs(other.stamp - self.depth.stamp)
        if gap > tolerance:
            return
        current = self.best.get(role)
        if current is None or gap < current[0]:
            self.best[role] = (gap, other)

    def message(self, role: str) -> Payload | None:
        """The payload paired for ``role``, None when nothing was near enough."""
        found = self.best.get(role)
        return None if found is None else found[1].data


def read_window(start: int | None, end: int | None, margin: int) -> tuple[int | None, int | None]:
    """The log-time range to read for the frames whose depth lies in [start, end)."""
    return (None if start is None else start - margin, None if end is None else end + margin)


def pairings(
    batches: Iterable[StoredBatch],
    role_of: dict[str, str],
    window: tuple[int | None, int | None],
    tolerance: int,
    first_index: int,
    candidate: Callable[[str, int, Payload], Candidate],
) -> Iterator[Pairing]:
    """The pairings of the depth messages logged in ``window`` = [start, end), in order.

    ``role_of`` maps topics to roles (one is "depth", one may be ``TF_ROLE``);
    ``candidate(topic, log_time, data)`` reads a message's stamp. A pairing is complete, and
    given out, once the stored messages have passed its depth message's log time by
    ``tolerance + SYNC_MARGIN_NS``.
    """
    margin = tolerance + SYNC_MARGIN_NS
    first = -1 if window[0] is None else window[0]  # log times are >= 0
    after = 1 << 64 if window[1] is None else window[1]
    index = first_index
    pending: deque[Pairing] = deque()
    recent: dict[str, deque[Candidate]] = {r: deque() for r in SECONDARY_ROLES}
    transforms: deque[Candidate] = deque()
    for batch in batches:
        for raw in batch.messages:
            now = raw.log_time_ns
            while pending and pending[0].depth.log_time + margin < now:
                yield pending.popleft()
            role = role_of.get(raw.topic)
            if role is None or (role == "depth" and not first <= now < after):
                continue
            item = candidate(raw.topic, now, raw.data)
            if role == "depth":
                entry = Pairing(item, index)
                index += 1
                for other, queue in recent.items():
                    for cand in queue:
                        if cand.log_time >= now - margin:
                            entry.offer(other, cand, tolerance)
                if transforms:
                    entry.tf.extend(c for c in transforms if c.log_time >= now - margin)
                pending.append(entry)
                continue
            if role == TF_ROLE:
                for entry in pending:
                    entry.tf.append(item)
                queue = transforms
            else:
                for entry in pending:
                    if abs(item.stamp - entry.depth.stamp) <= tolerance:
                        entry.offer(role, item, tolerance)
                queue = recent[role]
            queue.append(item)
            while queue and queue[0].log_time < now - margin:
                queue.popleft()
    yield from pending
