"""ppm: the polar-perspective map detector (points binned on the floor in polar cells)."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.humans import dims_text, human_box
from peoplepose.detectors.params import Params, param
from peoplepose.detectors.poses import fmt, missing_stream, pose_from_mask, unavailable
from peoplepose.frame import Frame
from peoplepose.people import PeoplePoseList


@dataclass(frozen=True)
class PpmParams(Params):
    """Parameters of the polar-perspective map (paper values as defaults)."""

    step_px: int = param(2, "reproject every n-th pixel in both directions", 1, 16)
    fov_deg: float = param(60.0, "angular field of view of the polar grid", 1.0, 180.0)
    min_range_m: float = param(0.0, "nearest range of the polar grid", 0.0, 50.0)
    max_range_m: float = param(15.0, "farthest range of the polar grid", 0.0, 50.0)
    angle_bins: int = param(200, "bins of the polar grid across the field of view", 4, 4000)
    range_bins: int = param(200, "bins of the polar grid along the range", 4, 4000)
    min_bin_points: float = param(50.0, "points a bin needs at step 1 (divided by step^2)", 0.0)
    dilate_px: int = param(1, "dilation radius of the occupied bins (bins)", 0, 20)
    projection: str = param("ground", "plane the points are projected on", choices=("ground", "xz"))
    plane_distance_m: float = param(0.05, "RANSAC inlier distance of the ground plane", 0.005, 0.5)
    fallback_camera_height_m: float = param(1.0, "floor below the camera when none is seen", 0, 5)
    min_width_m: float = param(0.3, "narrowest person box", 0.0, 5.0)
    max_width_m: float = param(1.0, "widest person box", 0.0, 5.0)
    min_height_m: float = param(1.2, "lowest person box (top above the floor)", 0.0, 5.0)
    max_height_m: float = param(2.1, "tallest person box", 0.0, 5.0)
    min_thickness_m: float = param(0.0, "thinnest person box (front to back)", 0.0, 5.0)
    max_thickness_m: float = param(1.0, "thickest person box", 0.0, 5.0)


class PpmDetector:
    """Points on the floor in a polar grid; dense cells grouped; human-sized groups kept."""

    name = "ppm"
    requires = frozenset({"depth"})

    def __init__(self, params: PpmParams | None = None) -> None:
        self.params = params or PpmParams()

    def floor(self, frame: Frame) -> geo.GroundPlane:
        """The plane the points are projected on: the ground plane, or the camera's x-z plane."""
        p = self.params
        plane = None
        if p.projection == "ground":
            plane = geo.ground_plane(frame, p.plane_distance_m)
        return plane or geo.GroundPlane.camera_axes(p.fallback_camera_height_m)

    def detect(self, frame: Frame) -> PeoplePoseList:
        """The human-sized groups of dense polar cells."""
        if missing_stream(frame, self.requires):
            return unavailable(self.name, frame)
        p = self.params
        out = PeoplePoseList(self.name, stamp_ns=frame.stamp_ns, frame_id=frame.frame_id)
        grid_pts = geo.sampled_points(frame, p.step_px)
        valid = np.isfinite(grid_pts[..., 2])
        pts = grid_pts[valid].astype(np.float64)
        plane = self.floor(frame)
        right, forward, _ = plane.axes()
        side, ahead = pts @ right, pts @ forward
        rng = np.hypot(side, ahead)
        half = np.radians(p.fov_deg) / 2
        angle = np.arctan2(side, ahead)
        ai = np.floor((angle + half) / (2 * half) * p.angle_bins).astype(np.intp)
        ri = np.floor((rng - p.min_range_m) / (p.max_range_m - p.min_range_m + 1e-9) * p.range_bins)
        ri = ri.astype(np.intp)
        inside = (ai >= 0) & (ai < p.angle_bins) & (ri >= 0) & (ri < p.range_bins)
        cell = np.where(inside, ri * p.angle_bins + ai, -1)
        counts = np.bincount(cell[inside], minlength=p.range_bins * p.angle_bins)
        occupied = (counts > p.min_bin_points / p.step_px**2).reshape(p.range_bins, p.angle_bins)
        grid = np.asarray(occupied, np.uint8)
        if p.dilate_px > 0:
            size = 2 * p.dilate_px + 1
            grid = np.asarray(cv2.dilate(grid, np.ones((size, size), np.uint8)), np.uint8)
        labels, kept, _ = geo.components(grid)
        if not kept:
            return out
        # reverse map: every point takes the component of its (undilated) cell
        point_label = np.where(
            inside & occupied.reshape(-1)[np.maximum(cell, 0)],
            labels.reshape(-1)[np.maximum(cell, 0)],
            0,
        )
        order = np.argsort(point_label, kind="stable")
        sorted_labels = point_label[order]
        bounds = np.searchsorted(sorted_labels, np.arange(labels.max() + 2))
        check = human_box(p)
        pixel_index = np.flatnonzero(valid.reshape(-1))
        small_w = grid_pts.shape[1]
        for label in kept:
            members = order[bounds[label] : bounds[label + 1]]
            if len(members) < 3:
                continue
            cpts = pts[members]
            dims, top = geo.box_dims(cpts, plane)
            height = top if plane.found else float(dims[1])
            if not check.fits(float(dims[0]), height, float(dims[2])):
                continue
            mask = self._mask(frame, pixel_index[members], small_w)
            attributes = {"height_m": fmt(height), "floor_found": str(plane.found).lower()}
            attributes |= dims_text(dims) | {"points": str(len(members))}
            out.poses.append(pose_from_mask(frame, mask, cpts.mean(axis=0), 1.0, attributes))
        return out

    def _mask(self, frame: Frame, flat: np.ndarray, small_w: int) -> np.ndarray:
        """Full-resolution mask of sampled pixels (flat indices in the sampled grid)."""
        step = self.params.step_px
        h, w = frame.shape
        small = np.zeros(((h + step - 1) // step, small_w), np.uint8)
        small.flat[flat] = 1
        full = cv2.resize(
            small, (small_w * step, small.shape[0] * step), interpolation=cv2.INTER_NEAREST
        )
        mask: np.ndarray = (full[:h, :w] > 0) & np.isfinite(geo.depth_of(frame))
        return mask
