"""ppm: the polar-perspective map detector (points binned on the floor in polar cells)."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from functools import cache

import cv2
import numpy as np
import numpy.typing as npt

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.floor import (
    NONE,
    Floor,
    FloorHoldingDetector,
    fallback_height_param,
    floor_from_tf_param,
    hold_floor_param,
    plane_distance_param,
)
from peoplepose.detectors.ground import FloorSettings
from peoplepose.detectors.heads import HeadSplit
from peoplepose.detectors.humans import BodyBoxParams, body_limit, dims_text
from peoplepose.detectors.params import param
from peoplepose.detectors.polar import Binned, PolarCells
from peoplepose.detectors.poses import fmt, pose_from_mask
from peoplepose.detectors.profile import PROFILE_CHECKED, PROFILE_ONE_SIDE, HeadAndShoulders
from peoplepose.detectors.stats import column_percentiles
from peoplepose.detectors.walls import DEPTH_SPREAD_PER_M2, PolarGrid, without_walls
from peoplepose.frame import Frame
from peoplepose.people import PeoplePose

F32 = npt.NDArray[np.float32]
F64 = npt.NDArray[np.float64]
MAX_BOX_POINTS = 3000
# a side-on chest is 0.18-0.28 m deep (anthropometry); the sampled front surface trims a few cm
SIDE_ON_WIDTH_M = 0.15
HIDDEN_ROWS = 0.8  # of a shoulder band's rows ending on something nearer: that side is hidden
NEAREST_M = 0.5  # a PrimeSense sensor's nearest reading (sensor)
SENSOR_BASELINE_M = 0.075  # projector to camera: the shadow a nearer edge casts (sensor)
CHEST_DEPTH_M = 0.28  # a chest's front-to-back depth at most (anthropometry): a reading nearer
# or farther than a band row's end by more than this is off the body (an arm, the torso are not)


@dataclass(frozen=True)
class PpmParams(BodyBoxParams):
    """Parameters of the polar-perspective map: the paper's values, but for its body cuts
    (``cut_walls``, ``border_width``, ``side_on_width_m``): False, False and 0 are the paper's."""

    step_px: int = param(2, "reproject every n-th pixel in both directions", 1, 16)
    fov_deg: float = param(60.0, "angular field of view of the polar grid", 1.0, 180.0)
    min_range_m: float = param(0.0, "nearest range of the polar grid", 0.0, 50.0)
    max_range_m: float = param(15.0, "farthest range of the polar grid", 0.0, 50.0)
    angle_bins: int = param(200, "bins of the polar grid across the field of view", 4, 4000)
    range_bins: int = param(200, "bins of the polar grid along the range", 4, 4000)
    min_bin_points: float = param(50.0, "points a bin needs at step 1 (divided by step^2)", 0.0)
    dilate_px: int = param(1, "dilation radius of the occupied bins (bins)", 0, 20)
    projection: str = param("ground", "plane the points are projected on", choices=("ground", "xz"))
    plane_distance_m: float = plane_distance_param()
    fallback_camera_height_m: float = fallback_height_param()
    min_point_height_m: float = param(
        0.05, "points lower than this above the floor are not binned (the floor)", -5.0, 5.0
    )
    max_point_height_m: float = param(
        2.3, "points higher than this above the floor are not binned (the ceiling)", -5.0, 50.0
    )
    cut_walls: bool = param(
        True,
        "cut groups bigger than a person that reach wall_height_m or the image's top row down"
        " to what stands in front of that (or of the ceiling), kept with a head-and-shoulders"
        " profile, so a person against a wall is not merged with it; False: the paper's groups",
    )
    wall_height_m: float = param(
        2.2,
        "with cut_walls, cells with points this high (below max_point_height_m) are a wall or"
        " furniture taller than anyone (body: heads reach 2.1 m, max_height_m)",
        0.0,
        5.0,
    )
    min_width_m: float = body_limit(0.3, "narrowest person box")
    side_on_width_m: float = param(
        SIDE_ON_WIDTH_M,
        "narrowest box of a person seen side-on, kept when at least min_width_m thick (the"
        " shoulders then run along the view): the chest's depth, 0.18-0.28 m (anthropometry),"
        " less the sampled front surface's trim; 0: off, the paper's min_width_m only",
        0.0,
        5.0,
    )
    max_width_m: float = body_limit(1.0, "widest person box")
    min_height_m: float = body_limit(1.2, "lowest person box (top above the floor)")
    max_height_m: float = body_limit(2.1, "tallest person box")
    border_width: bool = param(
        True,
        "a box reaching the image's left or right edge and at most min_width_m thick is a"
        " person cut by it (a slice of a body, no deeper than a body is wide): its width is not"
        " checked against min_width_m; False: the paper's",
    )
    seated_pass: bool = param(
        False,
        "a second map of the points above desk_height_m finds people seated at desks (their"
        " head over the desk top): groups topping seated_head_m-max_height_m with a"
        " head-and-shoulders profile, not near a person of the first map; off: the paper's",
    )
    desk_height_m: float = param(
        0.8, "with seated_pass, points below this are left out: desk tops 0.7-0.78 m", 0.0, 5.0
    )
    seated_head_m: float = param(
        1.0,
        "with seated_pass, the lowest top of a seated head (anthropometry 1.0-1.45 m)",
        0.0,
        5.0,
    )
    hold_floor: bool = hold_floor_param()
    floor_from_tf: bool = floor_from_tf_param()
    split_heads: bool = param(
        False, "split each group at its heads (Munaro et al. 2012); off: the paper's groups"
    )
    hidden_shoulder: bool = param(
        True,
        "with cut_walls, a group cut from a wall whose shoulder band ends on something nearer"
        " at one side (a shoulder behind a nearer person) is judged on its other side: a head's"
        " width, the other shoulder reaching half a shoulder width out; off: both shoulders",
    )
    occluded_width: bool = param(
        True,
        "a box narrower than min_width_m (and no thicker) whose shoulder band ends at one side"
        " on something nearer or on no reading (a surface nearer than the sensor's nearest"
        " reading), and at the other on what is behind, is a body half hidden by it: its width"
        " is not checked against min_width_m, a head and the open side's shoulder are"
        " (HeadAndShoulders.fits_one_side); off: the paper's",
    )


