"""Synthetic scenes of the issue's families, built from the synth package's parts.

A camera at any height and pitch in a room; people standing side by side, sitting at
desks or walking; furniture close to the camera that leaves much of the image without depth.
"""

from __future__ import annotations

import numpy as np

from peoplepose.frame import CameraModel, Frame
from peoplepose.synth.bodies import Activity, PersonSpec, chair
from peoplepose.synth.materials import Material
from peoplepose.synth.meshes import Soup, Surface, box
from peoplepose.synth.render import Renderer
from peoplepose.synth.scenes import CameraPose, Layout, Pieces, desk_with_screen, room

SHOULDERS_M = 0.54  # shoulder to shoulder, arms down, of a 1.75 m synth body of girth 1


def person(
    pid: int,
    x: float,
    y: float,
    activity: Activity = Activity.STAND,
    height: float = 1.75,
    to: tuple[float, float] | None = None,
) -> PersonSpec:
    """One person at (x, y) on the floor (metres; y away from the camera)."""
    shirts = (
        (0.7, 0.2, 0.2),
        (0.2, 0.3, 0.7),
        (0.2, 0.55, 0.25),
        (0.85, 0.7, 0.2),
        (0.5, 0.3, 0.6),
    )
    return PersonSpec(
        pid=pid,
        height=height,
        girth=1.0,
        skin=(0.8, 0.62, 0.5),
        hair=(0.2, 0.15, 0.1),
        shirt=shirts[pid % len(shirts)],
        trousers=(0.15, 0.2, 0.35),
        striped=False,
        activity=activity,
        a=(x, y),
        b=(x, y) if to is None else to,
        speed=1.0,
        start=0.0,
    )


def group(n: int, y: float, gap_m: float, heights: tuple[float, ...] = ()) -> list[PersonSpec]:
    """``n`` people side by side at depth ``y``, ``gap_m`` between their shoulders."""
    pitch = SHOULDERS_M + gap_m
    xs = (np.arange(n) - (n - 1) / 2) * pitch
    tall = heights or tuple(1.65 + 0.1 * ((k * 7) % 4) / 3 for k in range(n))
    return [person(k + 1, float(x), y, Activity.AWAY, tall[k]) for k, x in enumerate(xs)]


def render(
    people: list[PersonSpec],
    height_m: float,
    pitch_deg: float,
    extra: Pieces | None = None,
    frames: int = 1,
    seed: int = 0,
    size: tuple[int, int] = (640, 480),
    room_m: tuple[float, float] = (8.0, 9.0),
) -> list[Frame]:
    """Frames of a room (width, depth ``room_m``) seen from a camera ``height_m`` above the
    floor pitched ``pitch_deg`` (up positive), with the people and ``extra`` furniture."""
    rng = np.random.default_rng(seed)
    pieces = room(rng, *room_m) + list(extra or [])
    for spec in people:
        if spec.activity is Activity.SIT:
            pieces += chair(spec.a[0], spec.a[1], np.pi, 0.45, (0.3, 0.3, 0.35))
    layout = Layout(Soup.of(pieces), tuple(people), CameraPose(height_m, np.radians(pitch_deg)))
    camera = CameraModel.kinect_default(*size)
    renderer = Renderer(layout, camera, seed, "family", 30.0)
    return [renderer.render(i).to_frame() for i in range(frames)]


def near_sofa(right_m: float = 0.0, height: float = 0.9) -> Pieces:
    """A sofa back 0.35-0.45 m in front of the camera, too near for depth, from 1.5 m left of
    the camera to ``right_m`` right of it."""
    cloth = Surface(0, Material.FABRIC, (0.4, 0.3, 0.25))
    width = 1.5 + right_m
    return [(box((width, 0.1, height), (right_m - width / 2, 0.4, height / 2)), cloth)]


def desk_rows(rows: int = 2, first_y: float = 2.0) -> Pieces:
    """Rows of desks with screens, two desks a row, 1.8 m apart."""
    pieces: Pieces = []
    for r in range(rows):
        for x in (-1.0, 1.0):
            pieces += desk_with_screen(x, first_y + 1.8 * r)
    return pieces


def missing_fraction(frame: Frame) -> float:
    """The fraction of the frame's pixels without depth."""
    assert frame.depth is not None
    return float(np.mean(~np.isfinite(frame.depth)))
