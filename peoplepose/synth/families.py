"""Scene families: rooms, people and cameras drawn at random per seed, for recordings that
nobody tuned on (next to the six fixed presets of ``peoplepose.synth.scenes``).

Every family draws its camera (``rigs.draw_camera``: 0.3-2.8 m high, pitch -45..+10 deg, roll
up to 5 deg, a Kinect v1 or an Xtion), its room and furniture, 1-6 people and human-sized
distractors from one numpy Generator seeded by (seed, family name): same seed, same bytes.
Their truth puts people at their visible pixels and tags them (``peoplepose.synth.truth``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from zlib import crc32

import numpy as np

from peoplepose.errors import ParameterError
from peoplepose.synth.bodies import PersonSpec, chairs_under
from peoplepose.synth.crowds import FloorPlan
from peoplepose.synth.furniture import Pieces
from peoplepose.synth.layout import CameraPose, Layout
from peoplepose.synth.meshes import Soup
from peoplepose.synth.rigs import draw_camera, draw_sensor
from peoplepose.synth.rooms import (
    BORDER,
    CORRIDOR,
    GROUPS,
    HALL,
    HOME,
    OFFICE,
    WALL,
)
from peoplepose.synth.scenes import SCENES, ScenePreset

Builder = Callable[[np.random.Generator, FloorPlan, CameraPose], tuple[Pieces, list[PersonSpec]]]


@dataclass(frozen=True)
class Family:
    """A named class of scenes: a one-line description and a builder of rooms and people."""

    name: str
    description: str
    build: Builder

    def layout(self, seed: int) -> Layout:
        """The family's layout for one seed (deterministic): camera, room, people."""
        rng = np.random.default_rng([seed, crc32(self.name.encode())])
        camera, sensor = draw_camera(rng), draw_sensor(rng)
        pieces, people = self.build(rng, FloorPlan(), camera)
        pieces += chairs_under(people, rng)
        return Layout(Soup.of(pieces), tuple(people), camera, sensor.focal_px, visible_truth=True)


FAMILIES: Mapping[str, Family] = MappingProxyType(
    {
        f.name: f
        for f in (
            Family(
                "office",
                "rows of desks and chairs; people seated behind desks, walking the aisles",
                OFFICE.build,
            ),
            Family(
                "home",
                "living room, a sofa or table close to the camera (large areas without depth)",
                HOME.build,
            ),
            Family(
                "corridor",
                "long narrow corridor, people walking along it, one by a side wall",
                CORRIDOR.build,
            ),
            Family(
                "hall", "open hall, 2-6 people crossing and standing, distractors about", HALL.build
            ),
            Family(
                "groups",
                "3-6 people walking abreast away from or towards the camera, 0.05-0.3 m apart",
                GROUPS.build,
            ),
            Family(
                "wall",
                "people standing a few cm in front of the back wall, 3-6.5 m away",
                WALL.build,
            ),
            Family("border", "people close to the camera, cut by the image border", BORDER.build),
        )
    }
)


def scene_source(name: str) -> ScenePreset | Family:
    """The preset or family called ``name``; ParameterError naming the allowed ones otherwise."""
    if name in SCENES:
        return SCENES[name]
    if name in FAMILIES:
        return FAMILIES[name]
    msg = f"scene must be one of {', '.join([*SCENES, *FAMILIES])}, but got {name!r}"
    raise ParameterError(msg)


def seeds_in(text: str) -> list[int]:
    """Seeds from '0-9', '0,3,5' or a mix ('0-2,7')."""
    seeds: list[int] = []
    for part in text.split(","):
        low, _, high = part.partition("-")
        seeds += list(range(int(low), int(high or low) + 1))
    return seeds
