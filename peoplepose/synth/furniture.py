"""Rooms, furniture and human-sized distractors, as tagged meshes in world coordinates.

World frame: x right, y forward (away from the camera), z up, floor at z = 0.
"""

from __future__ import annotations

import numpy as np

from peoplepose.synth.bodies import Colour
from peoplepose.synth.materials import Material
from peoplepose.synth.meshes import Mesh, Surface, box, cylinder, ellipsoid

Pieces = list[tuple[Mesh, Surface]]
CEILING_M = 2.8


def _plain(colour: Colour, material: Material = Material.PLAIN) -> Surface:
    return Surface(0, material, colour)


def room(
    rng: np.random.Generator, width: float, depth: float, ceiling_m: float = CEILING_M
) -> Pieces:
    """Floor, ceiling and four walls; the camera stands near the front wall at the origin."""
    wall = _plain(tuple(rng.uniform(0.78, 0.92, 3)), Material.WALL)
    floor = _plain(tuple(rng.uniform(0.5, 0.7) * np.array([1.0, 0.85, 0.7])), Material.TILES)
    hw = width / 2.0
    return [
        (box((width, depth + 1.0, 0.1), (0.0, depth / 2.0, -0.05)), floor),
        (box((width, depth + 1.0, 0.1), (0.0, depth / 2.0, ceiling_m + 0.05)), wall),
        (box((width, 0.1, ceiling_m), (0.0, depth + 0.05, ceiling_m / 2)), wall),
        (box((width, 0.1, ceiling_m), (0.0, -0.55, ceiling_m / 2)), wall),
        (box((0.1, depth + 1.0, ceiling_m), (-hw - 0.05, depth / 2.0, ceiling_m / 2)), wall),
        (box((0.1, depth + 1.0, ceiling_m), (hw + 0.05, depth / 2.0, ceiling_m / 2)), wall),
        (box((width, 0.02, 0.1), (0.0, depth - 0.01, 0.05)), _plain((0.3, 0.3, 0.3))),
    ]


def cupboard(x: float, y: float, width: float, height: float) -> Pieces:
    """A tall two-door cupboard (human-sized, a classic false positive)."""
    body = _plain((0.82, 0.82, 0.8))
    return [
        (box((width, 0.55, height), (x, y, height / 2)), body),
        (box((0.01, 0.01, height - 0.1), (x, y - 0.28, height / 2)), _plain((0.2, 0.2, 0.2))),
        (box((0.1, 0.03, 0.02), (x, y - 0.29, height * 0.55)), _plain((0.2, 0.25, 0.4))),
    ]


def door(x: float, wall_y: float) -> Pieces:
    """A wooden door with a frame and a handle on the back wall."""
    return [
        (box((1.02, 0.06, 2.12), (x, wall_y - 0.03, 1.06)), _plain((0.85, 0.85, 0.82))),
        (
            box((0.9, 0.06, 2.05), (x, wall_y - 0.06, 1.025)),
            _plain((0.72, 0.5, 0.32), Material.WOOD),
        ),
        (box((0.12, 0.05, 0.03), (x + 0.32, wall_y - 0.1, 1.0)), _plain((0.6, 0.6, 0.6))),
    ]


def coat_rack(x: float, y: float, rng: np.random.Generator) -> Pieces:
    """A coat stand with a coat hanging on it."""
    metal = _plain((0.2, 0.18, 0.16))
    coat = Surface(0, Material.FABRIC, tuple(rng.uniform(0.1, 0.5, 3)))
    hang = ellipsoid((0.2, 0.12, 0.45), 12).transformed(
        np.eye(3), np.array([x + 0.05, y - 0.1, 1.25])
    )
    return [
        (cylinder(0.25, 0.03, (x, y, 0.015)), metal),
        (cylinder(0.025, 1.8, (x, y, 0.9)), metal),
        (ellipsoid((0.05, 0.05, 0.05), 8).transformed(np.eye(3), np.array([x, y, 1.82])), metal),
        (hang, coat),
    ]


def plant(x: float, y: float, height: float) -> Pieces:
    """A tall potted plant."""
    leaves = _plain((0.2, 0.45, 0.18), Material.FOLIAGE)
    pieces: Pieces = [
        (cylinder(0.2, 0.38, (x, y, 0.19)), _plain((0.55, 0.3, 0.2))),
        (
            cylinder(0.025, height - 0.5, (x, y, (height - 0.5) / 2 + 0.38)),
            _plain((0.35, 0.25, 0.15)),
        ),
    ]
    for k, (dx, dy, dz, r) in enumerate(
        (
            (0.0, 0.0, 0.0, 0.32),
            (0.18, -0.05, -0.3, 0.25),
            (-0.16, 0.05, -0.25, 0.26),
            (0.0, -0.1, 0.3, 0.22),
        )
    ):
        centre = np.array([x + dx, y + dy, height - 0.35 + dz])
        shape = ellipsoid((r, r * 0.9, r * 1.2), 10 + k)
        pieces.append((shape.transformed(np.eye(3), centre), leaves))
    return pieces