class PpmDetector(FloorHoldingDetector):
    """Points on the floor in a polar grid; dense cells grouped; human-sized groups kept."""

    name = "ppm"

    def __init__(self, params: PpmParams | None = None) -> None:
        self.params = params or PpmParams()
        p = self.params
        self.grid = PolarGrid(
            p.range_bins, p.angle_bins, p.min_range_m, p.max_range_m, p.fov_deg, p.dilate_px
        )
        self.polar = PolarCells(self.grid)
        super().__init__(
            FloorSettings(p.plane_distance_m),
            p.hold_floor,
            p.fallback_camera_height_m,
            p.floor_from_tf,
        )

    def frame_floor(self, frame: Frame) -> Floor:
        """The floor the points are projected on; none (the camera's x-z plane) for ``xz``."""
        if self.params.projection != "ground":
            return Floor(None, NONE)
        return super().frame_floor(frame)

    def people_on(self, frame: Frame, plane: geo.GroundPlane) -> list[PeoplePose]:
        """The human-sized groups of dense polar cells."""
        p = self.params
        z = geo.depth_of(frame)[:: p.step_px, :: p.step_px]
        rays = self.polar.rays(frame, plane, p.step_px)
        coeff = rays.coefficients
        binned = self.polar.cells(z, rays, plane.offset)
        people = self._people(frame, (z, coeff), plane, binned, seated=False)
        if p.seated_pass:
            found = np.array([pose.position for pose in people]).reshape(-1, 3)
            for pose in self._people(frame, (z, coeff), plane, binned, seated=True):
                gaps = np.linalg.norm(found - np.asarray(pose.position), axis=1)
                if not np.any(gaps < p.max_width_m):  # not a part of someone found
                    people.append(pose)
        return people

    def _people(
        self,
        frame: Frame,
        sampled: tuple[npt.NDArray[np.float32], tuple[F32, F32, F32]],
        plane: geo.GroundPlane,
        binned: Binned,
        seated: bool,
    ) -> list[PeoplePose]:
        """The people of one polar map (``sampled``: depth and axis coefficients; ``binned``:
        the pixels in the grid, their cells, heights and ranges): of every point in the height
        band, or (``seated``) of the points above desk height only, the groups with a seated
        person's head."""
        p = self.params
        z, coeff = sampled
        low = p.desk_height_m if seated else p.min_point_height_m
        in_band = (binned[2] >= low) & (binned[2] <= p.max_point_height_m)
        pixels, cells, heights = binned[0][in_band], binned[1][in_band], binned[2][in_band]
        threshold = p.min_bin_points / p.step_px**2
        occupied = np.bincount(cells, minlength=p.range_bins * p.angle_bins) > threshold
        walls = np.zeros_like(occupied)
        keep = np.ones(len(cells), np.bool_)
        if p.cut_walls and not seated:
            tall = heights >= p.wall_height_m
            backdrop = tall | (pixels < z.shape[1])
            person = (p.max_width_m, p.max_thickness_m)
            # the ceiling over a person's head is behind them too
            over = binned[2] > p.max_point_height_m
            points = (cells, binned[3][in_band], heights)
            keep, walls = without_walls(
                self.grid,
                occupied,
                points,
                backdrop,
                person,
                binned[1][over],
                (pixels, z.shape),
                tall,
            )
            counts = np.bincount(cells[keep], minlength=p.range_bins * p.angle_bins)
            occupied = counts > threshold
        labels, kept = geo.labelled(self.grid.dilated(occupied))
        # reverse map: every sampled pixel takes the component of its (undilated) cell
        cell_label = np.where(occupied, labels.reshape(-1), 0)
        cut = set(np.unique(cell_label[walls & occupied]).tolist())
        groups = members_by_label(pixels, np.where(keep, cell_label[cells], 0))
        seen = cache(lambda: column_range(pixels, z.shape[1]))  # worked out once, if asked
        flat_z = z.reshape(-1)
        flat_coeff = [c.reshape(-1) for c in coeff]
        lowest_top = self._lowest_top(seated) if plane.found else -np.inf
        people = []
        for label in kept:
            members = groups.get(label)
            if members is None or len(members) < 3:
                continue
            zm = flat_z[members].astype(np.float64)
            local = np.stack([c[members] * zm for c in flat_coeff], 1)  # right, up, forward
            if float(local[:, 1].max()) + plane.offset < lowest_top:
                continue  # no part of it reaches a person's height: none would be accepted
            for part, part_local in self._parts(members, local, plane):
                check = "seated" if seated else ("cut" if label in cut else "box")
                pose = self._pose(frame, part, part_local, plane, (z.shape, seen), check)
                if pose is not None:
                    people.append(pose)
        return people

    def _lowest_top(self, seated: bool) -> float:
        """Below this top (metres over a found floor) no group or part is accepted: the lowest
        top ``_accepted`` takes, less a micrometre for the rounding of the trimmed top (a
        percentile of a part's heights, never above their maximum)."""
        p = self.params
        return (p.seated_head_m if seated else p.min_height_m) - 1e-6

    def _parts(
        self, members: npt.NDArray[np.intp], local: F64, plane: geo.GroundPlane
    ) -> Iterator[tuple[npt.NDArray[np.intp], F64]]:
        """A group's pixels and floor-frame points, or with ``split_heads`` its parts."""
        owner = None
        if self.params.split_heads and plane.found:
            owner = HeadSplit().split(local[:, [0, 2]], local[:, 1] + plane.offset)
        if owner is None:
            yield members, local
            return
        for k in range(int(owner.max()) + 1):
            yield members[owner == k], local[owner == k]

    def _pose(
        self,
        frame: Frame,
        members: npt.NDArray[np.intp],
        local: F64,
        plane: geo.GroundPlane,
        sampled: tuple[tuple[int, int], Callable[[], tuple[int, int]]],
        check: str = "box",
    ) -> PeoplePose | None:
        """The person a group of sampled pixels stands for, or None when not human-sized (or,
        ``cut`` from a wall, without a head-and-shoulders profile); ``sampled``: the sampled
        image's shape and the first and last columns of its pixels inside the polar grid."""
        shape, seen = sampled
        if len(members) < 3:
            return None
        dims, top = trimmed_dims(local[:: max(1, len(members) // MAX_BOX_POINTS)])
        top += plane.offset
        height = top if plane.found else float(dims[1])
        width, narrow = float(dims[0]), self.params.min_width_m
        slim = width < narrow and float(dims[2]) <= narrow
        occluded = False
        if self.params.border_width and slim and at_side(members, seen(), shape[1]):
            width = narrow  # a body cut by the image side: only part of its width is seen
        elif self.params.occluded_width and slim and check == "box":
            hidden = occluded_side(frame, members, local, self.params.step_px)
            occluded = hidden is not None and HeadAndShoulders().fits_one_side(local, hidden)
            width = narrow if occluded else width  # a body half hidden by something nearer
        side = cache(lambda: hidden_side(frame, members, local, self.params.step_px))
        accepted = self._accepted(check, (width, height, float(dims[2])), local, side)
        if accepted is None:
            return None
        if occluded:
            accepted = PROFILE_ONE_SIDE
        mask, box = self._mask(frame, members, shape)
        attributes = {"height_m": fmt(height), "floor_found": str(plane.found).lower()}
        if accepted:  # the profile it was accepted on
            attributes["profile"] = accepted
        attributes |= dims_text(dims) | {"points": str(len(members))}
        basis = np.stack(plane.axes())[[0, 2, 1]]  # rows: right, up, forward
        centroid = local.mean(axis=0) @ basis
        return pose_from_mask(frame, mask, centroid, 1.0, attributes, box)

    def _accepted(
        self,
        check: str,
        box: tuple[float, float, float],
        local: F64,
        side: Callable[[], bool | None],
    ) -> str | None:
        """The profile a (width, height, thickness) box is a person's on, None when it is not:
        "" human-sized (``box``); ``PROFILE_CHECKED`` human-sized with a head-and-shoulders
        profile (``cut`` from a wall), or ``PROFILE_ONE_SIDE`` (with ``hidden_shoulder``) one
        shoulder's where ``side()`` says the right (True) or left one is hidden by something
        nearer; ``PROFILE_CHECKED`` a seated person's head and shoulders over a desk
        (``seated``: topping seated_head_m at least)."""
        p = self.params
        width, height, thickness = box
        if check == "seated":
            seated = p.seated_head_m <= height <= p.max_height_m
            seated &= width <= p.max_width_m and thickness <= p.max_thickness_m
            return PROFILE_CHECKED if seated and HeadAndShoulders().fits(local) else None
        if not self._human_sized(width, height, thickness):
            return None
        if check != "cut":
            return ""
        if HeadAndShoulders().fits(local):
            return PROFILE_CHECKED
        hidden = side() if p.hidden_shoulder else None
        one = hidden is not None and HeadAndShoulders().fits_one_side(local, hidden)
        return PROFILE_ONE_SIDE if one else None

    def _human_sized(self, width: float, height: float, thickness: float) -> bool:
        """True when a box is a person's, facing the camera or (``side_on_width_m``) side-on."""
        p = self.params
        if p.human_sized(width, height, thickness):
            return True
        side_on = 0.0 < p.side_on_width_m <= width < p.min_width_m <= thickness
        return side_on and p.human_sized(p.min_width_m, height, thickness)

    def _mask(
        self, frame: Frame, flat: npt.NDArray[np.intp], small_shape: tuple[int, int]
    ) -> tuple[npt.NDArray[np.bool_], tuple[int, int, int, int]]:
        """The full-resolution mask of sampled pixels (flat indices in the sampled grid; each a
        ``step_px`` block) with depth, cropped to its bounding box, and that box (x, y, w, h):
        worked out on the pixels' box only, not on the whole image."""
        step = self.params.step_px
        h, w = frame.shape
        rows, cols = geo.index_pixels(flat, small_shape[1])
        r0, c0 = int(rows.min()), int(cols.min())
        small = np.zeros((int(rows.max()) + 1 - r0, int(cols.max()) + 1 - c0), np.uint8)
        small[rows - r0, cols - c0] = 1
        if step > 1:
            size = (small.shape[1] * step, small.shape[0] * step)
            small = np.asarray(cv2.resize(small, size, interpolation=cv2.INTER_NEAREST), np.uint8)
        y0, x0 = r0 * step, c0 * step
        y1, x1 = min(y0 + small.shape[0], h), min(x0 + small.shape[1], w)
        mask = (small[: y1 - y0, : x1 - x0] > 0) & np.isfinite(geo.depth_of(frame)[y0:y1, x0:x1])
        inside = np.flatnonzero(mask.any(axis=1))
        if len(inside) == 0:
            return np.zeros((0, 0), np.bool_), (0, 0, 0, 0)
        top, bottom = int(inside[0]), int(inside[-1]) + 1
        across = np.flatnonzero(mask[top:bottom].any(axis=0))
        left, right = int(across[0]), int(across[-1]) + 1
        box = (x0 + left, y0 + top, right - left, bottom - top)
        return mask[top:bottom, left:right], box


def band_ends_past(
    frame: Frame, members: npt.NDArray[np.intp], local: F64, step: int
) -> tuple[tuple[F64, F64], tuple[F64, F64]] | None:
    """Per side (left, right) of a group's shoulder band, per sampled row (every ``step``-th
    pixel): the depth of the row's end and the first reading past it (NaN: none), looked for
    past the sensor's shadow a nearer edge casts on what is behind it, no wider than the
    shadow of an edge at the sensor's nearest range; None when the band has no pixels."""
    profile = HeadAndShoulders()
    z = geo.depth_of(frame)[::step, ::step]
    band = members[profile.in_band(local, profile.shoulder_band_m)]
    rows, cols = geo.index_pixels(band, z.shape[1])
    if len(rows) == 0:
        return None
    order = np.lexsort((cols, rows))
    rows, cols = rows[order], cols[order]
    starts = np.flatnonzero(np.r_[True, rows[1:] != rows[:-1]])
    ends = np.r_[starts[1:], len(rows)] - 1
    line = rows[starts]
    own_far = float(np.nanmax(z[line, cols[starts]]))
    shadow_px = frame.camera.fx * SENSOR_BASELINE_M * (1 / NEAREST_M - 1 / own_far)
    reach = np.arange(1, int(np.ceil(shadow_px / step)) + 2)
    out = []
    for end, sign in ((cols[starts], -1), (cols[ends], 1)):
        own = z[line, end].astype(np.float64)
        past = end[:, None] + sign * reach[None, :]
        inside = (past >= 0) & (past < z.shape[1])
        seen = np.where(inside, z[line[:, None], np.clip(past, 0, z.shape[1] - 1)], np.nan)
        finite = np.isfinite(seen)
        first = np.where(
            finite.any(axis=1), seen[np.arange(len(line)), finite.argmax(axis=1)], np.nan
        )
        out.append((own, first.astype(np.float64)))
    return out[0], out[1]


def hidden_side(frame: Frame, members: npt.NDArray[np.intp], local: F64, step: int) -> bool | None:
    """True when the right end of a group's shoulder band is hidden, False the left, None when
    neither or both: at that end, ``HIDDEN_ROWS`` of the band's sampled rows end where the
    first reading past them (``band_ends_past``; no reading: no sign either way) is nearer
    than the row's end by more than the sensor's depth spread."""
    sides = band_ends_past(frame, members, local, step)
    if sides is None:
        return None
    hidden = []
    for own, first in sides:
        nearer = np.nan_to_num(first, nan=np.inf) < own - DEPTH_SPREAD_PER_M2 * own**2
        hidden.append(bool(np.count_nonzero(nearer) >= HIDDEN_ROWS * len(own)))
    left, right = hidden
    return None if left == right else right


def occluded_side(
    frame: Frame, members: npt.NDArray[np.intp], local: F64, step: int
) -> bool | None:
    """True when the right end of a group's shoulder band is hidden, False the left, None when
    neither or both: of the band's sampled rows whose first reading past that end
    (``band_ends_past``) is off the body (nearer or farther than the row's end by more than
    ``CHEST_DEPTH_M``) or missing, ``HIDDEN_ROWS`` are nearer or missing."""
    sides = band_ends_past(frame, members, local, step)
    if sides is None:
        return None
    hidden = []
    for own, first in sides:
        first = np.nan_to_num(first, nan=-np.inf)  # no reading: a surface nearer than any
        covered = first < own - CHEST_DEPTH_M
        signed = np.count_nonzero(covered | (first > own + CHEST_DEPTH_M))
        hidden.append(bool(signed > 0 and np.count_nonzero(covered) >= HIDDEN_ROWS * signed))
    left, right = hidden
    return None if left == right else right


def at_side(flat: npt.NDArray[np.intp], seen: tuple[int, int], width: int) -> bool:
    """True when flat pixels of an image ``width`` columns wide reach, within a column, the
    first or last column ``seen`` of the binned pixels (those inside the polar grid: a
    PrimeSense sensor has no readings in its leftmost ~8 columns, and the grid's field of view
    may be narrower than the camera's)."""
    cols = flat % width
    return bool(cols.min() <= seen[0] + 1 or cols.max() >= seen[1] - 1)


def column_range(flat: npt.NDArray[np.intp], width: int) -> tuple[int, int]:
    """The first and last columns of flat pixels of an image ``width`` columns wide."""
    cols = flat % width
    return int(cols.min()), int(cols.max())


def members_by_label(
    pixels: npt.NDArray[np.intp], labels: npt.NDArray[np.integer]
) -> dict[int, npt.NDArray[np.intp]]:
    """The pixels of each non-zero label, from parallel arrays of pixels and their labels (in
    their order: a stable sort by label, of 16-bit keys when they fit, which numpy sorts by
    radix, in a third less time than 32-bit ones and in the same order)."""
    keep = labels > 0
    idx, lab = pixels[keep], labels[keep]
    if len(idx) == 0:
        return {}
    key = lab.astype(np.uint16) if int(lab.max()) < 2**16 else lab
    order = np.argsort(key, kind="stable")
    idx, lab = idx[order], lab[order]
    starts = np.flatnonzero(np.r_[True, lab[1:] != lab[:-1]])
    ends = np.r_[starts[1:], len(idx)]
    return {int(lab[a]): idx[a:b] for a, b in zip(starts, ends, strict=True)}


def trimmed_dims(local: F64, trim: float = 1.0) -> tuple[F64, float]:
    """(width, height, thickness) of floor-frame points (N, 3: right, up, forward) with
    ``trim`` percent ignored at each end, and their highest ``up`` coordinate (trimmed)."""
    lo, hi = column_percentiles(local, (trim, 100.0 - trim))
    return hi - lo, float(hi[1])
