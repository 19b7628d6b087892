"""Scene presets: a room, its furniture and distractors, the people in it and the camera pose.

Each preset builds a ``Layout`` deterministically from a seed.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from zlib import crc32

import numpy as np

from peoplepose.errors import ParameterError
from peoplepose.synth.bodies import Activity, PersonSpec, chair, chairs_under
from peoplepose.synth.crowds import Population
from peoplepose.synth.furniture import (
    Pieces,
    coat_rack,
    cupboard,
    desk_with_screen,
    door,
    plant,
    room,
    sofa,
    table,
    television,
)
from peoplepose.synth.layout import CAMERAS, CameraPose, Layout
from peoplepose.synth.meshes import Soup


@dataclass(frozen=True)
class ScenePreset:
    """A named scene: a one-line description and a builder of layouts from a random generator."""

    name: str
    description: str
    camera: str
    build: Callable[[np.random.Generator, CameraPose], Layout]

    def layout(self, seed: int) -> Layout:
        """The scene's layout for one seed (deterministic)."""
        rng = np.random.default_rng([seed, crc32(self.name.encode())])
        return self.build(rng, CAMERAS[self.camera])


PRESET_PEOPLE = Population((1.55, 2.0), (0.85, 1.2), (0.7, 1.3), child_share=0.2)
"""The presets' people: one in five a child of 1.1-1.45 m, the adults 1.55-2.0 m tall."""


def _walker(
    rng: np.random.Generator, pid: int, depth_range: tuple[float, float], half_width: float
) -> PersonSpec:
    y = float(rng.uniform(*depth_range))
    reach = min(0.6 * y + 0.4, half_width - 0.5)
    if rng.random() < 0.35:
        x = float(rng.uniform(-0.3, 0.3) * reach)
        far = float(min(depth_range[1] + 1.0, 6.0))
        return PRESET_PEOPLE.person(
            rng, pid, Activity.WALK, (x, max(depth_range[0], 1.6)), (x * 0.5, far)
        )
    return PRESET_PEOPLE.person(
        rng, pid, Activity.WALK, (-reach, y), (reach, y + float(rng.uniform(-0.8, 0.8)))
    )


def _layout(
    pieces: Pieces, people: list[PersonSpec], camera: CameraPose, rng: np.random.Generator
) -> Layout:
    return Layout(Soup.of(pieces + chairs_under(people, rng)), tuple(people), camera)


def build_lab(rng: np.random.Generator, camera: CameraPose) -> Layout:
    """An uncluttered lab with people walking."""
    width, depth = float(rng.uniform(6.0, 8.0)), float(rng.uniform(7.0, 9.5))
    pieces = room(rng, width, depth)
    pieces += cupboard(-width / 2 + 0.35, float(rng.uniform(3.0, 5.0)), 1.0, 1.95)
    pieces += desk_with_screen(width / 2 - 0.8, float(rng.uniform(3.0, 5.5)))
    pieces += door(float(rng.uniform(-1.0, 1.5)), depth)
    n = int(rng.integers(1, 4))
    people = [_walker(rng, k + 1, (2.0, 5.0), width / 2) for k in range(n)]
    return _layout(pieces, people, camera, rng)


def _living(rng: np.random.Generator) -> tuple[Pieces, float, float]:
    width, depth = float(rng.uniform(5.0, 6.5)), float(rng.uniform(5.5, 7.0))
    pieces = room(rng, width, depth)
    pieces += sofa(float(rng.uniform(-1.0, 1.0)), depth - 0.5, 2.0, tuple(rng.uniform(0.2, 0.6, 3)))
    pieces += television(float(rng.uniform(-1.5, 1.5)), depth)
    pieces += table(float(rng.uniform(-0.8, 0.8)), depth - 1.7, 1.1, 0.6, 0.45)
    y_rack, y_plant = float(rng.uniform(3.8, 4.6)), float(rng.uniform(3.8, 4.6))
    pieces += coat_rack(-min(width / 2 - 0.5, 0.45 * y_rack), y_rack, rng)
    pieces += plant(min(width / 2 - 0.5, 0.45 * y_plant), y_plant, float(rng.uniform(1.5, 1.9)))
    pieces += cupboard(-width / 2 + 0.35, float(rng.uniform(4.0, depth - 1.0)), 0.9, 1.9)
    pieces += door(width / 2 - 1.0, depth)
    return pieces, width, depth


def build_living_room(rng: np.random.Generator, camera: CameraPose) -> Layout:
    """Clutter and human-sized distractors; someone sits, someone stands, someone walks."""
    pieces, width, _ = _living(rng)
    people = [
        PRESET_PEOPLE.person(
            rng, 1, Activity.SIT, (float(rng.uniform(-1.2, -0.3)), float(rng.uniform(2.5, 3.5)))
        ),
        PRESET_PEOPLE.person(
            rng, 2, Activity.STAND, (float(rng.uniform(0.4, 1.2)), float(rng.uniform(2.2, 3.8)))
        ),
    ]
    if rng.random() < 0.6:
        people.append(_walker(rng, 3, (2.0, 4.0), width / 2))
    return _layout(pieces, people, camera, rng)


