"""Rooms of the scene families and the people in them, drawn from a random generator.

Each family's ``RoomKind`` draws its room's size from its ``Shell``, furnishes it and places
its people (keeping bodies and furniture apart on a floor plan), then adds its distractors.
World frame: x right, y forward (away from the camera at the origin), z up, floor at z = 0.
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
    cupboard,
    door,
    office_desk,
    plant,
    robot,
    sofa,
    sofa_from_behind,
    table,
    television,
)
from peoplepose.synth.layout import CameraPose
from peoplepose.synth.materials import Material
from peoplepose.synth.meshes import Surface, box
from peoplepose.synth.roomkind import EDGE_SLOPE, People, Room, RoomKind, Shell

IN_VIEW_SLOPE = 0.45  # |x| / y of a place well inside the 29-31 deg horizontal half-view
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


def _office(room: Room) -> People:
    """Rows of desks with monitors and chairs; people seated behind them, walking the aisles."""
    rng, plan = room.rng, room.plan
    rows = [1.8 + k * float(rng.uniform(1.8, 2.2)) for k in range(int(rng.integers(2, 4)))]
    desks = []
    for y in rows:
        x0 = float(rng.uniform(-0.8, 0.8))
        for k in range(-2, 3):
            x = x0 + 1.55 * k
            if abs(x) < 0.55 * y + 0.6 and abs(x) < room.width / 2 - 0.8:
                desks.append((x, y))
                plan.take((x - 0.6, y), 0.35, (x + 0.6, y))
    order = rng.permutation(len(desks))
    seated = int(rng.integers(1, min(3, len(desks)) + 1))
    people: People = []
    for rank, k in enumerate(order):
        x, y = desks[int(k)]
        offset = float(rng.uniform(-0.3, 0.3))
        room.pieces += office_desk(x, y, x + float(rng.uniform(-0.4, 0.4)))
        behind = (x + offset, y + 0.65)
        if rank < seated:
            spec = ADULTS.person(rng, 0, Activity.SIT, behind)
            plan.take_person(spec)
            people.append(spec)
        elif rng.random() < 0.6:
            room.pieces += chair(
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
    room.pieces += cupboard(-room.width / 2 + 0.35, float(rng.uniform(2.5, 5.0)), 1.0, 1.95)
    return people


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


def _home(room: Room) -> People:
    """A living room with a sofa back or a low table close to the camera (too near for the
    sensor's 0.5 m minimum, and shadowing the room behind it), people beyond it."""
    rng, plan, depth = room.rng, room.plan, room.depth
    side = 1.0 if rng.random() < 0.5 else -1.0
    room.pieces += _near_clutter(rng, side, room.camera)
    near = float(rng.uniform(0.6, 1.0))
    inner_edge = float(rng.uniform(0.1, 0.4))
    if rng.random() < 0.5:
        colour = tuple(rng.uniform(0.2, 0.6, 3))
        length = float(rng.uniform(1.8, 2.4))
        x = side * (inner_edge + length / 2)
        room.pieces += sofa_from_behind(x, near + 0.45, length, colour)
        plan.take((x - 0.9, near + 0.45), 0.5, (x + 0.9, near + 0.45))
    else:
        top, length = float(rng.uniform(0.4, 0.5)), float(rng.uniform(0.9, 1.3))
        x = side * (inner_edge + length / 2)
        room.pieces += table(x, near + 0.3, length, 0.6, top)
        plan.take((x - 0.5, near + 0.3), 0.4, (x + 0.5, near + 0.3))
    room.pieces += sofa(
        float(rng.uniform(-1.0, 1.0)), depth - 0.5, 2.0, tuple(rng.uniform(0.2, 0.6, 3))
    )
    plan.take((-1.5, depth - 0.5), 0.5, (1.5, depth - 0.5))
    room.pieces += television(float(rng.uniform(-1.5, 1.5)), depth)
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
    return people


def _corridor(room: Room) -> People:
    """A long narrow corridor: people walking along it, one standing near a side wall."""
    rng, plan = room.rng, room.plan
    half = room.width / 2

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
                room.pieces += plant(place[0], place[1], float(rng.uniform(1.3, 1.8)))
            else:
                room.pieces += robot(place[0], place[1], float(rng.uniform(1.0, 1.4)))
    room.pieces += door(float(rng.uniform(-0.3, 0.3) * room.width), room.depth)
    return people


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


def _hall(room: Room) -> People:
    """An open hall: 2-6 people crossing each other's paths and standing, distractors about."""
    rng, plan = room.rng, room.plan
    count = int(rng.integers(2, 7))
    people: People = []
    for k in range(count):
        if k < count - 1 or rng.random() < 0.5:
            people.append(_crosser(rng, plan, k % 2 == 1))
        else:
            people.append(_stander(rng, plan, (2.0, 5.0)))
    return people


def _groups(room: Room) -> People:
    """3-6 people walking abreast, 0.05-0.3 m between neighbours, away or towards the camera."""
    rng, plan = room.rng, room.plan
    count = int(rng.integers(3, 7))
    y = float(rng.uniform(2.2, 3.8))
    heading = float(rng.uniform(-0.35, 0.35)) + (0.0 if rng.random() < 0.5 else math.pi)
    group = side_by_side(rng, 1, count, (float(rng.uniform(-0.3, 0.3)), y), heading, 1.6)
    for spec in group:
        plan.take_person(spec)
    people: People = list(group)
    if count < 6 and rng.random() < 0.4:
        people.append(_stander(rng, plan, (y + 1.2, y + 2.5)))
    return people


def _wall(room: Room) -> People:
    """People standing a few centimetres in front of the back wall 3-6.5 m away; a walker."""
    rng, plan, depth = room.rng, room.plan, room.depth
    people: People = []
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
        spot = plan.draw(
            rng,
            (-room.width / 2 + 0.6, room.width / 2 - 0.6),
            (depth - 0.3, depth - 0.28),
            0.4,
        )
        if spot is not None:
            room.pieces += cupboard(spot[0], depth - 0.3, 0.8, float(rng.uniform(1.7, 2.0)))
    return people


def _border(room: Room) -> People:
    """People close to the camera and cut by the left or right image border; one in view."""
    rng, plan = room.rng, room.plan

    def cut() -> PersonSpec | None:
        y = float(rng.uniform(0.9, 2.5))
        side = 1.0 if rng.random() < 0.5 else -1.0
        x = side * (EDGE_SLOPE * y + float(rng.uniform(-0.25, 0.15)))
        if not (plan.free((x, y), 0.35) and abs(x) < room.width / 2 - 0.4):
            return None
        activity = Activity.STAND if rng.random() < 0.6 else Activity.AWAY
        return ADULTS.person(rng, 0, activity, (x, y))

    people = [_placed(plan, cut) for _ in range(int(rng.integers(1, 3)))]
    people.append(_stander(rng, plan, (2.2, 4.0)))
    return people


OFFICE = RoomKind(Shell((7.0, 10.0), (8.0, 11.0), (2.7, 3.2)), _office, (1, 3), most_people=6)
HOME = RoomKind(Shell((4.5, 6.5), (4.5, 6.5)), _home, (1, 4))
CORRIDOR = RoomKind(Shell((1.8, 3.0), (9.0, 14.0), (2.5, 3.0)), _corridor, None)
HALL = RoomKind(Shell((10.0, 16.0), (10.0, 14.0), (3.5, 5.0)), _hall, (2, 5))
GROUPS = RoomKind(Shell((8.0, 12.0), (9.0, 12.0), (2.8, 4.0)), _groups, (0, 3))
WALL = RoomKind(Shell((5.0, 8.0), (3.0, 6.5)), _wall, None)
BORDER = RoomKind(Shell((5.0, 8.0), (5.0, 8.0)), _border, (0, 2))
