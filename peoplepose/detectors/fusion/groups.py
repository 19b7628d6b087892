"""Grouping the base detectors' detections of one frame and merging each group."""

from __future__ import annotations

import operator
from collections.abc import Collection
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from peoplepose.assignment import match
from peoplepose.people import PeoplePose

F64 = npt.NDArray[np.float64]
DEPTH_SOURCES = ("tabletop", "ppm")  # the base detectors that propose people from depth
RGB_SOURCES = ("hog", "face")  # the ones that check proposals in the colour image
SINGLE_SOURCE_STD_M = 0.1


@dataclass(frozen=True)
class Hit:
    """One base detection: its source, pose, weight (reliability x domain x confidence) and
    the body centre it stands for (a face is above it), metres."""

    source: str
    pose: PeoplePose
    weight: float
    position: F64


@dataclass
class Group:
    """Detections of one person by several sources."""

    hits: list[Hit] = field(default_factory=list)
    # the last position() with the hits it was computed from (hits are frozen: the same ones
    # give the same position; fusion asks for it dozens of times a frame)
    _fused: tuple[tuple[Hit, ...], F64] | None = field(
        default=None, init=False, repr=False, compare=False
    )

    @property
    def sources(self) -> tuple[str, ...]:
        """The sources that saw this person."""
        return tuple(h.source for h in self.hits)

    def position(self) -> F64:
        """Reliability-weighted mean position (a new array each call)."""
        hits = tuple(self.hits)
        if self._fused is not None:
            last, known = self._fused
            if len(last) == len(hits) and all(map(operator.is_, last, hits)):
                return known.copy()
        pts = np.array([h.position for h in hits])
        w = np.array([h.weight for h in hits]) + 1e-6
        fused: F64 = (w[:, None] * pts).sum(0) / w.sum()
        self._fused = hits, fused
        return fused.copy()

    def spread_m(self) -> float:
        """Weighted RMS distance of the sources to the fused position (nominal for one)."""
        if len(self.hits) == 1:
            return SINGLE_SOURCE_STD_M
        pts = np.array([h.position for h in self.hits])
        w = np.array([h.weight for h in self.hits]) + 1e-6
        sq = ((pts - self.position()) ** 2).sum(1)
        return float(np.sqrt((w * sq).sum() / w.sum()))

    def support(self) -> float:
        """Noisy-OR of the sources' weights: the chance at least one is right."""
        return 1.0 - float(np.prod([1.0 - min(h.weight, 1.0) for h in self.hits]))

    def support_as_one(self, sources: Collection[str]) -> float:
        """``support`` with the hits of ``sources`` counted as one, their heaviest: sources
        that judge the same evidence the same way are not independent."""
        same = [min(h.weight, 1.0) for h in self.hits if h.source in sources]
        rest = [1.0 - min(h.weight, 1.0) for h in self.hits if h.source not in sources]
        return 1.0 - float(np.prod(rest)) * (1.0 - max(same, default=0.0))

    def best(self) -> Hit:
        """The hit with the highest weight among those with a mask, else the highest."""
        masked = [h for h in self.hits if h.pose.user is not None and h.pose.mask_pixels > 0]
        return max(masked or self.hits, key=lambda h: h.weight)


def suppress(hits: list[Hit], gate_m: float) -> list[Hit]:
    """One source's hits without duplicates: of hits closer than ``gate_m``, the heaviest."""
    kept: list[Hit] = []
    for hit in sorted(hits, key=lambda h: -h.weight):
        if all(np.linalg.norm(hit.position - k.position) > gate_m for k in kept):
            kept.append(hit)
    return kept


def group_hits(
    hits_by_source: list[list[Hit]], gate_m: float, alone: Collection[str] = ()
) -> list[Group]:
    """Groups of detections: each source's hits join the nearest groups by gated Hungarian;
    the hits of a source in ``alone`` start groups of their own (later sources join them)."""
    groups: list[Group] = []
    for source_hits in hits_by_source:
        hits = suppress(source_hits, gate_m)
        if not hits:
            continue
        positions = np.array([h.position for h in hits])
        assigned: dict[int, int] = {}
        if groups and hits[0].source not in alone:
            centres = np.array([g.position() for g in groups])
            result = match(centres, positions, gate_m)
            assigned = {int(d): int(g) for g, d in result.pairs}
        for row, hit in enumerate(hits):
            if row in assigned:
                groups[assigned[row]].hits.append(hit)
            else:
                groups.append(Group([hit]))
    return groups
