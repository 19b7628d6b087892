"""A fusion group's body shape, from the outlines of its depth blobs (``shape.py``)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.fusion.domain import FrameDomain, attribute_m, domain_weight, human_blob
from peoplepose.detectors.fusion.groups import DEPTH_SOURCES, Group, Hit
from peoplepose.detectors.fusion.params import FusionParams
from peoplepose.detectors.fusion.shape import (
    LAYER_M,
    PERSON,
    PLANE,
    POLE,
    BodyLimits,
    Outline,
    outline,
)
from peoplepose.detectors.heads import HeadSplit, floor_coordinates
from peoplepose.frame import Frame


def body_limits(p: FusionParams, hidden_shoulders: bool | None = None) -> BodyLimits:
    """The outline of a person by fusion's parameters (a top as high as a human blob's);
    ``hidden_shoulders`` overrides the parameter of that name."""
    hidden = p.hidden_shoulders if hidden_shoulders is None else hidden_shoulders
    return BodyLimits(
        p.head_min_m, p.head_max_m, p.min_height_m, p.max_height_m, p.shoulder_ratio, hidden
    )


def group_shape(
    frame: Frame, group: Group, domain: FrameDomain, plane: geo.GroundPlane | None, p: FusionParams
) -> str:
    """The group's body shape from its depth blobs' outlines (``BodyLimits.verdict``). A blob
    cut by the top or a side of the depth in view can still show a head (cut at the brow),
    but its flat top may be the cut's: a cut can take the head out of view. Within
    tabletop's clamp, where its silence tells, shoulders hidden by something nearer do not
    count (``hidden_shoulders``), and a group tabletop missed whose ppm blob is cut by a
    side of the depth in view is a person when that blob holds a head (``side_cut_heads``).
    With ``flat_front_weight`` or ``pole_weight`` below 1 every group with the support to be
    reported (``min_confidence``) is measured: one whose blobs stand on a pole's stem is
    ``POLE`` (``BodyLimits.pole``; a plant's crown can look like a head), one without a
    person's outline whose blobs have flat fronts and no heads is ``PLANE``
    (``BodyLimits.plane``); with ``cut_head_fronts`` so is one whose person's outline is
    only on blobs cut at the top and a side of the depth in view."""
    weighed = p.flat_front_weight < 1 or p.pole_weight < 1
    if not p.body_outline or plane is None:
        return ""
    telling = _telling(group, domain, p)
    # the weights only lower what this frame could report
    weighed = weighed and group.support() >= p.min_confidence
    if not (telling or weighed):
        return ""
    depth = [h for h in group.hits if h.source in DEPTH_SOURCES]
    poles = weighed and p.pole_weight < 1
    ends, layers = p.stem_mask_ends, round(p.pole_length_m / LAYER_M)
    outlines = [
        (
            outline(h.pose, frame, plane, stem=poles, stem_ends=ends, stem_layers=layers),
            _cut(h, domain, p),
        )
        for h in depth
    ]
    looked = float(group.position()[2]) <= domain.clamp_m - p.clamp_margin_m
    limits = body_limits(p, p.hidden_shoulders and looked)
    verdict = limits.verdict(
        [o for o, _ in outlines if o], [o for o, cut in outlines if o and not cut]
    )
    stems = [
        replace(o, stem_m=np.inf) if _side_cut_stem(h, o, domain, p) else o
        for h, (o, _) in zip(depth, outlines, strict=True)
        if o
    ]
    if poles and limits.pole(stems, p.pole_max_m, p.pole_measured_only):
        return POLE
    # a head seen only on blobs cut at the top and a side, in a corner of the view, may be the
    # corner's: across a wall strip or a cabinet's face it leaves a head-wide top over wider
    # "shoulders", where a body's front there keeps its relief
    cut_head = verdict == PERSON and p.cut_head_fronts
    if cut_head:
        cut_head = not any(
            limits.person(o)
            for h, (o, _) in zip(depth, outlines, strict=True)
            if o and not (domain.cut_top(h.pose.bbox, p) and domain.cut_side(h.pose.bbox, p))
        )
    if (verdict != PERSON or cut_head) and weighed and p.flat_front_weight < 1:
        measured = [
            (h, o, domain.cut_top(h.pose.bbox, p))
            for h, (o, _) in zip(depth, outlines, strict=True)
            if o
        ]
        topped = [cut for _, _, cut in measured]
        headless = limits.plane(
            [replace(o, front_frac=1.0) for _, o, _ in measured], topped, p.flat_front_frac
        )
        if headless:  # only then is the front worth measuring
            faces = [_front(h, frame, plane, p) for h, _, _ in measured]
            if limits.plane([o for o in faces if o], topped, p.flat_front_frac):
                return PLANE
    if not telling:
        return ""
    if verdict or not (p.side_cut_heads and looked) or "tabletop" in group.sources:
        return verdict
    ppm = [h for h in depth if h.source == "ppm"]
    return PERSON if any(_head_at_side(h, frame, domain, plane, p) for h in ppm) else ""


def profiled(group: Group, profile: str) -> bool:
    """True when one of the group's ppm hits was accepted on ``profile`` (``profiled_hits``)."""
    return bool(profiled_hits(group, profile))


def profiled_hits(group: Group, profile: str) -> list[Hit]:
    """The group's ppm hits accepted on ``profile`` (the ``profile`` attribute of ppm's
    ``HeadAndShoulders`` checks: a blob cut from a wall, a seated top)."""
    return [
        h for h in group.hits if h.source == "ppm" and h.pose.attributes.get("profile") == profile
    ]


def _front(hit: Hit, frame: Frame, plane: geo.GroundPlane, p: FusionParams) -> Outline | None:
    """A depth hit's outline with its front measured: with ``corner_fronts``, a share of
    ``corner_front_frac`` on two vertical planes at right angles (``corner_fraction``) is its
    front's share."""
    shape = outline(hit.pose, frame, plane, front=True, corner=p.corner_fronts)
    if shape is None or not shape.corner_frac >= p.corner_front_frac:  # NaN: not measured
        return shape
    return replace(shape, front_frac=max(shape.front_frac, shape.corner_frac))


def pedestal(
    frame: Frame, group: Group, domain: FrameDomain, plane: geo.GroundPlane | None, p: FusionParams
) -> bool:
    """True when every depth blob of the group not cut by the top or a side of the depth in
    view tops out no higher than a seated head (``seated_top_max_m``), with a top wider than
    any head (``head_max_m``) and a trunk narrower than ``trunk_ratio`` x its shoulders: a
    person that low (seated, crouching) has a trunk, with the arms beside it, about as wide as
    the shoulders; the small robot's column under its 0.4 m head box is 0.24 m. With
    ``side_cut_pedestals`` a blob cut by the left or right side with its top in view is judged
    too (``_side_cut_top_in_view``)."""
    if p.pedestal_weight >= 1 or plane is None:
        return False
    whole = [
        h
        for h in group.hits
        if h.source in DEPTH_SOURCES
        and (
            not _cut(h, domain, p) or (p.side_cut_pedestals and _side_cut_top_in_view(h, domain, p))
        )
    ]
    if not whole or any(attribute_m(h.pose, "height_m") > p.seated_top_max_m for h in whole):
        return False
    shapes = [outline(h.pose, frame, plane) for h in whole]
    return all(
        o is not None
        and o.top_m <= p.seated_top_max_m
        and o.head_m > p.head_max_m
        and o.trunk_m < p.trunk_ratio * o.shoulders_m
        for o in shapes
    )


def as_person(hit: Hit, domain: FrameDomain, p: FusionParams) -> Hit:
    """A tabletop hit weighed as a human-sized blob (its group has a person's outline, a finer
    check than the blob's box); other hits as they are."""
    if hit.source != "tabletop":
        return hit
    weight = p.rel_tabletop * domain_weight("tabletop", hit.pose, domain, p, person=True)
    return replace(hit, weight=weight)


def _head_at_side(
    hit: Hit, frame: Frame, domain: FrameDomain, plane: geo.GroundPlane, p: FusionParams
) -> bool:
    """True when a depth hit cut by the left or right side of the depth in view holds a head
    in its height map (``heads.py``: a maximum at a person's height with the shoulders below
    it all round). The side takes part of the head and the shoulders out of view, so its
    outline cannot show their widths, and tabletop drops the part (smaller than its smallest
    blob, or merged with the neighbour it touches)."""
    if not domain.cut_side(hit.pose.bbox, p) or hit.pose.user is None:
        return False
    if hit.pose.mask_pixels == 0:
        return False
    ys, xs = np.nonzero(hit.pose.user)
    points = geo.pixels_to_points(frame, xs + hit.pose.offset_x, ys + hit.pose.offset_y)
    points = points[np.isfinite(points).all(axis=1)]
    return len(HeadSplit().heads(*floor_coordinates(points, plane))) > 0


def _side_cut_top_in_view(hit: Hit, domain: FrameDomain, p: FusionParams) -> bool:
    """True when the hit's box reaches the left or right side of the depth in view but not
    its top: the side may have cut its stem to a sliver (never a pole's), its top is its own."""
    box = hit.pose.bbox
    return domain.cut_side(box, p) and not domain.cut_top(box, p)


def _side_cut_stem(hit: Hit, shape: Outline, domain: FrameDomain, p: FusionParams) -> bool:
    """True when ``side_cut_stems`` takes the hit's stem for the side's cut: its box reaches
    the left or right side with its top in view, and (``side_cut_shoulders``) its shoulders in
    view are narrower than ``min_width_m`` (False for NaN: none measured)."""
    if not (p.side_cut_stems and _side_cut_top_in_view(hit, domain, p)):
        return False
    return not (p.side_cut_shoulders and shape.shoulders_m >= p.min_width_m)


def _cut(hit: Hit, domain: FrameDomain, p: FusionParams) -> bool:
    """True when the hit's box reaches the top or a side of the depth in view."""
    box = hit.pose.bbox
    return domain.cut_top(box, p) or domain.cut_side(box, p)


def _telling(group: Group, domain: FrameDomain, p: FusionParams) -> bool:
    """True when the group's shape can change its confidence (the outline is not measured
    otherwise): flat tops weigh, or tabletop missed it, or its tabletop blob is not
    human-sized by its box."""
    if p.flat_top_weight < 1:
        return True
    blobs = [h for h in group.hits if h.source == "tabletop"]
    if not blobs:
        return p.veto_tabletop > 0 and "tabletop" in p.source_list()
    return not all(human_blob(h.pose, domain, p) for h in blobs)
