"""Ground truth of the scene families: people at their visible pixels, and tags to filter on.

A family's true person is where DESIGN.md's scoring puts a labelled person: the median 3-D
point of their labelled pixels that have a depth reading (exact points, without the sensor's
noise), so a person seated behind a desk or cut by the image border is where their visible
part is; only people with at least ``MIN_DEPTH_PX`` depth readings count (the rest are removed
from the labels too, as that scoring would drop them).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from peoplepose.metrics.truth import truth_from_labels
from peoplepose.synth.bodies import Activity, PersonSpec

MIN_DEPTH_PX = 20  # "a few valid depth pixels", the scoring's own minimum (metrics.truth)
FULL_VIEW_FRACTION = 0.9  # share of the body's own image area seen: the rest is sampling noise
FULL_DEPTH_FRACTION = 0.8  # share of those pixels with depth: a Kinect loses edges, not more
STANDING_RANGE_M = (1.0, 5.0)  # floor distance from the camera of the ppm target
STANDING_VISIBLE = "standing_visible"  # attribute: "1" upright, in full view, 1-5 m away
DEPTH_FRACTION = "depth_fraction"  # attribute: share of the person's pixels with depth
DISTANCE = "distance_m"  # attribute: floor distance from the camera to the body's centre
GROUP = "group"  # attribute of people walking abreast: the group's number (from 1)
GROUP_SLOT = "group_slot"  # attribute: place in the group; neighbours have consecutive slots


def visible_positions(
    labels: npt.NDArray[np.uint8],
    exact_points: npt.NDArray[np.float32],
    readings: npt.NDArray[np.bool_],
    pids: list[int],
) -> tuple[list[int], npt.NDArray[np.float64]]:
    """The ids of ``pids`` with at least ``MIN_DEPTH_PX`` depth readings and the median exact
    3-D points (N, 3) of their pixels with readings; ``labels`` loses the others' pixels."""
    counts = np.bincount(labels[readings].reshape(-1), minlength=256)
    kept = [pid for pid in pids if counts[pid] >= MIN_DEPTH_PX]
    dropped = [pid for pid in pids if pid not in kept]
    if dropped:
        labels[np.isin(labels, dropped)] = 0
    seen = np.where(readings[..., None], exact_points, np.float32(np.nan))
    positions, ids = truth_from_labels(labels, seen, min_pixels=1)
    where = {int(i): k for k, i in enumerate(ids)}
    return kept, positions[[where[pid] for pid in kept]].reshape(-1, 3)


def tags(
    spec: PersonSpec, floor_xy: npt.NDArray[np.float64], visible: float, with_depth: float
) -> dict[str, str]:
    """The family tags of one true person (``floor_xy``: the body's centre over the floor,
    the camera standing at the origin; ``visible`` the share of the body's own image area
    labelled, ``with_depth`` the share of those pixels with a depth reading)."""
    distance = float(np.hypot(floor_xy[0], floor_xy[1]))
    upright = spec.activity is not Activity.SIT
    low, high = STANDING_RANGE_M
    in_view = visible >= FULL_VIEW_FRACTION and with_depth >= FULL_DEPTH_FRACTION
    full = upright and in_view and low <= distance <= high
    out = {
        STANDING_VISIBLE: "1" if full else "0",
        DISTANCE: f"{distance:.3f}",
        DEPTH_FRACTION: f"{with_depth:.3f}",
    }
    if spec.group > 0:
        out |= {GROUP: str(spec.group), GROUP_SLOT: str(spec.slot)}
    return out
