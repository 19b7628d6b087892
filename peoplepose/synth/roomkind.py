"""A family's room as data: the ranges its size is drawn from, what furnishes it, how many
human-sized distractors follow, and the one order in which ``RoomKind.build`` draws them."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from peoplepose.synth.bodies import PersonSpec
from peoplepose.synth.crowds import FloorPlan
from peoplepose.synth.furniture import CEILING_M, Pieces, coat_rack, cupboard, plant, robot, room
from peoplepose.synth.layout import CameraPose

EDGE_SLOPE = 0.6  # |x| / y of the horizontal image edge (tan 31 deg for a Kinect)

People = list[PersonSpec | None]
"""The people a room's furnishing drew (None where one found no free place)."""


@dataclass(frozen=True)
class Shell:
    """Ranges the size of a family's room is drawn from (metres); no ceiling range: 2.8 m."""

    width_m: tuple[float, float]
    depth_m: tuple[float, float]
    ceiling_m: tuple[float, float] | None = None

    def draw(self, rng: np.random.Generator) -> tuple[float, float, float]:
        """Width, depth and ceiling height, drawn in that order."""
        width, depth = float(rng.uniform(*self.width_m)), float(rng.uniform(*self.depth_m))
        ceiling = CEILING_M if self.ceiling_m is None else float(rng.uniform(*self.ceiling_m))
        return width, depth, ceiling


@dataclass
class Room:
    """A drawn room being furnished: the generator, the floor plan, the camera, its width and
    depth, and the pieces placed so far (walls, floor and ceiling first)."""

    rng: np.random.Generator
    plan: FloorPlan
    camera: CameraPose
    width: float
    depth: float
    pieces: Pieces


@dataclass(frozen=True)
class RoomKind:
    """A family's room: its shell, what ``furnish`` puts in it (furniture and people), how many
    distractors follow (``rng.integers`` of the range; None: none drawn), at most how many
    people it keeps."""

    shell: Shell
    furnish: Callable[[Room], People]
    distractors: tuple[int, int] | None
    most_people: int | None = None

    def build(
        self, rng: np.random.Generator, plan: FloorPlan, camera: CameraPose
    ) -> tuple[Pieces, list[PersonSpec]]:
        """The room's pieces and its people numbered 1..n, drawn in one fixed order from ``rng``:
        size, walls, furnishing, distractors."""
        width, depth, ceiling = self.shell.draw(rng)
        built = Room(rng, plan, camera, width, depth, room(rng, width, depth, ceiling))
        people = self.furnish(built)
        if self.distractors is not None:
            count = int(rng.integers(*self.distractors))
            built.pieces += distractors(rng, plan, count, width, depth)
        return built.pieces, numbered(people)[: self.most_people]


def distractors(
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


def numbered(people: People) -> list[PersonSpec]:
    """The people placed, numbered 1..n (their labels in the user mask)."""
    found = [p for p in people if p is not None]
    return [replace(p, pid=k + 1) for k, p in enumerate(found)]
