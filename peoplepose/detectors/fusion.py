"""fusion: the base detectors combined by domain and reliability, as a cascade, with tracks.

The depth detectors (tabletop, ppm) propose people; hog and face run on the image regions
around the proposals, and on the whole frame every ``full_frame_every_n``-th frame. The
detections of one frame are grouped within ``group_gate_m``; each group's confidence is the
noisy-OR of its sources' weights (reliability x domain x confidence), lowered by the silence
of in-domain sources that looked at it. Groups are tracked (constant-velocity Kalman filter,
gated Hungarian association): a confirmed track bridges frames its sources miss while the
depth image still shows something at its predicted place.

The detector is stateful over the frames of one recording, which must arrive in order;
``reset()`` starts a new recording. A run split into time slices tracks each slice on its
own, so track ids restart at every slice boundary.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any, Protocol

import numpy as np

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.fusion_domain import FrameDomain, domain_weight, silence_weight
from peoplepose.detectors.fusion_groups import Group, Hit, group_hits
from peoplepose.detectors.fusion_params import FusionParams
from peoplepose.detectors.poses import fmt, missing_stream, unavailable
from peoplepose.detectors.tracking import Track, Tracker, TrackerConfig
from peoplepose.frame import CameraModel, Frame
from peoplepose.people import PeoplePose, PeoplePoseList

__all__ = ["FusionDetector", "FusionParams", "crop_frame", "load_source"]

Box = tuple[int, int, int, int]

RGB_SOURCES = ("hog", "face")
HOG_SCALE_PARAM = "resize"
FACE_SIZE_M = 0.16


class BaseDetector(Protocol):
    """What fusion needs of a base detector."""

    name: str
    params: Any

    def detect(self, frame: Frame) -> PeoplePoseList:
        """The people of one frame."""
        ...


def load_source(name: str, params: Any = None) -> BaseDetector:
    """A base detector from the registry by name, with its default parameters unless given."""
    from peoplepose.detectors.base import spec_of  # the registry imports this module

    detector: BaseDetector = spec_of(name).cls(params)
    return detector


def crop_frame(frame: Frame, box: Box) -> Frame:
    """The part ``box`` = (x, y, w, h) of a frame, with the camera model shifted to match."""
    x, y, w, h = box
    cam = frame.camera
    return Frame(
        rgb=None if frame.rgb is None else frame.rgb[y : y + h, x : x + w],
        depth=None if frame.depth is None else frame.depth[y : y + h, x : x + w],
        camera=CameraModel(cam.fx, cam.fy, cam.cx - x, cam.cy - y, w, h),
        stamp_ns=frame.stamp_ns,
        frame_id=frame.frame_id,
        index=frame.index,
    )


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
        self.detectors = {name: load_source(name) for name in self.sources}
        self.tracker = Tracker(
            TrackerConfig(gate_m=p.track_gate_m, confirm_hits=p.confirm_hits, timeout_s=p.timeout_s)
        )
        self._last_stamp: int | None = None
        self._frames = 0

    def reset(self) -> None:
        """Start a new recording: forget the tracks and the frame count."""
        self.tracker.reset()
        self._last_stamp = None
        self._frames = 0

    def detect(self, frame: Frame) -> PeoplePoseList:
        """The fused, tracked people of the next frame of the recording."""
        if missing_stream(frame, self.requires):
            return unavailable(self.name, frame)
        p = self.params
        clamp = getattr(self.detectors.get("tabletop"), "params", None)
        domain = FrameDomain.of(frame, float(getattr(clamp, "max_depth_m", np.inf)))
        hits: dict[str, list[Hit]] = {}
        looked: dict[str, list[Box]] = {}
        full = p.full_frame_every_n > 0 and self._frames % p.full_frame_every_n == 0
        for name in self.sources:
            if name in RGB_SOURCES:
                continue
            hits[name] = self._hits(name, self.detectors[name].detect(frame), domain)
        proposals = group_hits([hits[n] for n in hits], p.group_gate_m)
        if frame.rgb is not None:
            for name in (n for n in self.sources if n in RGB_SOURCES):
                hits[name], looked[name] = self._rgb(name, frame, proposals, domain, full)
        groups = group_hits([hits[n] for n in self.sources if n in hits], p.group_gate_m)
        out = self._track(frame, groups, [self._confidence(g, looked, domain) for g in groups])
        self._frames += 1
        return out

    def _hits(self, name: str, found: PeoplePoseList, domain: FrameDomain) -> list[Hit]:
        p = self.params
        rel = p.reliability(name)
        shift = domain.down * p.face_to_body_m if name == "face" else np.zeros(3)
        # tabletop's own confidence is its human-size check, which domain_weight redoes
        return [
            Hit(
                name,
                pose,
                rel
                * (1.0 if name == "tabletop" else pose.confidence)
                * domain_weight(name, pose, domain, p),
                np.asarray(pose.position) + shift,
            )
            for pose in found.poses
        ]

    def _rgb(
        self, name: str, frame: Frame, proposals: list[Group], domain: FrameDomain, full: bool
    ) -> tuple[list[Hit], list[Box]]:
        """Run an RGB detector around the proposals (and on the whole frame when ``full``)."""
        p = self.params
        h, w = frame.shape
        if full:
            return self._hits(name, self.detectors[name].detect(frame), domain), [(0, 0, w, h)]
        found: list[PeoplePose] = []
        boxes: list[Box] = []
        for group in proposals:
            body = group.best().pose.bbox
            if body[2] == 0 or group.support() < p.roi_min_support:
                continue
            box = grown(body, p.roi_margin_frac, w, h)
            z = float(group.position()[2])
            if name == "face":
                if z > p.face_max_depth_m:
                    continue
                box = (box[0], box[1], box[2], max(1, round(box[3] * 0.4)))
            if box[2] < 16 or box[3] < 16:
                continue
            boxes.append(box)
            detector = self._roi_detector(name, box, frame.camera.fx / z)
            for pose in detector.detect(crop_frame(frame, box)).poses:
                pose.offset_x += box[0]
                pose.offset_y += box[1]
                found.append(pose)
        return self._hits(name, PeoplePoseList(name, found), domain), boxes

    def _roi_detector(self, name: str, box: Box, px_per_m: float) -> BaseDetector:
        """The detector for one proposal box, its image scaled to the person's expected size."""
        base = self.detectors[name]
        if name == "face":
            scale = self.params.roi_face_px / (FACE_SIZE_M * px_per_m)
            width = max(24, round(box[2] * min(scale, 2.0)))
            return load_source(name, replace(base.params, image_width_px=width))
        scale = min(1.0, self.params.roi_hog_height_px / box[3])
        return load_source(name, replace(base.params, **{HOG_SCALE_PARAM: scale}))

    def _confidence(self, group: Group, looked: dict[str, list[Box]], domain: FrameDomain) -> float:
        """Noisy-OR support, lowered by in-domain sources that looked and saw nothing."""
        p = self.params
        confidence = group.support()
        box = group.best().pose.bbox
        z = float(group.position()[2])
        for name in self.sources:
            if name in group.sources or p.veto(name) == 0:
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
            track.score = max(confidence, p.track_decay_frac * track.score)
            if confidence >= p.min_confidence or (
                track.confirmed and track.score >= p.min_confidence
            ):
                out.poses.append(self._pose(group, confidence, track))
        for index in previous - set(assigned.values()):
            track = self.tracker.tracks[index]
            track.score *= p.track_decay_frac
            alive = self._depth_supports(frame, track)
            self.tracker.miss(track, alive)
            if alive and track.confirmed and track.score >= p.min_confidence:
                out.poses.append(self._coasted(track))
        self.tracker.prune()
        return out

    def _depth_supports(self, frame: Frame, track: Track, half_px: int = 4) -> bool:
        """True unless the depth around the track's predicted pixel is all far from it."""
        pos = track.position
        if pos[2] <= 0:
            return False
        u, v = geo.points_to_pixels(frame, pos[None, :])[0]
        depth = geo.depth_of(frame)[
            max(v - half_px, 0) : v + half_px + 1, max(u - half_px, 0) : u + half_px + 1
        ]
        valid = depth[np.isfinite(depth)]
        return valid.size == 0 or bool((np.abs(valid - pos[2]) <= self.params.coast_depth_m).any())

    def _pose(self, group: Group, confidence: float, track: Track) -> PeoplePose:
        best = group.best().pose
        attributes = {"sources": ",".join(group.sources), "track_id": str(track.track_id)}
        if "height_m" in best.attributes:
            attributes["height_m"] = best.attributes["height_m"]
        attributes["detector"] = self.name
        return PeoplePose(
            position=tuple(group.position()),
            confidence=float(np.clip(confidence, 0.0, 1.0)),
            std_dev=group.spread_m(),
            rgb=best.rgb,
            depth=best.depth,
            user=best.user,
            offset_x=best.offset_x,
            offset_y=best.offset_y,
            attributes=attributes,
        )

    def _coasted(self, track: Track) -> PeoplePose:
        pos = track.position
        attributes = {"sources": "track", "track_id": str(track.track_id), "detector": self.name}
        attributes["coasted_s"] = fmt(track.unseen_s)
        return PeoplePose(
            position=(float(pos[0]), float(pos[1]), float(pos[2])),
            confidence=float(np.clip(track.score, 0.0, 1.0)),
            std_dev=float(np.sqrt(np.trace(track.cov[:3, :3]) / 3)),
            attributes=attributes,
        )