def table(x: float, y: float, width: float, depth: float, height: float) -> Pieces:
    """A table: top and four legs."""
    wood = _plain((0.6, 0.42, 0.28), Material.WOOD)
    pieces: Pieces = [(box((width, depth, 0.04), (x, y, height - 0.02)), wood)]
    for sx in (-1, 1):
        for sy in (-1, 1):
            leg = box(
                (0.05, 0.05, height - 0.04),
                (x + sx * (width / 2 - 0.05), y + sy * (depth / 2 - 0.05), (height - 0.04) / 2),
            )
            pieces.append((leg, wood))
    return pieces


def desk_with_screen(x: float, y: float) -> Pieces:
    """A desk with a monitor whose glossy black screen gives no depth."""
    return [
        *table(x, y, 1.4, 0.7, 0.74),
        (
            box((0.6, 0.05, 0.38), (x, y + 0.1, 0.74 + 0.3)),
            _plain((0.05, 0.05, 0.06), Material.SCREEN),
        ),
        (box((0.08, 0.08, 0.12), (x, y + 0.15, 0.8)), _plain((0.15, 0.15, 0.15))),
    ]


def sofa(x: float, y: float, width: float, colour: Colour) -> Pieces:
    """A sofa against a wall."""
    cloth = Surface(0, Material.FABRIC, colour)
    return [
        (box((width, 0.85, 0.42), (x, y, 0.21)), cloth),
        (box((width, 0.2, 0.45), (x, y + 0.33, 0.62)), cloth),
        (box((0.2, 0.85, 0.2), (x - width / 2 + 0.1, y, 0.52)), cloth),
        (box((0.2, 0.85, 0.2), (x + width / 2 - 0.1, y, 0.52)), cloth),
    ]


def television(x: float, wall_y: float) -> Pieces:
    """A wall-mounted television (no depth on the screen)."""
    return [
        (
            box((1.1, 0.06, 0.65), (x, wall_y - 0.04, 1.35)),
            _plain((0.03, 0.03, 0.04), Material.SCREEN),
        )
    ]


def robot(x: float, y: float, height: float) -> Pieces:
    """A small service robot (human-sized distractor): round base, column, head with a screen."""
    shell = _plain((0.85, 0.85, 0.88))
    dark = _plain((0.15, 0.15, 0.17))
    column = height - 0.55
    return [
        (cylinder(0.27, 0.3, (x, y, 0.15)), shell),
        (cylinder(0.12, column, (x, y, 0.3 + column / 2)), dark),
        (box((0.4, 0.25, 0.15), (x, y, 0.3 + column - 0.1)), shell),
        (
            ellipsoid((0.14, 0.12, 0.13), 10).transformed(
                np.eye(3), np.array([x, y, height - 0.13])
            ),
            shell,
        ),
    ]


def sofa_from_behind(x: float, y: float, width: float, colour: Colour) -> Pieces:
    """A sofa seen from its back (the camera behind it): its backrest faces the camera."""
    cloth = Surface(0, Material.FABRIC, colour)
    return [
        (box((width, 0.85, 0.42), (x, y, 0.21)), cloth),
        (box((width, 0.2, 0.5), (x, y - 0.33, 0.65)), cloth),
        (box((0.2, 0.85, 0.2), (x - width / 2 + 0.1, y, 0.52)), cloth),
        (box((0.2, 0.85, 0.2), (x + width / 2 - 0.1, y, 0.52)), cloth),
    ]


def office_desk(x: float, y: float, screen_x: float) -> Pieces:
    """An office desk (1.4 x 0.7 m, 0.74 m high) with a monitor at ``screen_x`` and a front
    panel that hides the legs of whoever sits behind it."""
    panel = _plain((0.55, 0.55, 0.58))
    return [
        *table(x, y, 1.4, 0.7, 0.74),
        (box((1.3, 0.02, 0.45), (x, y - 0.3, 0.45)), panel),
        (
            box((0.55, 0.04, 0.34), (screen_x, y + 0.15, 0.74 + 0.27)),
            _plain((0.05, 0.05, 0.06), Material.SCREEN),
        ),
        (box((0.08, 0.08, 0.1), (screen_x, y + 0.2, 0.79)), _plain((0.15, 0.15, 0.15))),
    ]
