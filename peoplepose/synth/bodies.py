"""People made of parts (head, torso, arms, legs), posed frame by frame along their paths.

World frame: x right, y forward (away from the camera), z up, floor at z = 0. A body's own
frame has x lateral, y the way it faces, z up, and its origin on the floor under the pelvis.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from peoplepose.synth.materials import Material
from peoplepose.synth.meshes import (
    F64,
    Mesh,
    Surface,
    box,
    capsule,
    ellipsoid,
    rotation_x,
    rotation_y,
    rotation_z,
)

Colour = tuple[float, float, float]
STRIDE_PER_HEIGHT = 0.8  # metres walked per gait cycle, per metre of height


class Activity(StrEnum):
    """What a person does during the recording."""

    WALK = "walking"
    STAND = "standing"
    SIT = "sitting"
    AWAY = "turned_away"


@dataclass(frozen=True)
class PersonSpec:
    """One person: body, clothes and what they do (walkers go back and forth from a to b).

    ``group`` > 0 names a group walking abreast and ``slot`` the person's place in it, from
    one side to the other (neighbours have consecutive slots).
    """

    pid: int
    height: float
    girth: float
    skin: Colour
    hair: Colour
    shirt: Colour
    trousers: Colour
    striped: bool
    activity: Activity
    a: tuple[float, float]
    b: tuple[float, float]
    speed: float = 1.0
    start: float = 0.0
    group: int = 0
    slot: int = -1

    def place(self, t: float) -> tuple[float, float, float, float]:
        """(x, y, yaw, gait phase) at time ``t`` seconds; yaw 0 faces +y (away)."""
        ax, ay = self.a
        if self.activity is not Activity.WALK:
            sway = 0.08 * np.sin(0.7 * t + self.pid)
            toward = np.arctan2(ax, ay)
            yaw = sway - toward if self.activity is Activity.AWAY else np.pi - toward + sway
            return ax, ay, float(yaw), 0.0
        bx, by = self.b
        length = float(np.hypot(bx - ax, by - ay))
        s = (self.start + self.speed * t) % (2.0 * length)
        forward = s < length
        f = s / length if forward else 2.0 - s / length
        dx, dy = (bx - ax, by - ay) if forward else (ax - bx, ay - by)
        phase = 2.0 * np.pi * (self.start + self.speed * t) / (STRIDE_PER_HEIGHT * self.height)
        return ax + f * (bx - ax), ay + f * (by - ay), float(np.arctan2(-dx, dy)), float(phase)


@dataclass(frozen=True)
class HeadFrame:
    """A head's centre, rotation (body to world) and semi-axes, for its face texture."""

    centre: F64
    rotation: F64
    radii: F64
    hair: Colour


@dataclass(frozen=True)
class PosedBody:
    """One person's meshes in the world at one instant, with their head and 3-D centre."""

    pieces: list[tuple[Mesh, Surface]]
    head: HeadFrame
    centre: F64


def _limb(mesh: Mesh, joint: F64, rotation: F64) -> Mesh:
    return mesh.transformed(rotation, joint)