def build_low_robot(rng: np.random.Generator, camera: CameraPose) -> Layout:
    """A camera 0.3 m above the floor looking up at people nearby."""
    width, depth = float(rng.uniform(6.0, 8.0)), float(rng.uniform(6.0, 8.0))
    pieces = room(rng, width, depth) + cupboard(width / 2 - 0.4, 3.5, 1.0, 1.95)
    people = [_walker(rng, 1, (1.8, 3.5), width / 2)]
    people += [
        PRESET_PEOPLE.person(
            rng, 2, Activity.STAND, (float(rng.uniform(-1.0, 1.0)), float(rng.uniform(2.0, 4.0)))
        )
    ]
    if rng.random() < 0.5:
        people.append(_walker(rng, 3, (2.5, 4.5), width / 2))
    return _layout(pieces, people, camera, rng)


def build_crowd(rng: np.random.Generator, camera: CameraPose) -> Layout:
    """Four to six people crossing at different depths, occluding each other."""
    width, depth = float(rng.uniform(7.0, 9.0)), float(rng.uniform(7.5, 9.5))
    pieces = room(rng, width, depth) + door(float(rng.uniform(-2.0, 2.0)), depth)
    pieces += plant(-width / 2 + 0.6, 4.0, 1.7)
    n = int(rng.integers(4, 7))
    people = [_walker(rng, k + 1, (1.8 + 0.7 * k, 2.4 + 0.7 * k), width / 2) for k in range(n - 2)]
    people.append(
        PRESET_PEOPLE.person(
            rng,
            n - 1,
            Activity.STAND,
            (float(rng.uniform(-0.8, 0.8)), float(rng.uniform(3.0, 4.5))),
        )
    )
    people.append(
        PRESET_PEOPLE.person(
            rng, n, Activity.AWAY, (float(rng.uniform(-1.5, 1.5)), float(rng.uniform(2.5, 5.0)))
        )
    )
    return _layout(pieces, people, camera, rng)


def build_empty(rng: np.random.Generator, camera: CameraPose) -> Layout:
    """A furnished room with distractors and nobody in it."""
    pieces, _, _ = _living(rng)
    pieces += chair(0.3, 2.5, float(np.pi), 0.45, (0.3, 0.3, 0.35))
    return _layout(pieces, [], camera, rng)


def build_partial(rng: np.random.Generator, camera: CameraPose) -> Layout:
    """People close to the camera, cut by the frame edges."""
    width, depth = float(rng.uniform(5.0, 7.0)), float(rng.uniform(5.0, 7.0))
    pieces = room(rng, width, depth) + cupboard(-width / 2 + 0.35, 3.0, 1.0, 1.95)
    y1 = float(rng.uniform(0.9, 1.4))
    side = 1.0 if rng.random() < 0.5 else -1.0
    people = [
        PRESET_PEOPLE.person(
            rng, 1, Activity.STAND, (side * float(rng.uniform(0.45, 0.7)) * y1, y1)
        ),
        PRESET_PEOPLE.person(
            rng, 2, Activity.WALK, (-1.2, 1.6), (1.2, float(rng.uniform(1.3, 1.9)))
        ),
    ]
    return _layout(pieces, people, camera, rng)


SCENES: Mapping[str, ScenePreset] = MappingProxyType(
    {
        p.name: p
        for p in (
            ScenePreset(
                "lab", "uncluttered lab, camera 1.2 m level, 1-3 people walking", "level", build_lab
            ),
            ScenePreset(
                "living_room",
                "clutter and distractors, camera 1.6 m tilted down; sitting, standing, walking",
                "high_down",
                build_living_room,
            ),
            ScenePreset(
                "low_robot",
                "camera 0.3 m above the floor looking up at 2-3 people",
                "low_up",
                build_low_robot,
            ),
            ScenePreset(
                "crowd",
                "4-6 people crossing at different depths, occluding each other",
                "level",
                build_crowd,
            ),
            ScenePreset(
                "empty",
                "furnished room with coat rack, plant, cupboard, door; nobody",
                "level",
                build_empty,
            ),
            ScenePreset(
                "partial",
                "people close to the camera, cut by the frame edges",
                "level",
                build_partial,
            ),
        )
    }
)


def preset(name: str) -> ScenePreset:
    """The preset called ``name``; ParameterError naming the allowed ones otherwise."""
    if name not in SCENES:
        msg = f"scene must be one of {', '.join(SCENES)}, but got {name!r}"
        raise ParameterError(msg)
    return SCENES[name]


__all__ = ["CAMERAS", "SCENES", "CameraPose", "Layout", "ScenePreset", "preset"]
