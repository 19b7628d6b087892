"""How often the fitted floor is the true floor, per scene family, on the synth camera poses.

Each family of ``peoplepose.synth.families`` is rendered for the seeds of a split (TUNING
0-9 by default, as ``benchmarks/quality.py``), ``--frames`` frames at ``--fps`` from frame 0,
640x480. The true floor of a recording is its drawn camera pose (``Layout.camera``: height,
pitch, roll): in camera coordinates its up normal is the third column of the world-to-camera
rotation and the camera is ``height_m`` above it. Per frame, the floor of a detector's default
settings (``FloorSettings()``) is obtained two ways: ``fit`` (``ground_plane``, a fit per
frame, as tabletop and ppm by default) and ``held`` (``FloorTracker``, carried over the
frames, as fusion). A floor is ``right`` when its camera height is within ``--height-cm`` (5)
and its normal within ``--angle-deg`` (3) of the truth; ``high`` when the camera is over
0.5 m lower above it than above the true floor (a desk or seat top taken for the floor);
``none`` when no floor is found.

    python benchmarks/floor.py [--families office,home] [--split tune|val] [--seeds 0-9]
        [--frames 3] [--jobs 2] [--json FILE]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
from collections.abc import Sequence  # noqa: E402
from dataclasses import asdict, dataclass  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from peoplepose.detectors.floor import FloorTracker  # noqa: E402
from peoplepose.detectors.ground import GroundPlane, ground_plane  # noqa: E402
from peoplepose.synth import render_frames  # noqa: E402
from peoplepose.synth.families import FAMILIES, seeds_in  # noqa: E402
from peoplepose.synth.layout import CameraPose  # noqa: E402

SPLITS = {"tune": "0-9", "val": "100-109"}
FRAMES, FPS = 3, 10.0
HEIGHT_CM, ANGLE_DEG = 5.0, 3.0
HIGH_M = 0.5  # a floor this much nearer the camera than the truth is a raised surface
WAYS = ("fit", "held")


@dataclass
class FloorTally:
    """Frames of one family and one way of obtaining the floor, by outcome."""

    frames: int = 0
    right: int = 0
    high: int = 0
    none: int = 0

    def add(self, other: FloorTally) -> None:
        """Add another tally to this one."""
        for name in ("frames", "right", "high", "none"):
            setattr(self, name, getattr(self, name) + getattr(other, name))


def true_floor(pose: CameraPose) -> tuple[np.ndarray, float]:
    """The floor of a synth camera pose in camera coordinates: (unit up normal, offset)."""
    rotation, _ = pose.world_to_camera()
    return rotation[:, 2].copy(), pose.height_m


def outcome(plane: GroundPlane | None, pose: CameraPose, height_m: float, angle_deg: float) -> str:
    """``right``, ``high``, ``none`` or ``wrong`` for one frame's floor against the truth."""
    if plane is None or not plane.found:
        return "none"
    normal, offset = true_floor(pose)
    angle = float(np.degrees(np.arccos(np.clip(np.dot(plane.normal, normal), -1.0, 1.0))))
    if abs(plane.offset - offset) <= height_m and angle <= angle_deg:
        return "right"
    return "high" if plane.offset < offset - HIGH_M else "wrong"


def recording_tallies(
    family: str, seed: int, frames: int, height_m: float, angle_deg: float
) -> dict[str, FloorTally]:
    """The floor outcomes of one family recording, per way of obtaining it."""
    pose = FAMILIES[family].layout(seed).camera
    tracker = FloorTracker()
    tallies = {way: FloorTally() for way in WAYS}
    for synth in render_frames(family, frames, seed, FPS):
        frame = synth.to_frame()
        planes = {"fit": ground_plane(frame), "held": tracker.floor(frame).plane}
        for way, plane in planes.items():
            tally, result = tallies[way], outcome(plane, pose, height_m, angle_deg)
            tally.frames += 1
            if result != "wrong":
                setattr(tally, result, getattr(tally, result) + 1)
    return tallies


def evaluate(
    families: Sequence[str],
    seeds: Sequence[int],
    frames: int,
    jobs: int = 1,
    height_m: float = HEIGHT_CM / 100,
    angle_deg: float = ANGLE_DEG,
) -> dict[str, dict[str, FloorTally]]:
    """Tallies per family (and 'all families') and way, over the seeds."""
    units = [(f, s) for f in families for s in seeds]
    if jobs > 1:
        from joblib import Parallel, delayed

        results = Parallel(n_jobs=jobs)(
            delayed(recording_tallies)(f, s, frames, height_m, angle_deg) for f, s in units
        )
    else:
        results = [recording_tallies(f, s, frames, height_m, angle_deg) for f, s in units]
    rows = {f: {w: FloorTally() for w in WAYS} for f in [*families, "all families"]}
    for (family, _), tallies in zip(units, results, strict=True):
        for way, tally in tallies.items():
            rows[family][way].add(tally)
            rows["all families"][way].add(tally)
    return rows


def floor_table(title: str, rows: dict[str, dict[str, FloorTally]]) -> str:
    """Markdown: per family and way, the share of frames whose floor is right, high, none."""
    lines = [f"### {title}: floor right (desk/seat top taken, none) of frames", ""]
    lines += ["| family | frames | " + " | ".join(WAYS) + " |", "|---" * (len(WAYS) + 2) + "|"]
    for family, tallies in rows.items():
        n = tallies[WAYS[0]].frames
        cells = [
            f"{t.right / max(t.frames, 1):.2f} ({t.high}, {t.none})"
            for t in (tallies[w] for w in WAYS)
        ]
        lines.append(f"| {family} | {n} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    """Print the floor table (and write it as JSON with ``--json``)."""
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--families", default=",".join(FAMILIES), help="comma-separated")
    parser.add_argument("--split", choices=tuple(SPLITS), default="tune")
    parser.add_argument("--seeds", default=None, help="overrides the split's seeds")
    parser.add_argument("--frames", type=int, default=FRAMES)
    parser.add_argument("--height-cm", type=float, default=HEIGHT_CM)
    parser.add_argument("--angle-deg", type=float, default=ANGLE_DEG)
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--json", type=Path, default=None, metavar="FILE")
    args = parser.parse_args(argv)
    families = [f for f in args.families.split(",") if f]
    unknown = [f for f in families if f not in FAMILIES]
    if unknown:
        print(f"ERROR: unknown families {unknown}; valid: {', '.join(FAMILIES)}", file=sys.stderr)
        return 2
    seeds = args.seeds or SPLITS[args.split]
    rows = evaluate(
        families, seeds_in(seeds), args.frames, args.jobs, args.height_cm / 100, args.angle_deg
    )
    title = f"seeds {seeds}, {args.frames} frames each, within {args.height_cm:g} cm"
    print(floor_table(f"{title} / {args.angle_deg:g} deg", rows))
    if args.json is not None:
        out = {f: {w: asdict(t) for w, t in v.items()} for f, v in rows.items()}
        tmp = args.json.with_suffix(args.json.suffix + ".tmp")
        tmp.write_text(json.dumps(out, indent=1))
        tmp.replace(args.json)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
