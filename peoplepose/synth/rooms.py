"""Rooms of the scene families and the people in them, drawn from a random generator.

Each builder takes the generator, a floor plan (to keep bodies and furniture apart) and the
drawn camera, and returns the static pieces and the people. World frame: x right, y forward
(away from the camera at the origin), z up, floor at z = 0.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from peoplepose.synth.bodies import Activity, PersonSpec, chair
from peoplepose.synth.crowds import ADULTS, FloorPlan, against_wall, side_by_side
from peoplepose.synth.furniture import (
    Pieces,
    coat_rack,
    cupboard,
    door,
    office_desk,
    plant,
    robot,
    room,
    sofa,
    sofa_from_behind,
    table,
    television,
)
from peoplepose.synth.layout import CameraPose
from peoplepose.synth.materials import Material
from peoplepose.synth.meshes import Surface, box

IN_VIEW_SLOPE = 0.45  # |x| / y of a place well inside the 29-31 deg horizontal half-view
EDGE_SLOPE = 0.6  # |x| / y of the horizontal image edge (tan 31 deg for a Kinect)
VERTICAL_SLOPE = 0.46  # tan of the 24.6 deg vertical half-view of a Kinect
TRIES = 20  # places drawn for a person before they are left out


def _in_view(rng: np.random.Generator, y: float, slope: float = IN_VIEW_SLOPE) -> float:
    return float(rng.uniform(-slope, slope) * y)


def _placed(plan: FloorPlan, draw: Callable[[], PersonSpec | None]) -> PersonSpec | None:
    """The first person ``draw`` places at a free spot in ``TRIES`` draws, taken on the plan."""
    for _ in range(TRIES):
        spec = draw()
        if spec is not None:
            plan.take_person(spec)
            return spec
    return None


def _distractors(
    rng: np.random.Generator, plan: FloorPlan, count: int, width: float, depth: float
) -> Pieces:
    """``count`` human-sized objects at free spots in view: coat rack, plant, cupboard, robot."""
    pieces: Pieces = []
    for _ in range(count):
        kind = int(rng.integers(4))
        y_far = min(depth - 0.6, 6.0)
        spot = plan.draw(rng, (-width / 2 + 0.5, width / 2 - 0.5), (1.5, y_far), 0.45)
        if spot is None or abs(spot[0]) > EDGE_SLOPE * spot[1]:
            continue
        x, y = spot
        if kind == 0:
            pieces += coat_rack(x, y, rng)
        elif kind == 1:
            pieces += plant(x, y, float(rng.uniform(1.4, 1.9)))
        elif kind == 2:
            pieces += cupboard(x, y, float(rng.uniform(0.5, 1.0)), float(rng.uniform(1.6, 2.0)))
        else:
            pieces += robot(x, y, float(rng.uniform(1.0, 1.5)))
    return pieces


def _walker(
    rng: np.random.Generator, plan: FloorPlan, y_range: tuple[float, float]
) -> PersonSpec | None:
    """Someone walking across the view or towards / away from the camera, on a free path."""

    def draw() -> PersonSpec | None:
        y = float(rng.uniform(*y_range))
        if rng.random() < 0.5:
            reach = IN_VIEW_SLOPE * y
            a, b = (-reach, y), (reach, y + float(rng.uniform(-0.5, 0.5)))
            if rng.random() < 0.5:
                a, b = b, a
        else:
            x = _in_view(rng, y, 0.3)
            a, b = (x, y), (x + float(rng.uniform(-0.3, 0.3)), y + float(rng.uniform(1.0, 2.0)))
        return ADULTS.person(rng, 0, Activity.WALK, a, b) if plan.free(a, 0.35, b) else None

    return _placed(plan, draw)


def _stander(
    rng: np.random.Generator,
    plan: FloorPlan,
    y_range: tuple[float, float],
    slopes: tuple[float, float] = (-IN_VIEW_SLOPE, IN_VIEW_SLOPE),
) -> PersonSpec | None:
    """Someone standing in view (facing the camera or turned away) at a free spot, ``slopes``
    bounding x / y."""

    def draw() -> PersonSpec | None:
        y = float(rng.uniform(*y_range))
        spot = (float(rng.uniform(*slopes)) * y, y)
        if not plan.free(spot, 0.35):
            return None
        activity = Activity.AWAY if rng.random() < 0.3 else Activity.STAND
        return ADULTS.person(rng, 0, activity, spot)

    return _placed(plan, draw)


def _some(people: list[PersonSpec | None]) -> list[PersonSpec]:
    """The people placed, numbered 1..n (their labels in the user mask)."""
    found = [p for p in people if p is not None]
    return [replace(p, pid=k + 1) for k, p in enumerate(found)]


def build_office(
    rng: np.random.Generator, plan: FloorPlan, camera: CameraPose
) -> tuple[Pieces, list[PersonSpec]]:
    """Rows of desks with monitors and chairs; people seated behind them, walking the aisles."""
    width, depth = float(rng.uniform(7.0, 10.0)), float(rng.uniform(8.0, 11.0))
    pieces = room(rng, width, depth, float(rng.uniform(2.7, 3.2)))
    rows = [1.8 + k * float(rng.uniform(1.8, 2.2)) for k in range(int(rng.integers(2, 4)))]
    desks = []
    for y in rows:
        x0 = float(rng.uniform(-0.8, 0.8))
        for k in range(-2, 3):
            x = x0 + 1.55 * k
            if abs(x) < 0.55 * y + 0.6 and abs(x) < width / 2 - 0.8:
                desks.append((x, y))
                plan.take((x - 0.6, y), 0.35, (x + 0.6, y))
    order = rng.permutation(len(desks))
    seated = int(rng.integers(1, min(3, len(desks)) + 1))
    people: list[PersonSpec | None] = []
    for rank, k in enumerate(order):
        x, y = desks[int(k)]
        offset = float(rng.uniform(-0.3, 0.3))
        pieces += office_desk(x, y, x + float(rng.uniform(-0.4, 0.4)))
        behind = (x + offset, y + 0.65)
        if rank < seated:
            spec = ADULTS.person(rng, 0, Activity.SIT, behind)
            plan.take_person(spec)
            people.append(spec)
        elif rng.random() < 0.6:
            pieces += chair(
                behind[0],
                behind[1],
                math.pi + float(rng.uniform(-0.6, 0.6)),
                0.45,
                tuple(rng.uniform(0.2, 0.6, 3)),
            )
    if rng.random() < 0.5 and len(order) > seated:
        x, y = desks[int(order[-1])]
        spec = ADULTS.person(rng, 0, Activity.STAND, (x + float(rng.uniform(-0.4, 0.4)), y + 0.7))
        if plan.free(spec.a, 0.3):
            plan.take_person(spec)
            people.append(spec)
    aisles = [(y + 0.95, y + 1.1) for y in rows]
    for _ in range(int(rng.integers(0, 3))):
        people.append(_walker(rng, plan, aisles[int(rng.integers(len(aisles)))]))
    pieces += cupboard(-width / 2 + 0.35, float(rng.uniform(2.5, 5.0)), 1.0, 1.95)
    pieces += _distractors(rng, plan, int(rng.integers(1, 3)), width, depth)
    return pieces, _some(people)[:6]


def _near_clutter(rng: np.random.Generator, side: float, camera: CameraPose) -> Pieces:
    """An armrest or sideboard 0.2-0.45 m from the camera on one side of the view, nearer than
    the sensor's 0.5 m minimum range: it covers 20-50 % of the image width and, upwards, up to
    a drawn share of the view above the optical axis, so a large part has no depth."""
    near = float(rng.uniform(0.2, 0.45))
    share = float(rng.uniform(0.2, 0.5))
    inner = side * EDGE_SLOPE * near * (1.0 - 2.0 * share)
    up = float(rng.uniform(-0.5, 0.5)) * VERTICAL_SLOPE * near
    top = max(0.3, camera.height_m + near * math.tan(camera.pitch_rad) + up)
    surface = Surface(0, Material.FABRIC, tuple(rng.uniform(0.2, 0.6, 3)))
    return [(box((1.5, 0.3, top), (inner + side * 0.75, near + 0.15, top / 2)), surface)]


def build_home(
    rng: np.random.Generator, plan: FloorPlan, camera: CameraPose
) -> tuple[Pieces, list[PersonSpec]]:
    """A living room with a sofa back or a low table close to the camera (too near for the
    sensor's 0.5 m minimum, and shadowing the room behind it), people beyond it."""
    width, depth = float(rng.uniform(4.5, 6.5)), float(rng.uniform(4.5, 6.5))
    pieces = room(rng, width, depth)
    side = 1.0 if rng.random() < 0.5 else -1.0
    pieces += _near_clutter(rng, side, camera)
    near = float(rng.uniform(0.6, 1.0))
    inner_edge = float(rng.uniform(0.1, 0.4))
    if rng.random() < 0.5:
        colour = tuple(rng.uniform(0.2, 0.6, 3))
        length = float(rng.uniform(1.8, 2.4))
        x = side * (inner_edge + length / 2)
        pieces += sofa_from_behind(x, near + 0.45, length, colour)
        plan.take((x - 0.9, near + 0.45), 0.5, (x + 0.9, near + 0.45))
    else:
        top, length = float(rng.uniform(0.4, 0.5)), float(rng.uniform(0.9, 1.3))
        x = side * (inner_edge + length / 2)
        pieces += table(x, near + 0.3, length, 0.6, top)
        plan.take((x - 0.5, near + 0.3), 0.4, (x + 0.5, near + 0.3))
    pieces += sofa(float(rng.uniform(-1.0, 1.0)), depth - 0.5, 2.0, tuple(rng.uniform(0.2, 0.6, 3)))
    plan.take((-1.5, depth - 0.5), 0.5, (1.5, depth - 0.5))
    pieces += television(float(rng.uniform(-1.5, 1.5)), depth)
    y0 = near + 1.2
    free = (-0.4, 0.1) if side > 0 else (-0.1, 0.4)
    people = [_stander(rng, plan, (max(y0, 1.9), min(depth - 1.2, 3.8)), free)]
    if rng.random() < 0.6:
        people.append(_walker(rng, plan, (max(y0, 2.0), depth - 1.5)))
    if rng.random() < 0.3:
        y = float(rng.uniform(max(y0, 2.0), depth - 1.3))
        spec = ADULTS.person(rng, 0, Activity.SIT, (_in_view(rng, y), y))
        if plan.free(spec.a, 0.35):
            plan.take_person(spec)
            people.append(spec)
    pieces += _distractors(rng, plan, int(rng.integers(1, 4)), width, depth)
    return pieces, _some(people)


def build_corridor(
    rng: np.random.Generator, plan: FloorPlan, camera: CameraPose
) -> tuple[Pieces, list[PersonSpec]]:
    """A long narrow corridor: people walking along it, one standing near a side wall."""
    width, depth = float(rng.uniform(1.8, 3.0)), float(rng.uniform(9.0, 14.0))
    pieces = room(rng, width, depth, float(rng.uniform(2.5, 3.0)))
    half = width / 2

    def walker() -> PersonSpec | None:
        x = float(rng.uniform(-half + 0.4, half - 0.4))
        y = float(rng.uniform(1.8, 5.5))
        a, b = (x, y), (x + float(rng.uniform(-0.2, 0.2)), y + float(rng.uniform(1.0, 2.5)))
        return ADULTS.person(rng, 0, Activity.WALK, a, b) if plan.free(a, 0.35, b) else None

    people = [_placed(plan, walker) for _ in range(int(rng.integers(1, 4)))]
    if rng.random() < 0.6:
        side = 1.0 if rng.random() < 0.5 else -1.0
        y = float(rng.uniform(2.0, 5.0))
        spot = (side * (half - 0.3), y)
        if plan.free(spot, 0.35):
            spec = ADULTS.person(rng, 0, Activity.STAND, spot)
            plan.take_person(spec)
            people.append(spec)
    for _ in range(int(rng.integers(1, 3))):
        side = 1.0 if rng.random() < 0.5 else -1.0
        x_range = sorted((side * (half - 0.35), side * (half - 0.3)))
        place = plan.draw(rng, (x_range[0], x_range[1]), (2.0, 7.0), 0.35)
        if place is not None:
            if rng.random() < 0.5:
                pieces += plant(place[0], place[1], float(rng.uniform(1.3, 1.8)))
            else:
                pieces += robot(place[0], place[1], float(rng.uniform(1.0, 1.4)))
    pieces += door(float(rng.uniform(-0.3, 0.3) * width), depth)
    return pieces, _some(people)


def _crosser(rng: np.random.Generator, plan: FloorPlan, leftwards: bool) -> PersonSpec | None:
    """Someone crossing the whole view 2-5.5 m away, clear of the other paths (so people pass
    in front of each other, not through), near the middle of their path at the start."""

    def draw() -> PersonSpec | None:
        y = float(rng.uniform(2.0, 5.5))
        reach = IN_VIEW_SLOPE * y
        a, b = (-reach, y), (reach, y + float(rng.uniform(-0.2, 0.2)))
        if leftwards:
            a, b = b, a
        if not plan.free(a, 0.35, b):
            return None
        walker = ADULTS.person(rng, 0, Activity.WALK, a, b)
        length = float(np.hypot(b[0] - a[0], b[1] - a[1]))
        return replace(walker, start=float(rng.uniform(0.3, 0.7)) * length)

    return _placed(plan, draw)


def build_hall(
    rng: np.random.Generator, plan: FloorPlan, camera: CameraPose
) -> tuple[Pieces, list[PersonSpec]]:
    """An open hall: 2-6 people crossing each other's paths and standing, distractors about."""
    width, depth = float(rng.uniform(10.0, 16.0)), float(rng.uniform(10.0, 14.0))
    pieces = room(rng, width, depth, float(rng.uniform(3.5, 5.0)))
    count = int(rng.integers(2, 7))
    people: list[PersonSpec | None] = []
    for k in range(count):
        if k < count - 1 or rng.random() < 0.5:
            people.append(_crosser(rng, plan, k % 2 == 1))
        else:
            people.append(_stander(rng, plan, (2.0, 5.0)))
    pieces += _distractors(rng, plan, int(rng.integers(2, 5)), width, depth)
    return pieces, _some(people)


def build_groups(
    rng: np.random.Generator, plan: FloorPlan, camera: CameraPose
) -> tuple[Pieces, list[PersonSpec]]:
    """3-6 people walking abreast, 0.05-0.3 m between neighbours, away or towards the camera."""
    width, depth = float(rng.uniform(8.0, 12.0)), float(rng.uniform(9.0, 12.0))
    pieces = room(rng, width, depth, float(rng.uniform(2.8, 4.0)))
    count = int(rng.integers(3, 7))
    y = float(rng.uniform(2.2, 3.8))
    heading = float(rng.uniform(-0.35, 0.35)) + (0.0 if rng.random() < 0.5 else math.pi)
    group = side_by_side(rng, 1, count, (float(rng.uniform(-0.3, 0.3)), y), heading, 1.6)
    for spec in group:
        plan.take_person(spec)
    people: list[PersonSpec | None] = list(group)
    if count < 6 and rng.random() < 0.4:
        people.append(_stander(rng, plan, (y + 1.2, y + 2.5)))
    pieces += _distractors(rng, plan, int(rng.integers(0, 3)), width, depth)
    return pieces, _some(people)


def build_wall(
    rng: np.random.Generator, plan: FloorPlan, camera: CameraPose
) -> tuple[Pieces, list[PersonSpec]]:
    """People standing a few centimetres in front of the back wall 3-6.5 m away; a walker."""
    width, depth = float(rng.uniform(5.0, 8.0)), float(rng.uniform(3.0, 6.5))
    pieces = room(rng, width, depth)
    people: list[PersonSpec | None] = []
    for _ in range(int(rng.integers(1, 3))):
        for _ in range(20):
            x = _in_view(rng, depth, 0.35)
            if plan.free((x, depth - 0.2), 0.4):
                spec = against_wall(rng, 0, x, depth)
                plan.take((x, depth - 0.2), 0.4)
                people.append(spec)
                break
    if rng.random() < 0.5:
        people.append(_walker(rng, plan, (1.5, max(1.6, depth - 1.2))))
    for _ in range(int(rng.integers(0, 2))):
        spot = plan.draw(rng, (-width / 2 + 0.6, width / 2 - 0.6), (depth - 0.3, depth - 0.28), 0.4)
        if spot is not None:
            pieces += cupboard(spot[0], depth - 0.3, 0.8, float(rng.uniform(1.7, 2.0)))
    return pieces, _some(people)


def build_border(
    rng: np.random.Generator, plan: FloorPlan, camera: CameraPose
) -> tuple[Pieces, list[PersonSpec]]:
    """People close to the camera and cut by the left or right image border; one in view."""
    width, depth = float(rng.uniform(5.0, 8.0)), float(rng.uniform(5.0, 8.0))
    pieces = room(rng, width, depth)

    def cut() -> PersonSpec | None:
        y = float(rng.uniform(0.9, 2.5))
        side = 1.0 if rng.random() < 0.5 else -1.0
        x = side * (EDGE_SLOPE * y + float(rng.uniform(-0.25, 0.15)))
        if not (plan.free((x, y), 0.35) and abs(x) < width / 2 - 0.4):
            return None
        activity = Activity.STAND if rng.random() < 0.6 else Activity.AWAY
        return ADULTS.person(rng, 0, activity, (x, y))

    people = [_placed(plan, cut) for _ in range(int(rng.integers(1, 3)))]
    people.append(_stander(rng, plan, (2.2, 4.0)))
    pieces += _distractors(rng, plan, int(rng.integers(0, 2)), width, depth)
    return pieces, _some(people)
