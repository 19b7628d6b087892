"""People of the scene families: adults drawn per seed, side-by-side groups, people standing a
few centimetres in front of a wall, and a floor plan that keeps bodies and furniture apart.

Sizes come from the body model in ``peoplepose.synth.bodies`` and from adult anthropometry.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from peoplepose.synth.bodies import Activity, PersonSpec, pose_body
from peoplepose.synth.materials import HAIR_COLOURS, SHIRTS, SKIN_TONES, TROUSERS

ADULT_HEIGHT_M = (1.5, 1.95)  # adult stature, short women to tall men (about 2nd-98th pct.)
GIRTH = (0.8, 1.05)  # body model width scale: 0.44-0.55 m across the arms at 1.75 m tall
WALK_SPEED_MPS = (0.8, 1.4)  # ordinary indoor walking speeds
GROUP_GAP_M = (0.05, 0.3)  # free space between neighbours' arms in a group walking abreast
WALL_GAP_M = (0.03, 0.1)  # between a person's back and the wall they stand against
BODY_RADIUS_M = 0.35  # floor-plan footprint of a person (half a stride, half the arms' span)
SWAY_SAMPLES = 9  # instants of a standing person's sway checked against the wall


@dataclass(frozen=True)
class Population:
    """Whom a scene draws: statures (with a share of children), body builds, walking speeds."""

    height_m: tuple[float, float]
    girth: tuple[float, float]
    speed_mps: tuple[float, float]
    child_share: float = 0.0
    child_height_m: tuple[float, float] = (1.1, 1.45)

    def person(
        self,
        rng: np.random.Generator,
        pid: int,
        activity: Activity,
        a: tuple[float, float],
        b: tuple[float, float] | None = None,
    ) -> PersonSpec:
        """A person of drawn stature, build, clothes, walking speed and start, doing
        ``activity`` at ``a`` (to ``b``); the draws come in one fixed order, so a seed gives one
        person (a population without children draws no child coin)."""
        child = self.child_share > 0 and rng.random() < self.child_share
        height = float(rng.uniform(*(self.child_height_m if child else self.height_m)))
        return PersonSpec(
            pid=pid,
            height=height,
            girth=float(rng.uniform(*self.girth)),
            skin=SKIN_TONES[int(rng.integers(len(SKIN_TONES)))],
            hair=HAIR_COLOURS[int(rng.integers(len(HAIR_COLOURS)))],
            shirt=SHIRTS[int(rng.integers(len(SHIRTS)))],
            trousers=TROUSERS[int(rng.integers(len(TROUSERS)))],
            striped=bool(rng.random() < 0.3),
            activity=activity,
            a=a,
            b=a if b is None else b,
            speed=float(rng.uniform(*self.speed_mps)),
            start=float(rng.uniform(0.0, 5.0)),
        )


ADULTS = Population(ADULT_HEIGHT_M, GIRTH, WALK_SPEED_MPS)
"""Adults of drawn height, build and clothes: the people of the scene families."""


def half_width_m(spec: PersonSpec) -> float:
    """Half the body's width across the shoulders and arms, measured on its mesh."""
    upright = replace(spec, activity=Activity.WALK, a=(0.0, 0.0), b=(0.0, 1.0), start=0.0)
    vertices = np.concatenate([m.vertices for m, _ in pose_body(upright, 0.0, 0).pieces])
    return float(np.abs(vertices[:, 0]).max())


def side_by_side(
    rng: np.random.Generator,
    first_pid: int,
    count: int,
    centre: tuple[float, float],
    heading_rad: float,
    length_m: float,
    group: int = 1,
) -> list[PersonSpec]:
    """``count`` people walking abreast along ``heading_rad`` (0 = away from the camera, +y),
    ``GROUP_GAP_M`` apart arm to arm, back and forth over ``length_m`` in step."""
    people = [ADULTS.person(rng, first_pid + k, Activity.WALK, (0.0, 0.0)) for k in range(count)]
    halves = [half_width_m(p) for p in people]
    gaps = rng.uniform(*GROUP_GAP_M, size=count - 1)
    offsets = np.concatenate([[0.0], np.cumsum(np.add(halves[:-1], halves[1:]) + gaps)])
    offsets -= offsets.mean()
    forward = np.array([np.sin(heading_rad), np.cos(heading_rad)])
    right = np.array([forward[1], -forward[0]])
    speed, start = float(rng.uniform(*WALK_SPEED_MPS)), float(rng.uniform(0.0, length_m))
    out = []
    for slot, (person, offset) in enumerate(zip(people, offsets, strict=True)):
        a = np.asarray(centre) + offset * right - 0.5 * length_m * forward
        b = a + length_m * forward
        out.append(
            replace(
                person,
                a=(float(a[0]), float(a[1])),
                b=(float(b[0]), float(b[1])),
                speed=speed,
                start=start,
                group=group,
                slot=slot,
            )
        )
    return out


def _back_y(spec: PersonSpec) -> float:
    """The largest y any vertex of a standing person reaches over their sway."""
    period = 2.0 * np.pi / 0.7
    return max(
        float(np.concatenate([m.vertices[:, 1] for m, _ in pose_body(spec, t, 0).pieces]).max())
        for t in np.linspace(0.0, period, SWAY_SAMPLES)
    )


def against_wall(rng: np.random.Generator, pid: int, x: float, wall_y: float) -> PersonSpec:
    """A person standing with their back ``WALL_GAP_M`` in front of the wall at ``wall_y``."""
    gap = float(rng.uniform(*WALL_GAP_M))
    spec = ADULTS.person(rng, pid, Activity.STAND, (x, wall_y - 0.3))
    for _ in range(3):
        y = spec.a[1] + (wall_y - gap - _back_y(spec))
        spec = replace(spec, a=(x, y), b=(x, y))
    return spec


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    t = 0.0 if not ab.any() else float(np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0.0, 1.0))
    return float(np.linalg.norm(p - (a + t * ab)))


@dataclass
class FloorPlan:
    """Footprints taken on the floor (segments with a radius), to keep things apart."""

    taken: list[tuple[np.ndarray, np.ndarray, float]] = field(default_factory=list)

    def free(
        self, a: tuple[float, float], radius: float, b: tuple[float, float] | None = None
    ) -> bool:
        """Whether a footprint (a disc, or a capsule from ``a`` to ``b``) overlaps nothing."""
        pa, pb = np.asarray(a), np.asarray(a if b is None else b)
        for qa, qb, r in self.taken:
            samples = np.linspace(0.0, 1.0, 9)[:, None]
            points = pa + samples * (pb - pa)
            if min(_segment_distance(p, qa, qb) for p in points) < r + radius:
                return False
        return True

    def take(
        self, a: tuple[float, float], radius: float, b: tuple[float, float] | None = None
    ) -> None:
        """Mark a footprint as taken."""
        self.taken.append((np.asarray(a), np.asarray(a if b is None else b), radius))

    def take_person(self, spec: PersonSpec) -> None:
        """Mark a person's path (or place) as taken."""
        self.take(spec.a, BODY_RADIUS_M, spec.b)

    def draw(
        self,
        rng: np.random.Generator,
        x_range: tuple[float, float],
        y_range: tuple[float, float],
        radius: float,
        tries: int = 40,
    ) -> tuple[float, float] | None:
        """A free spot in the box drawn at random (taken), or None after ``tries`` misses."""
        for _ in range(tries):
            spot = (float(rng.uniform(*x_range)), float(rng.uniform(*y_range)))
            if self.free(spot, radius):
                self.take(spot, radius)
                return spot
        return None
