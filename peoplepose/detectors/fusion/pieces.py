"""Pieces of bodies fusion already stands for, kept from counting as people of their own.

A leaning person's upper body apart from ppm's standing cluster, a side slice beside a depth
hit, a seated head on a slice's arm or on a standing person's mask: each is a part of one
person whom another hit already proposes.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.fusion.domain import covers, lowest_m
from peoplepose.detectors.fusion.groups import DEPTH_SOURCES, Hit, suppress
from peoplepose.detectors.fusion.params import FusionParams
from peoplepose.frame import Frame


def not_stood_for(frame: Frame, seated: list[Hit], bodies: list[Hit]) -> list[Hit]:
    """The seated-heads hits without the standing upper bodies that lie on the mask of one of
    ``bodies`` (ppm's people, tabletop's human-sized blobs): a depth detector already stands
    for that body on the floor, and the upper part alone (its legs seen below a nearer person,
    who hides its middle) can sit more than the gate above it."""
    return [
        h
        for h in seated
        if h.pose.attributes.get("seated") != "false"
        or not any(covers(d.pose, frame, h.position) for d in bodies)
    ]


def without_desks(frame: Frame, blobs: list[Hit], seated: list[Hit], gate_m: float) -> list[Hit]:
    """tabletop's hits without the desks merged with a person seated behind them: a blob whose
    mask holds a seated head's place (``seated`` "true") more than ``gate_m`` from the blob's
    own. The desk and the body touch in the image, so tabletop gives them one blob, whose
    middle lies on the desk, not on that person (whom the head stands for); a person's outline
    on that blob would let it count as human-sized."""

    def desk(blob: Hit) -> bool:
        return any(
            h.pose.attributes.get("seated") == "true"
            and np.linalg.norm(h.position - blob.position) > gate_m
            and covers(blob.pose, frame, h.position)
            for h in seated
        )

    return [b for b in blobs if not desk(b)]


def without_pieces(
    frame: Frame, ppm: list[Hit], blobs: list[Hit], plane: geo.GroundPlane, p: FusionParams
) -> list[Hit]:
    """ppm's hits without the upper parts of bodies that already stand on the floor.

    A person leaning forward (or reaching out) can leave ppm two clusters more than the
    gate apart: one from the feet up, one of head and shoulders above it. The second does
    not reach down to the floor (its lowest points are over ``floating_m`` above it) and
    lies inside the tabletop blob that the first, standing cluster already stands for.
    """
    gate = p.group_gate_m
    if len(ppm) < 2:
        return ppm
    lowest = [lowest_m(h.pose, frame, plane) for h in ppm]
    standing = [h for h, low in zip(ppm, lowest, strict=True) if low <= p.floating_m]

    def piece(hit: Hit) -> bool:
        return any(
            covers(blob.pose, frame, hit.position)
            and any(np.linalg.norm(s.position - blob.position) <= gate for s in standing)
            for blob in blobs
        )

    return [h for h, low in zip(ppm, lowest, strict=True) if low <= p.floating_m or not piece(h)]


def beside(
    side: list[Hit], hits: dict[str, list[Hit]], plane: geo.GroundPlane, p: FusionParams
) -> list[Hit]:
    """The side slices not within ``side_gate_m`` over the floor of a tabletop or ppm hit
    that groups keep (those are pieces of a body already proposed; a source's hit closer
    to a heavier one of its own than ``group_gate_m`` is dropped by the groups). Seated
    heads come after the slices and join their groups (an arm's top can look like one)."""
    up = np.asarray(plane.normal, np.float64)
    gate = p.group_gate_m
    depth = [hs for n, hs in hits.items() if n in DEPTH_SOURCES]
    others = [h.position for hs in depth for h in suppress(hs, gate)]
    if not others:
        return side
    centres = np.array(others)

    def apart(hit: Hit) -> bool:
        gaps = centres - hit.position
        gaps -= np.outer(gaps @ up, up)  # over the floor
        return bool(np.linalg.norm(gaps, axis=1).min() > p.side_gate_m)

    return [h for h in side if apart(h)]


def with_heads(
    side: list[Hit], seated: list[Hit], plane: geo.GroundPlane, p: FusionParams
) -> tuple[list[Hit], list[Hit]]:
    """Side slices merged with the seated heads within ``side_reach_m`` of them over the
    floor (an arm's top at the side can look like a seated head: a piece of the same body,
    more than the group gate above the slice's middle), and the other heads."""
    up = np.asarray(plane.normal, np.float64)
    gate = p.side_reach_m
    taken: set[int] = set()
    merged = []
    for hit in side:
        parts = [hit]
        for k, head in enumerate(seated):
            gap = head.position - hit.position
            if k not in taken and np.linalg.norm(gap - (gap @ up) * up) <= gate:
                parts.append(head)
                taken.add(k)
        weights = np.array([h.weight for h in parts]) + 1e-6
        position = (weights[:, None] * np.array([h.position for h in parts])).sum(0)
        weight = 1.0 - float(np.prod([1.0 - min(h.weight, 1.0) for h in parts]))
        merged.append(replace(hit, weight=weight, position=position / weights.sum()))
    return merged, [h for k, h in enumerate(seated) if k not in taken]
