"""The camera's pose from a recording's tf: the floor plane in the depth camera's optical frame.

The tf tree is chained from the depth image's ``header.frame_id`` (an optical frame, REP 103:
x right, y down, z forward) to the first base frame of ``BASE_FRAMES`` it reaches. The floor
is that frame's z = 0 plane: by REP 105 ``base_footprint`` lies on the floor and ``odom`` and
``map`` have z up from the floor the robot drives on; of ``base_link`` we assume the same (a
robot whose base_link is above the floor, e.g. at its wheel axles, gets a floor that high).
Static transforms (``/tf_static``) hold for the whole recording. A dynamic one (``/tf``) is
interpolated at the frame's stamp between the two samples around it (linear in translation,
slerp in rotation), among the samples logged within the sync margin of the depth message; a
stamp outside the samples takes the nearest one when it lies within ``EXTRAPOLATION_NS``.
"""

from __future__ import annotations

import bisect
from collections.abc import Iterable, Sequence

import numpy as np
import numpy.typing as npt

from peoplepose.frame import FloorPlane
from peoplepose.io.messages.tf import Transform, frame_name

F64 = npt.NDArray[np.float64]
Pose = tuple[F64, F64]
"""(R, t) of a frame in another: ``p_other = R @ p_frame + t``."""
BASE_FRAMES = ("base_footprint", "odom", "map", "base_link")
"""The frames whose z = 0 plane is the floor, in the order they are tried."""
EXTRAPOLATION_NS = 250_000_000  # as far past its samples as a dynamic transform is held (the
# sync margin: a camera rarely moves against the floor quickly)


def rotation_matrix(q: Sequence[float] | F64) -> F64:
    """The rotation matrix of a unit quaternion (x, y, z, w)."""
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def quaternion(r: F64) -> tuple[float, float, float, float]:
    """The unit quaternion (x, y, z, w, w >= 0) of a rotation matrix."""
    m = np.asarray(r, np.float64)
    trace = float(np.trace(m))
    candidates = [trace, m[0, 0], m[1, 1], m[2, 2]]
    k = int(np.argmax(candidates))
    if k == 0:
        s = 2.0 * np.sqrt(1.0 + trace)
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4]
    else:
        i = k - 1
        j, n = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + m[i, i] - m[j, j] - m[n, n])
        q = [0.0, 0.0, 0.0, (m[n, j] - m[j, n]) / s]
        q[i] = s / 4
        q[j] = (m[j, i] + m[i, j]) / s
        q[n] = (m[n, i] + m[i, n]) / s
    if q[3] < 0:
        q = [-v for v in q]
    return float(q[0]), float(q[1]), float(q[2]), float(q[3])


def _slerp(a: Sequence[float], b: Sequence[float], f: float) -> F64:
    qa, qb = np.asarray(a, np.float64), np.asarray(b, np.float64)
    dot = float(qa @ qb)
    if dot < 0:
        qb, dot = -qb, -dot
    if dot > 0.9995:
        q = qa + f * (qb - qa)
    else:
        angle = np.arccos(dot)
        q = (np.sin((1 - f) * angle) * qa + np.sin(f * angle) * qb) / np.sin(angle)
    found: F64 = q / np.linalg.norm(q)
    return found


def pose_of(t: Transform) -> Pose:
    """(R, t) of a transform."""
    return rotation_matrix(t.rotation), np.asarray(t.translation, np.float64)


def at_stamp(samples: Sequence[Transform], stamps: Sequence[int], stamp_ns: int) -> Pose | None:
    """The transform at ``stamp_ns`` from samples sorted by stamp (``stamps`` theirs):
    interpolated between the two around it, else the nearest within ``EXTRAPOLATION_NS``."""
    i = bisect.bisect_left(stamps, stamp_ns)
    if i < len(stamps) and stamps[i] == stamp_ns:
        return pose_of(samples[i])
    if 0 < i < len(stamps):
        a, b = samples[i - 1], samples[i]
        f = (stamp_ns - a.stamp_ns) / (b.stamp_ns - a.stamp_ns)
        ta, tb = np.asarray(a.translation), np.asarray(b.translation)
        return rotation_matrix(_slerp(a.rotation, b.rotation, f)), ta + f * (tb - ta)
    nearest = samples[0] if i == 0 else samples[-1]
    if abs(nearest.stamp_ns - stamp_ns) <= EXTRAPOLATION_NS:
        return pose_of(nearest)
    return None


class Parents:
    """Each frame's parent and pose in it at one stamp: from the dynamic transforms where they
    give one there, else the static ones; a frame's samples are read only when asked for."""

    def __init__(
        self, static: dict[str, tuple[str, Pose]], stamp_ns: int, dynamic: Iterable[Transform]
    ) -> None:
        self.static = static
        self.stamp_ns = stamp_ns
        self.samples: dict[str, list[Transform]] = {}
        for t in dynamic:
            self.samples.setdefault(t.child, []).append(t)
        self._found: dict[str, tuple[str, Pose] | None] = {}

    def get(self, child: str) -> tuple[str, Pose] | None:
        """``child``'s parent and its pose there, None for a root or an unknown frame."""
        if child not in self._found:
            self._found[child] = self._dynamic(child) or self.static.get(child)
        return self._found[child]

    def _dynamic(self, child: str) -> tuple[str, Pose] | None:
        samples = self.samples.get(child)
        if not samples:
            return None
        samples.sort(key=lambda t: t.stamp_ns)
        parent = samples[-1].parent  # a frame moved to another parent: its latest counts
        samples = [t for t in samples if t.parent == parent]
        pose = at_stamp(samples, [t.stamp_ns for t in samples], self.stamp_ns)
        return None if pose is None else (parent, pose)


class TransformTree:
    """A recording's static transforms, and the floor they and a frame's dynamic ones give."""

    def __init__(self, static: Iterable[Transform]) -> None:
        self.static: dict[str, tuple[str, Pose]] = {}
        for t in static:  # a later static transform of a frame replaces an earlier one
            self.static[t.child] = (t.parent, pose_of(t))

    def floor(
        self, camera_frame: str, stamp_ns: int, dynamic: Iterable[Transform] = ()
    ) -> FloorPlane | None:
        """The floor in ``camera_frame`` at ``stamp_ns``: the z = 0 plane of the first of
        ``BASE_FRAMES`` its chain reaches; None when it reaches none."""
        parents = Parents(self.static, stamp_ns, dynamic)
        camera = _chain(frame_name(camera_frame), parents)
        for base in BASE_FRAMES:
            chain = _chain(base, parents)
            common = [k for k in camera if k in chain]  # nearest the camera first
            if common:
                r_cam, t_cam = camera[common[0]]
                r_base, t_base = chain[common[0]]
                rotation = r_base.T @ r_cam  # the camera's pose in the base frame
                offset = float((r_base.T @ (t_cam - t_base))[2])
                normal = (float(rotation[2, 0]), float(rotation[2, 1]), float(rotation[2, 2]))
                return FloorPlane(normal, offset, base)
        return None


def _chain(frame: str, parents: Parents) -> dict[str, Pose]:
    """The frame's pose in itself and in each of its ancestors, nearest first (a loop in the
    tree ends the chain)."""
    pose: Pose = (np.eye(3), np.zeros(3))
    found = {frame: pose}
    while (link := parents.get(frame)) is not None:
        parent, (r, t) = link
        if parent in found:
            break
        pose = (r @ pose[0], r @ pose[1] + t)
        found[parent] = pose
        frame = parent
    return found