def pose_body(spec: PersonSpec, t: float, part: int) -> PosedBody:
    """The person's parts at time ``t``; ``part`` is the index their head frame will get."""
    x, y, yaw, phase = spec.place(t)
    k = spec.height / 1.75
    g = spec.girth
    h = spec.height
    head_scale = k**0.5
    radii = np.array([0.078 * head_scale, 0.095 * head_scale, 0.115 * head_scale])
    sitting = spec.activity is Activity.SIT
    hip = 0.52 * h
    seat = min(0.45, 0.26 * h)
    drop = hip - (seat + 0.09 * k) if sitting else 0.0
    top = h - drop
    shoulder = top - 2.0 * radii[2] - 0.05 * k
    tw, td = 0.18 * k * g, 0.11 * k * g
    ra, rl = 0.05 * k * g**0.5, 0.075 * k * g**0.5
    arm = 0.42 * h
    swing = 0.42 * np.sin(phase) if spec.activity is Activity.WALK else 0.0

    skin = Surface(spec.pid, Material.PLAIN, spec.skin)
    shirt = Surface(spec.pid, Material.STRIPES if spec.striped else Material.FABRIC, spec.shirt)
    legs = Surface(spec.pid, Material.FABRIC, spec.trousers)
    shoes = Surface(spec.pid, Material.PLAIN, (0.12, 0.1, 0.09))
    face = Surface(spec.pid, Material.FACE, spec.skin, part)

    head_centre = np.array([0.0, 0.0, top - radii[2]])
    pieces: list[tuple[Mesh, Surface]] = [
        (ellipsoid(tuple(radii), 16).transformed(np.eye(3), head_centre), face),
        (capsule(0.05 * k, 0.16 * k).transformed(np.eye(3), head_centre - [0, 0, 0.06 * k]), skin),
        (
            capsule(tw, shoulder + 0.05 * k - (hip - drop - 0.06 * k), depth=td).transformed(
                np.eye(3), np.array([0.0, 0.0, shoulder + 0.05 * k])
            ),
            shirt,
        ),
        (
            ellipsoid((tw * 0.95, td * 1.05, 0.11 * k)).transformed(
                np.eye(3), np.array([0, 0, hip - drop])
            ),
            legs,
        ),
    ]
    for side in (-1.0, 1.0):
        joint = np.array([side * (tw + ra * 0.7), 0.0, shoulder - 0.02 * k])
        lift = 0.55 if sitting else side * swing * 0.8
        rot = rotation_x(lift) @ rotation_y(side * -0.12)
        pieces.append((_limb(capsule(ra * 1.1, 0.55 * arm), joint, rot), shirt))
        lower = capsule(ra * 0.9, 0.5 * arm).transformed(np.eye(3), np.array([0, 0, -0.5 * arm]))
        pieces.append((_limb(lower, joint, rot), skin))
        hip_joint = np.array([side * 0.085 * k * g, 0.0, hip - drop])
        if sitting:
            thigh = 0.25 * h
            pieces.append((_limb(capsule(rl, thigh), hip_joint, rotation_x(np.pi / 2)), legs))
            knee = hip_joint + np.array([0.0, thigh - rl, 0.0])
            pieces.append((_limb(capsule(rl * 0.85, knee[2]), knee, np.eye(3)), legs))
            foot = np.array([knee[0], knee[1] + 0.05, 0.04])
        else:
            rot = rotation_x(-side * swing)
            pieces.append((_limb(capsule(rl, hip), hip_joint, rot), legs))
            foot = hip_joint + rot @ np.array([0.0, 0.0, -hip + 0.04])
        shoe = ellipsoid((0.045 * k, 0.12 * k, 0.04 * k), 8)
        pieces.append((shoe.transformed(np.eye(3), foot + np.array([0.0, 0.05 * k, 0.0])), shoes))

    rot = rotation_z(yaw)
    where = np.array([x, y, 0.0])
    world = [(m.transformed(rot, where), s) for m, s in pieces]
    vertices = np.concatenate([m.vertices for m, _ in world])
    centre = (vertices.min(axis=0) + vertices.max(axis=0)) / 2.0
    head = HeadFrame(rot @ head_centre + where, rot, radii, spec.hair)
    return PosedBody(world, head, centre)


def chair(
    x: float, y: float, yaw: float, seat: float, colour: Colour
) -> list[tuple[Mesh, Surface]]:
    """A chair whose seat sits under a sitting person at (x, y) facing ``yaw``."""
    surface = Surface(0, Material.PLAIN, colour)
    parts = [
        box((0.46, 0.46, 0.05), (0.0, 0.08, seat - 0.025)),
        box((0.44, 0.04, 0.5), (0.0, -0.17, seat + 0.3)),
    ]
    parts += [
        box((0.04, 0.04, seat - 0.05), (sx * 0.2, 0.08 + sy * 0.2, (seat - 0.05) / 2))
        for sx in (-1, 1)
        for sy in (-1, 1)
    ]
    rot = rotation_z(yaw)
    return [(p.transformed(rot, np.array([x, y, 0.0])), surface) for p in parts]


def chairs_under(
    people: Sequence[PersonSpec], rng: np.random.Generator
) -> list[tuple[Mesh, Surface]]:
    """A chair under each sitting person, its seat at most 0.45 m high, its colour drawn."""
    pieces: list[tuple[Mesh, Surface]] = []
    for spec in people:
        if spec.activity is Activity.SIT:
            x, y, yaw, _ = spec.place(0.0)
            seat = min(0.45, 0.26 * spec.height)
            pieces += chair(x, y, yaw, seat, tuple(rng.uniform(0.2, 0.6, 3)))
    return pieces
