"""fusion: the base detectors combined by domain and reliability, as a cascade, with tracks.

The depth detectors (tabletop, ppm) propose people; hog and face run on the image regions
around the proposals, and (``full_hog``, ``full_face``; off by default) on the whole frame
every ``full_frame_every_n``-th frame. The detections of one frame are grouped within
``group_gate_m``; each group's confidence is the noisy-OR of its sources' weights
(reliability x domain x confidence), lowered by the silence of in-domain sources that looked
at it. Groups are tracked (constant-velocity Kalman filter,
gated Hungarian association): a confirmed track bridges frames its sources miss while the
depth image still shows something at its predicted place.

The detector is stateful over the frames of one recording, which must arrive in order;
``reset()`` starts a new recording. A run split into time slices tracks each slice on its
own, so track ids restart at every slice boundary.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import replace
from types import MappingProxyType
from typing import Any, Protocol

import numpy as np

from peoplepose.detectors.face import FaceDetector
from peoplepose.detectors.floor import FloorTracker
from peoplepose.detectors.fusion.depth import full_size, share_depth_work, subsampled
from peoplepose.detectors.fusion.domain import (
    FrameDomain,
    domain_weight,
    human_blob,
    silence_weight,
)
from peoplepose.detectors.fusion.flatsides import without_faces, without_fragments
from peoplepose.detectors.fusion.groups import DEPTH_SOURCES, RGB_SOURCES, Group, Hit, group_hits
from peoplepose.detectors.fusion.outlines import as_person, group_shape, pedestal, profiled
from peoplepose.detectors.fusion.params import FusionParams
from peoplepose.detectors.fusion.pieces import (
    beside,
    not_stood_for,
    with_heads,
    without_desks,
    without_pieces,
)
from peoplepose.detectors.fusion.rgb import face_in_box, hog_in_box
from peoplepose.detectors.fusion.seated import SEATED, seated_found
from peoplepose.detectors.fusion.shape import FLAT, PEDESTAL, PERSON, PLANE, POLE
from peoplepose.detectors.fusion.sides import SIDE, SliceLimits, side_cut_ppm, side_found
from peoplepose.detectors.fusion.tracked import coasted_pose, depth_supports, group_pose
from peoplepose.detectors.fusion.tracking import Tracker, TrackerConfig
from peoplepose.detectors.fusion.wallcut import standing_wall_cut
from peoplepose.detectors.hog import HogDetector
from peoplepose.detectors.multimask import MultimaskDetector
from peoplepose.detectors.poses import missing_stream, unavailable
from peoplepose.detectors.ppm import PpmDetector
from peoplepose.detectors.profile import PROFILE_ONE_SIDE
from peoplepose.detectors.tabletop import TabletopDetector
from peoplepose.frame import Frame
from peoplepose.people import PeoplePose, PeoplePoseList

__all__ = ["FusionDetector", "FusionParams", "load_source"]

Box = tuple[int, int, int, int]

DEFAULT_CANNY = (30.0, 90.0)


class BaseDetector(Protocol):
    """What fusion needs of a base detector."""

    name: str
    params: Any

    def detect(self, frame: Frame) -> PeoplePoseList:
        """The people of one frame."""
        ...


SOURCE_CLASSES: Mapping[str, Callable[[Any], BaseDetector]] = MappingProxyType(
    {
        "tabletop": TabletopDetector,
        "ppm": PpmDetector,
        "hog": HogDetector,
        "face": FaceDetector,
        "multimask": MultimaskDetector,
    }
)


def load_source(name: str, params: Any = None) -> BaseDetector:
    """A base detector by name, with its default parameters unless given."""
    return SOURCE_CLASSES[name](params)


def grown(box: Box, margin: float, width: int, height: int) -> Box:
    """A box grown by ``margin`` of its size on each side, clipped to the image."""
    x, y, w, h = box
    dx, dy = round(w * margin), round(h * margin)
    x0, y0 = max(x - dx, 0), max(y - dy, 0)
    x1, y1 = min(x + w + dx, width), min(y + h + dy, height)
    return x0, y0, x1 - x0, y1 - y0


def _contains(outer: Box, inner: Box) -> bool:
    ox, oy, ow, oh = outer
    ix, iy, iw, ih = inner
    return ox <= ix and oy <= iy and ix + iw <= ox + ow and iy + ih <= oy + oh


class FusionDetector:
    """Depth proposals checked by hog and face, weighed by domain, tracked over frames."""

    name = "fusion"
    requires = frozenset({"depth"})

    def __init__(self, params: FusionParams | None = None) -> None:
        self.params = params or FusionParams()
        p = self.params
        self.sources = p.source_list()
        self.detectors = {name: self._source(name) for name in self.sources}
        table = self.detectors.get("tabletop")
        self._canny = (table.params.canny_low, table.params.canny_high) if table else DEFAULT_CANNY
        self.tracker = Tracker(
            TrackerConfig(gate_m=p.track_gate_m, confirm_hits=p.confirm_hits, timeout_s=p.timeout_s)
        )
        self.floors = FloorTracker(from_tf=p.floor_from_tf)
        self._last_stamp: int | None = None
        self._frames = 0

    def _source(self, name: str) -> BaseDetector:
        """A base detector with the parameters fusion runs it with."""
        p = self.params
        base = load_source(name)
        depth = {"split_heads": p.split_heads, "hold_floor": True, "floor_from_tf": p.floor_from_tf}
        if name == "ppm":  # the same pixels as on the full frame, and the same cell threshold
            step = max(1, base.params.step_px // p.depth_step_px)
            scaled = base.params.min_bin_points * (step / base.params.step_px) ** 2
            ppm = replace(base.params, step_px=step, min_bin_points=scaled, **depth)
            if not p.ppm_body_cuts:
                ppm = replace(ppm, cut_walls=False, border_width=False, side_on_width_m=0.0)
            return load_source(name, ppm)
        if name == "tabletop":
            return load_source(name, replace(base.params, **depth))
        if name == "hog":
            full = replace(
                base.params,
                resize=p.full_hog_resize,
                scale=p.full_hog_scale,
                exact_pyramid=p.full_hog_exact,
            )
            return load_source(name, full)
        if name == "face":
            return load_source(name, replace(base.params, image_width_px=p.full_face_width_px))
        return base

    def reset(self) -> None:
        """Start a new recording: forget the tracks, the floor and the frame count."""
        self.tracker.reset()
        self.floors.reset()
        for detector in self.detectors.values():
            reset = getattr(detector, "reset", None)
            if reset is not None:
                reset()
        self._last_stamp = None
        self._frames = 0

    def detect(self, frame: Frame) -> PeoplePoseList:
        """The fused, tracked people of the next frame of the recording."""
        if missing_stream(frame, self.requires):
            return unavailable(self.name, frame)
        p = self.params
        clamp = getattr(self.detectors.get("tabletop"), "params", None)
        small = subsampled(frame, p.depth_step_px)
        floor = self.floors.floor(frame)  # at full resolution, then shared with the small frame
        share_depth_work(frame, small, p.depth_step_px, self._canny)
        found = {
            name: full_size(self.detectors[name].detect(small), frame, p.depth_step_px)
            for name in self.sources
            if name in DEPTH_SOURCES
        }
        domain = FrameDomain.of(frame, float(getattr(clamp, "max_depth_m", np.inf)), floor.plane)
        hits: dict[str, list[Hit]] = {}
        looked: dict[str, list[Box]] = {}
        for name in self.sources:
            if name in RGB_SOURCES:
                continue
            result = found[name] if name in found else self.detectors[name].detect(frame)
            hits[name] = self._hits(name, result, domain)
        if "ppm" in hits and "tabletop" in hits and floor.plane is not None:
            hits["ppm"] = without_pieces(frame, hits["ppm"], hits["tabletop"], floor.plane, p)
        table = self.detectors.get("tabletop")
        if p.side_slices and floor.plane is not None and isinstance(table, TabletopDetector):
            limits = SliceLimits(
                p.side_reach_m,
                p.side_top_min_m,
                p.max_height_m,
                p.max_thickness_m,
                table.params.max_depth_m - p.clamp_margin_m,
                p.side_leg_top_m,
                p.side_foot_m,
            )
            side = side_found(frame, small, floor.plane, table.params, limits, p.depth_step_px)
            hits[SIDE] = beside(self._hits(SIDE, side, domain), hits, floor.plane, p)
            if p.side_flat_faces:
                hits[SIDE] = without_faces(
                    frame, hits[SIDE], floor.plane, p.flat_front_frac, p.side_top_min_m
                )
            if p.side_surface_edges:
                hits[SIDE] = without_fragments(frame, hits[SIDE], domain.view)
        if p.seated_heads and floor.plane is not None:
            top_cut = domain.clamp_m - p.clamp_margin_m if p.top_cut_bodies else 0.0
            seated = seated_found(frame, small, floor.plane, p, self._canny, top_cut)
            bodies = hits.get("ppm", []) + [
                h for h in hits.get("tabletop", []) if human_blob(h.pose, domain, p)
            ]
            hits[SEATED] = not_stood_for(frame, self._hits(SEATED, seated, domain), bodies)
            if p.desk_merges and "tabletop" in hits:
                hits["tabletop"] = without_desks(
                    frame, hits["tabletop"], hits[SEATED], p.group_gate_m
                )
        if SIDE in hits and SEATED in hits and floor.plane is not None:
            hits[SIDE], hits[SEATED] = with_heads(hits[SIDE], hits[SEATED], floor.plane, p)
        proposals = group_hits([hits[n] for n in hits], p.group_gate_m, alone=(SIDE,))
        if frame.rgb is not None:
            for name in (n for n in self.sources if n in RGB_SOURCES):
                ambiguous = self._ambiguous(name, proposals, domain)
                hits[name], looked[name] = self._rgb(
                    name, frame, ambiguous, domain, self._full_frame(name)
                )
        order = [n for n in self.sources if n not in RGB_SOURCES] + [SIDE, SEATED, *RGB_SOURCES]
        groups = group_hits([hits[n] for n in order if n in hits], p.group_gate_m, alone=(SIDE,))
        shapes = [group_shape(frame, g, domain, floor.plane, p) for g in groups]
        shapes = [
            s or (PEDESTAL if pedestal(frame, g, domain, floor.plane, p) else "")
            for g, s in zip(groups, shapes, strict=True)
        ]
        for group, shape in zip(groups, shapes, strict=True):
            if shape == PERSON:  # a tabletop blob with a person's outline is human-sized
                group.hits = [as_person(h, domain, p) for h in group.hits]
        confidences = [
            self._confidence(g, looked, domain, s) for g, s in zip(groups, shapes, strict=True)
        ]
        out = self._track(frame, groups, confidences)
        out.floor = floor.source
        self._frames += 1
        return out

    def _full_frame(self, name: str) -> bool:
        """True on the frames ``name`` runs on the whole image: the first after ``reset()``,
        then every ``full_frame_every_n``-th, face half a period after hog (spread load);
        never when its ``full_hog`` or ``full_face`` is off."""
        p = self.params
        if not (p.full_hog if name == "hog" else p.full_face):
            return False
        n = p.full_frame_every_n
        offset = n // 2 if name == "face" else 0
        return self._frames == 0 or (n > 0 and (self._frames + offset) % n == 0)

    def _ambiguous(self, name: str, proposals: list[Group], domain: FrameDomain) -> list[Group]:
        """The proposals whose report an RGB check of ``name`` can change: all when its
        silence counts (a veto), else those the depth alone leaves below ``roi_max_confidence``."""
        if self.params.veto(name) > 0:
            return proposals
        limit = self.params.roi_max_confidence
        return [g for g in proposals if self._confidence(g, {}, domain) < limit]

    def _hits(self, name: str, found: PeoplePoseList, domain: FrameDomain) -> list[Hit]:
        p = self.params
        rel = p.reliability(name)

        def shift(pose: PeoplePose) -> np.ndarray:
            # a face that already reports its body (it names its face_position) is not moved
            moved = name == "face" and "face_position" not in pose.attributes
            return domain.down * p.face_to_body_m if moved else np.zeros(3)

        # tabletop's own confidence is its human-size check, which domain_weight redoes
        return [
            Hit(
                name,
                pose,
                rel
                * (1.0 if name == "tabletop" else pose.confidence)
                * domain_weight(name, pose, domain, p),
                np.asarray(pose.position) + shift(pose),
            )
            for pose in found.poses
        ]

    def _rgb(
        self, name: str, frame: Frame, proposals: list[Group], domain: FrameDomain, full: bool
    ) -> tuple[list[Hit], list[Box]]:
        """Run an RGB detector around the proposals; when ``full``, on the whole frame, then
        around the proposals it missed (its coarse pass misses small, far people)."""
        h, w = frame.shape
        if not full:
            return self._rois(name, frame, proposals, domain)
        whole = self._hits(name, self.detectors[name].detect(frame), domain)
        gate = self.params.group_gate_m
        missed = [
            g
            for g in proposals
            if all(np.linalg.norm(hit.position - g.position()) > gate for hit in whole)
        ]
        hits, boxes = self._rois(name, frame, missed, domain)
        return whole + hits, [(0, 0, w, h), *boxes]

    def _rois(
        self, name: str, frame: Frame, proposals: list[Group], domain: FrameDomain
    ) -> tuple[list[Hit], list[Box]]:
        """Run an RGB detector on the image regions of the proposals."""
        p = self.params
        h, w = frame.shape
        hits: list[Hit] = []
        boxes: list[Box] = []
        for group in proposals:
            body = group.best().pose.bbox
            position = group.position()
            z = float(position[2])
            # beyond tabletop's near range distance alone weighs its blobs by far_weight
            far = domain.near_weight(z, p)
            if body[2] == 0 or group.support() < p.roi_min_support * far:
                continue
            box = grown(body, p.roi_margin_frac, w, h)
            if name == "face":
                if z > p.face_max_depth_m:
                    continue
                box = (box[0], box[1], box[2], max(1, round(box[3] * p.head_frac)))
                found = (
                    face_in_box(frame, box, z, p.roi_face_px, p.face_size_slack)
                    if (box[2] >= 16 and box[3] >= 16)
                    else None
                )
                weight = 1.0
            else:
                found = hog_in_box(
                    frame, box, p.roi_hog_height_px, p.hog_scale, p.roi_hog_min_score
                )
                weight = 1.0 if domain.whole_body(body, p) else 0.5
            boxes.append(box)
            if found is not None:
                pose = PeoplePose(position=tuple(position), confidence=found)
                hits.append(Hit(name, pose, p.reliability(name) * found * weight, position))
        return hits, boxes

    def _confidence(
        self, group: Group, looked: dict[str, list[Box]], domain: FrameDomain, shape: str = ""
    ) -> float:
        """Noisy-OR support, lowered by in-domain sources that looked and saw nothing. With a
        person's outline (``shape``) tabletop's silence does not count (its blob there was
        merged with what stands near, or cut apart: not empty); a group without a head
        (``FLAT``) counts by ``flat_top_weight``, one with a pedestal's (``PEDESTAL``) by
        ``pedestal_weight``, one with a flat front (``PLANE``) by ``flat_front_weight``, one on
        a pole's stem (``POLE``) by ``pole_weight``."""
        p = self.params
        # tabletop's silence does not count on a person's outline (its blob there was merged
        # or cut apart), on a ppm slice of a body cut by the image side (its blob is too small)
        # nor on ppm's head and one shoulder, the other hidden by something nearer (tabletop's
        # blob of a body cut that way is too small)
        tabletop_blind = (
            shape == PERSON
            or (p.side_ppm and side_cut_ppm(group.hits, domain, p))
            or (p.one_shoulder_tabletop_blind and profiled(group, PROFILE_ONE_SIDE))
            or (p.wall_cut_tabletop_blind and standing_wall_cut(group, p.seated_top_max_m))
        )
        weights = {
            FLAT: p.flat_top_weight,
            PEDESTAL: p.pedestal_weight,
            PLANE: p.flat_front_weight,
            POLE: p.pole_weight,
        }
        # off the floor tabletop and ppm both lack it for the same blob: one source's evidence
        as_one = p.off_floor_as_one and domain.floor_weight(p) < 1
        support = group.support_as_one(DEPTH_SOURCES) if as_one else group.support()
        confidence = support * weights.get(shape, 1.0)
        box = group.best().pose.bbox
        z = float(group.position()[2])
        # seated, or a slice at a side of the view: out of the depth ones' domain
        seated = SEATED in group.sources or SIDE in group.sources
        for name in self.sources:
            if (
                name in group.sources
                or p.veto(name) == 0
                or (tabletop_blind and name == "tabletop")
            ):
                continue
            if seated and name in DEPTH_SOURCES:
                continue
            if name in RGB_SOURCES and not any(_contains(b, box) for b in looked.get(name, [])):
                continue
            confidence *= 1.0 - p.veto(name) * silence_weight(name, box, z, domain, p)
        return confidence

    def _dt(self, frame: Frame) -> float:
        last, self._last_stamp = self._last_stamp, frame.stamp_ns
        if last is None or frame.stamp_ns <= last:
            return self.params.nominal_dt_s
        return (frame.stamp_ns - last) / 1e9

    def _track(self, frame: Frame, groups: list[Group], confidences: list[float]) -> PeoplePoseList:
        p = self.params
        out = PeoplePoseList(self.name, stamp_ns=frame.stamp_ns, frame_id=frame.frame_id)
        self.tracker.predict(self._dt(frame))
        positions = np.array([g.position() for g in groups]).reshape(-1, 3)
        sigmas = np.array([g.spread_m() for g in groups])
        assigned = self.tracker.associate(positions)
        previous = set(range(len(self.tracker.tracks)))
        tracks = self.tracker.update(positions, sigmas, assigned)
        for group, confidence, track in zip(groups, confidences, tracks, strict=True):
            track.score = max(confidence, p.track_hold_frac * track.score)
            if confidence >= p.min_confidence or (
                track.confirmed and track.score >= p.min_confidence
            ):
                out.poses.append(group_pose(self.name, group, confidence, track))
        for index in previous - set(assigned.values()):
            track = self.tracker.tracks[index]
            track.score *= p.track_decay_frac
            alive = depth_supports(frame, track, p.coast_depth_m)
            self.tracker.miss(track, alive)
            if alive and track.confirmed and track.score >= p.min_confidence:
                out.poses.append(coasted_pose(self.name, track))
        self.tracker.prune()
        return out
