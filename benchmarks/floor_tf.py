"""The floor from tf against the fitted floor: quality and floor error on scene families.

Each family recording (``--frames`` frames at 10 fps, 640x480, as ``quality.py``) is written
twice with ``peoplepose.synth.write_recording``: without tf, and with the rig's pose on
``/tf_static`` (``tf=True``); both are read back with ``open_recording``. On the file without
tf run the defaults of fusion, ppm and tabletop; on the file with tf run fusion (its default
takes the tf floor) and ppm and tabletop with ``floor_from_tf=True``. Scored as ``quality.py``
scores (gate 0.5 m). The floor's error against the truth (the rig's plane, from the layout):
per frame, the angle between the normals and the difference of the camera heights, for the
floor a detector gets (``fit``: a fit per frame, tabletop's and ppm's default; ``held``: the
floor carried over the recording, fusion's; ``tf``: from the file's tf).

``--speed FILE``: frames per second of ``open_recording(FILE).frames()`` (median of
``--rounds``), to compare checkouts: run it with each one first on PYTHONPATH.

    python benchmarks/floor_tf.py [--families groups,office] [--seeds 0-9] [--frames 3]
    python benchmarks/floor_tf.py --speed REC [--rounds 5]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import importlib.util  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from collections.abc import Sequence  # noqa: E402
from pathlib import Path  # noqa: E402
from types import ModuleType  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

from peoplepose.detectors.floor import FloorTracker  # noqa: E402
from peoplepose.detectors.ground import GroundPlane  # noqa: E402
from peoplepose.frame import Frame  # noqa: E402
from peoplepose.io.recording import open_recording  # noqa: E402
from peoplepose.synth.families import seeds_in  # noqa: E402

DETECTORS = ("fusion", "ppm", "tabletop")
FPS = 10.0


def _quality() -> ModuleType:
    """benchmarks/quality.py, for its tallies and seeds."""
    path = Path(__file__).resolve().parent / "quality.py"
    spec = importlib.util.spec_from_file_location("quality_benchmark", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def _frames(path: Path) -> list[Frame]:
    with open_recording(path) as rec:
        return list(rec.frames())


def _errors(plane: GroundPlane | None, normal: np.ndarray, height: float) -> tuple[float, float]:
    """(angle deg, |height| m) of a floor against the truth; inf for no floor."""
    if plane is None:
        return float("inf"), float("inf")
    cos = float(np.clip(np.dot(plane.normal, normal), -1.0, 1.0))
    return float(np.degrees(np.arccos(cos))), abs(plane.camera_height_m - height)


def one_recording(
    q: ModuleType, family: str, seed: int, frames: int, folder: Path
) -> tuple[dict[str, Any], dict[str, list[tuple[float, float]]]]:
    """Tallies per (detector, file) and floor errors per kind for one family recording."""
    from peoplepose.synth import write_recording
    from peoplepose.synth.families import scene_source

    plain = write_recording(folder / "plain.mcap", family, frames, seed, FPS)
    with_tf = write_recording(folder / "tf.mcap", family, frames, seed, FPS, tf=True)
    camera = scene_source(family).layout(seed).camera
    rotation, _ = camera.world_to_camera()
    truth = rotation[:, 2], camera.height_m
    tallies: dict[str, Any] = {}
    runs = {
        "no tf": (plain, {}),
        "tf": (with_tf, {"ppm": {"floor_from_tf": True}, "tabletop": {"floor_from_tf": True}}),
    }
    loaded = {}
    for label, (path, params) in runs.items():
        loaded[label] = _frames(path)
        found = q.score_frames(loaded[label], DETECTORS, stills=False, params=params)
        tallies.update({(name, label): tally for name, tally in found.items()})
    errors: dict[str, list[tuple[float, float]]] = {"fit": [], "held": [], "tf": []}
    held, from_tf = FloorTracker(), FloorTracker(from_tf=True)
    for frame in _frames(plain):
        errors["fit"].append(_errors(FloorTracker(hold=False).floor(frame).plane, *truth))
        errors["held"].append(_errors(held.floor(frame).plane, *truth))
    for frame in _frames(with_tf):
        errors["tf"].append(_errors(from_tf.floor(frame).plane, *truth))
    return tallies, errors


def _summary(values: list[tuple[float, float]]) -> str:
    angles = np.array([a for a, _ in values])
    heights = np.array([h for _, h in values])
    found = np.isfinite(angles)
    off = int(np.count_nonzero(~found | (angles > 5.0) | (heights > 0.10)))
    if not found.any():
        return f"no floor in {len(values)} frames"
    a, h = angles[found], heights[found]
    return (
        f"angle median {np.median(a):.3g} / p95 {np.percentile(a, 95):.3g} / max {a.max():.3g}"
        f" deg; height median {np.median(h):.3g} / p95 {np.percentile(h, 95):.3g} / max"
        f" {h.max():.3g} m; none {int(np.count_nonzero(~found))}, none or off by >5 deg or"
        f" >0.1 m: {off} of {len(values)}"
    )


def quality_run(families: Sequence[str], seeds: Sequence[int], frames: int) -> None:
    """Print F1 per family and detector, without tf and with it, and the floor errors."""
    q = _quality()
    per_family: dict[str, dict[Any, Any]] = {}
    errors: dict[str, list[tuple[float, float]]] = {"fit": [], "held": [], "tf": []}
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        for family in families:
            rows = per_family.setdefault(family, {})
            for seed in seeds:
                tallies, errs = one_recording(q, family, seed, frames, Path(tmp))
                for key, tally in tallies.items():
                    rows.setdefault(key, q.Tally()).merge(tally)
                for kind, values in errs.items():
                    errors[kind] += values
    everything: dict[Any, Any] = {}
    for rows in per_family.values():
        for key, tally in rows.items():
            everything.setdefault(key, q.Tally()).merge(tally)
    per_family["all families"] = everything
    header = ["family"] + [f"{n} {label}" for n in DETECTORS for label in ("no tf", "tf")]
    print("F1 (precision/recall), gate 0.5 m; seeds", ",".join(map(str, seeds)))
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for family, rows in per_family.items():
        cells = [
            q._f1_cell(rows[(n, label)].totals) for n in DETECTORS for label in ("no tf", "tf")
        ]
        print(f"| {family} | " + " | ".join(cells) + " |")
    print()
    for kind, values in errors.items():
        print(f"floor {kind}: {_summary(values)}")
    print(f"({time.perf_counter() - start:.0f} s)")


def speed(path: Path, rounds: int) -> None:
    """Print the median frames per second of reading ``path``'s frames."""
    rates = []
    for _ in range(rounds + 1):
        begin = time.perf_counter()
        count = len(_frames(path))
        rates.append(count / (time.perf_counter() - begin))
    print(f"{path.name}: {statistics.median(rates[1:]):.1f} frames/s ({count} frames)")


def main(argv: Sequence[str] | None = None) -> int:
    """Run the comparison (or the speed check) and print it."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--families", default=None, help="comma list (default: all)")
    parser.add_argument("--seeds", default="0-9")
    parser.add_argument("--frames", type=int, default=3)
    parser.add_argument("--speed", type=Path, default=None, metavar="REC")
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args(argv)
    if args.speed is not None:
        speed(args.speed, args.rounds)
        return 0
    from peoplepose.synth.families import FAMILIES

    families = args.families.split(",") if args.families else list(FAMILIES)
    quality_run(families, seeds_in(args.seeds), args.frames)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
