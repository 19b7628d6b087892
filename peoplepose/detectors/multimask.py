"""multimask: the user multimask wrapper (the paper's NiTE-based detector)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from peoplepose.detectors.params import Params, param
from peoplepose.detectors.poses import fmt, missing_stream, pose_from_mask, unavailable
from peoplepose.frame import Frame
from peoplepose.people import PeoplePoseList


@dataclass(frozen=True)
class MultimaskParams(Params):
    """Parameters of the multimask wrapper."""

    min_depth_px: int = param(10, "pixels with depth an id needs to count as a person", lo=1)


class MultimaskDetector:
    """Each non-zero id of the labels stream is a person at the median 3-D point of its pixels."""

    name = "multimask"
    requires = frozenset({"depth", "labels"})

    def __init__(self, params: MultimaskParams | None = None) -> None:
        self.params = params or MultimaskParams()

    def detect(self, frame: Frame) -> PeoplePoseList:
        """The people of the frame's user multimask."""
        out = PeoplePoseList(self.name, stamp_ns=frame.stamp_ns, frame_id=frame.frame_id)
        if missing_stream(frame, self.requires):
            return unavailable(self.name, frame)
        assert frame.labels is not None and frame.depth is not None
        ys, xs = np.nonzero(frame.labels)
        if len(ys) == 0:
            return out
        ids = frame.labels[ys, xs]
        order = np.argsort(ids, kind="stable")
        ys, xs, ids = ys[order], xs[order], ids[order]
        starts = np.flatnonzero(np.r_[True, ids[1:] != ids[:-1]])
        cam = frame.camera
        for first, last in zip(starts, np.r_[starts[1:], len(ids)], strict=True):
            uy, ux = ys[first:last], xs[first:last]
            z = frame.depth[uy, ux]
            valid = np.isfinite(z)
            if int(valid.sum()) < self.params.min_depth_px:
                continue
            zv, vx, vy = z[valid], ux[valid], uy[valid]
            position = (
                float(np.median((vx - cam.cx) / cam.fx * zv)),
                float(np.median((vy - cam.cy) / cam.fy * zv)),
                float(np.median(zv)),
            )
            x0, y0 = int(ux.min()), int(uy.min())
            w, h = int(ux.max()) - x0 + 1, int(uy.max()) - y0 + 1
            crop = np.zeros((h, w), np.bool_)
            crop[uy - y0, ux - x0] = True
            attributes = {"user_id": str(int(ids[first])), "depth_px": str(int(valid.sum()))}
            attributes["mask_fill"] = fmt(float(valid.mean()))
            out.poses.append(pose_from_mask(frame, crop, position, 1.0, attributes, (x0, y0, w, h)))
        return out
