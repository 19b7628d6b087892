"""Detection quality per scene family and per detector, on tuning and validation seeds.

Each family of ``peoplepose.synth.families`` is rendered for every seed of a split (TUNING
seeds 0-9, on which defaults may be chosen; VALIDATION seeds 100-109, which only report),
``--frames`` frames at ``--fps`` from frame 0, 640x480; the default detectors run on every
frame in order, sharing each frame's cache as a run does, fusion reset at the start of each
recording. The real dev frames (``../shared/data/uc3m/depth`` and ``height``, via the uc3m
importer) are scored as stills (fusion reset before every frame). Scoring is DESIGN.md's:
``peoplepose.metrics`` (Hungarian pairs on 3-D distance, gate 0.5 m).

Besides F1 (precision / recall), the issue's target measures:
- standing: the share of true people tagged ``standing_visible`` (upright, >= 90 % of the
  body in view, 1-5 m away over the floor) that a detector's pairs include;
- groups: the share of people walking abreast (tagged ``group``) that are paired, and the
  neighbour pairs reported as one: two people of a group with consecutive slots, not both
  paired, with exactly one detection within the gate of either of them, and that detection
  nearer their midpoint than either person;
- of those people walking abreast, the share found among the ones at least half in view
  (``visible_fraction`` >= ``IN_VIEW_FRACTION``): the rest are slices of a body cut by the
  image border or hidden behind a neighbour, mostly out of any detector's reach.

multimask reports the label multimask itself: an oracle of the truth, shown for reference.

    python benchmarks/quality.py [--families groups,office] [--split tune|val|both] [--quick]
        [--seeds-tune 0-9] [--seeds-val 100-109] [--frames 3] [--jobs 2] [--json FILE]
        [--detectors fusion,ppm] [--config params.toml] [--no-real]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Iterable, Mapping, Sequence  # noqa: E402
from dataclasses import dataclass, field  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import cv2  # noqa: E402
import numpy as np  # noqa: E402

from peoplepose.assignment import match  # noqa: E402
from peoplepose.detectors import load_config, make_detector  # noqa: E402
from peoplepose.frame import Frame  # noqa: E402
from peoplepose.metrics.counts import Totals, score_frame  # noqa: E402
from peoplepose.metrics.truth import frame_truth  # noqa: E402
from peoplepose.synth import render_frames  # noqa: E402
from peoplepose.synth.families import FAMILIES, seeds_in  # noqa: E402
from peoplepose.synth.truth import GROUP, GROUP_SLOT, STANDING_VISIBLE  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "uc3m"
DETECTORS = ("multimask", "tabletop", "ppm", "hog", "face", "fusion")
SPLITS = {"tune": "0-9", "val": "100-109"}
QUICK_SEEDS = {"tune": "0-2", "val": "100-102"}
FRAMES, QUICK_FRAMES, FPS = 3, 2, 10.0
GATE_M = 0.5
IN_VIEW_FRACTION = 0.5  # half a body in view: its head or its torso, not an arm and a leg
Params = Mapping[str, Mapping[str, Any]]


@dataclass
class Tally:
    """One detector's scores over some frames: counts, and the issue's target measures."""

    totals: Totals = field(default_factory=Totals)
    standing_found: int = 0
    standing: int = 0
    group_found: int = 0
    group_people: int = 0
    group_in_view_found: int = 0
    group_in_view: int = 0
    merged_pairs: int = 0
    pairs: int = 0

    def merge(self, other: Tally) -> None:
        """Add another tally to this one."""
        self.totals.merge(other.totals)
        for name in (
            "standing_found",
            "standing",
            "group_found",
            "group_people",
            "group_in_view_found",
            "group_in_view",
        ):
            setattr(self, name, getattr(self, name) + getattr(other, name))
        self.merged_pairs += other.merged_pairs
        self.pairs += other.pairs

    def as_dict(self) -> dict[str, Any]:
        """The tally as JSON-ready numbers."""
        t = self.totals
        return {
            "tp": t.tp,
            "fp": t.fp,
            "fn": t.fn,
            "tn": t.tn,
            "frames": t.frames,
            "precision": t.precision,
            "recall": t.recall,
            "f1": t.f1,
            "standing_found": self.standing_found,
            "standing": self.standing,
            "group_found": self.group_found,
            "group_people": self.group_people,
            "group_in_view_found": self.group_in_view_found,
            "group_in_view": self.group_in_view,
            "merged_pairs": self.merged_pairs,
            "neighbour_pairs": self.pairs,
        }


def _neighbours(frame: Frame) -> list[tuple[int, int]]:
    """Index pairs (into the truth list) of group members with consecutive slots."""
    assert frame.ground_truth is not None
    slots = {}
    for k, person in enumerate(frame.ground_truth.poses):
        if GROUP in person.attributes:
            slots[(person.attributes[GROUP], int(person.attributes[GROUP_SLOT]))] = k
    return [(k, slots[(g, s + 1)]) for (g, s), k in slots.items() if (g, s + 1) in slots]


def _merged(truth: np.ndarray, found: set[int], detections: np.ndarray, i: int, j: int) -> bool:
    """Whether neighbours i and j are reported as one detection (see the module doc)."""
    if (i in found and j in found) or not len(detections):
        return False
    near_i = np.linalg.norm(detections - truth[i], axis=1)
    near_j = np.linalg.norm(detections - truth[j], axis=1)
    close = np.flatnonzero((near_i <= GATE_M) | (near_j <= GATE_M))
    if len(close) != 1:
        return False
    k = int(close[0])
    to_middle = float(np.linalg.norm(detections[k] - (truth[i] + truth[j]) / 2))
    return to_middle < min(float(near_i[k]), float(near_j[k]))


def score_one(tally: Tally, frame: Frame, detections: np.ndarray) -> None:
    """Add one frame's scores of one detector's detections (N, 3) to ``tally``."""
    truth = frame_truth(frame)
    if truth is None:
        tally.totals.add(None)
        return
    tally.totals.add(score_frame(truth.positions, detections, GATE_M))
    if frame.ground_truth is None:
        return
    found = {int(p[0]) for p in match(truth.positions, detections, GATE_M).pairs}
    for k, person in enumerate(frame.ground_truth.poses):
        if person.attributes.get(STANDING_VISIBLE) == "1":
            tally.standing += 1
            tally.standing_found += k in found
        if GROUP in person.attributes:
            tally.group_people += 1
            tally.group_found += k in found
            if float(person.attributes.get("visible_fraction", "1")) >= IN_VIEW_FRACTION:
                tally.group_in_view += 1
                tally.group_in_view_found += k in found
    for i, j in _neighbours(frame):
        tally.pairs += 1
        tally.merged_pairs += _merged(truth.positions, found, detections, i, j)


def score_frames(
    frames: Iterable[Frame], names: Sequence[str], stills: bool, params: Params | None = None
) -> dict[str, Tally]:
    """Tallies of each detector over frames run in order (one shared cache per frame);
    ``stills`` resets the stateful detectors before every frame, else once at the start;
    ``params`` maps a detector to its parameter overrides (as ``run --config``)."""
    chosen = params or {}
    detectors = {name: make_detector(name, **chosen.get(name, {})) for name in names}
    tallies = {name: Tally() for name in names}
    for index, frame in enumerate(frames):
        for name, detector in detectors.items():
            reset = getattr(detector, "reset", None)
            if reset is not None and (stills or index == 0):
                reset()
            found = detector.detect(frame)
            if found.available:
                score_one(tallies[name], frame, found.positions().reshape(-1, 3))
    return tallies


def family_tallies(
    family: str,
    seed: int,
    frames: int,
    names: Sequence[str],
    params: Params | None = None,
    fps: float = FPS,
) -> dict[str, Tally]:
    """Render one family recording (640x480) and score every detector on it."""
    rendered = (f.to_frame() for f in render_frames(family, frames, seed, fps))
    return score_frames(rendered, names, stills=False, params=params)


def _timed_unit(
    family: str, seed: int, frames: int, names: Sequence[str], params: Params | None
) -> tuple[dict[str, Tally], float]:
    """``family_tallies`` and the CPU seconds it took in its process."""
    cpu = time.process_time()
    tallies = family_tallies(family, seed, frames, names, params)
    return tallies, time.process_time() - cpu


def real_tallies(
    folder: str, names: Sequence[str], params: Params | None = None
) -> dict[str, Tally] | None:
    """Tallies on one uc3m folder as stills, None when ../shared/data is missing."""
    if not (DATA / folder).is_dir():
        return None
    from peoplepose.io.importers.uc3m import read_frames, to_frame

    frames = [to_frame(f, index=i) for i, f in enumerate(read_frames(DATA / folder))]
    return score_frames(frames, names, stills=True, params=params)


def evaluate(
    families: Sequence[str],
    seeds: Sequence[int],
    frames: int,
    names: Sequence[str] = DETECTORS,
    jobs: int = 1,
    params: Params | None = None,
) -> tuple[dict[str, dict[str, Tally]], float]:
    """Tallies per family (and 'all families') and detector over the seeds, and the CPU
    seconds the recordings took (rendering and detection, summed over the processes)."""
    units = [(family, seed) for family in families for seed in seeds]
    if jobs > 1:
        from joblib import Parallel, delayed

        results = Parallel(n_jobs=jobs)(
            delayed(_timed_unit)(family, seed, frames, names, params) for family, seed in units
        )
    else:
        results = [_timed_unit(family, seed, frames, names, params) for family, seed in units]
    out: dict[str, dict[str, Tally]] = {f: {n: Tally() for n in names} for f in families}
    out["all families"] = {n: Tally() for n in names}
    for (family, _), (tallies, _) in zip(units, results, strict=True):
        for name, tally in tallies.items():
            out[family][name].merge(tally)
            out["all families"][name].merge(tally)
    return out, float(sum(cpu for _, cpu in results))


def _ratio(numerator: int, denominator: int) -> str:
    return "-" if denominator == 0 else f"{numerator / denominator:.2f} ({numerator}/{denominator})"


def _f1_cell(t: Totals) -> str:
    if t.f1 is None:
        return "-"
    return f"{t.f1:.2f} ({t.precision or 0:.2f}/{t.recall or 0:.2f})"


def quality_table(title: str, rows: dict[str, dict[str, Tally]], names: Sequence[str]) -> str:
    """Markdown: F1 (precision/recall) per row and detector, then the target measures."""
    heads = [f"{n}*" if n == "multimask" else n for n in names]
    lines = [f"### {title}: F1 (precision/recall)", ""]
    lines += ["| set | people | " + " | ".join(heads) + " |", "|---" * (len(names) + 2) + "|"]
    for label, tallies in rows.items():
        people = max(t.totals.tp + t.totals.fn for t in tallies.values())
        cells = [_f1_cell(tallies[n].totals) for n in names]
        lines.append(f"| {label} | {people} | " + " | ".join(cells) + " |")
    standing = {k: v for k, v in rows.items() if any(t.standing for t in v.values())}
    if standing:
        lines += ["", f"### {title}: standing people in full view 1-5 m away, found", ""]
        lines += ["| set | " + " | ".join(heads) + " |", "|---" * (len(names) + 1) + "|"]
    for label, tallies in standing.items():
        cells = [_ratio(tallies[n].standing_found, tallies[n].standing) for n in names]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    groups = {k: v for k, v in rows.items() if any(t.group_people for t in v.values())}
    if groups:
        lines += [
            "",
            f"### {title}: people walking abreast found, and of those at least half in"
            " view; neighbour pairs as one",
            "",
        ]
        lines += ["| set | " + " | ".join(heads) + " |", "|---" * (len(names) + 1) + "|"]
        for label, tallies in groups.items():
            cells = [
                f"{_ratio(tallies[n].group_found, tallies[n].group_people)}"
                f", in view {_ratio(tallies[n].group_in_view_found, tallies[n].group_in_view)};"
                f" {tallies[n].merged_pairs}/{tallies[n].pairs}"
                for n in names
            ]
            lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    """Print the quality tables (and write them as JSON with ``--json``)."""
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--families", default=",".join(FAMILIES), help="comma-separated")
    parser.add_argument("--split", choices=("tune", "val", "both"), default="both")
    parser.add_argument("--seeds-tune", default=None, help=f"default {SPLITS['tune']}")
    parser.add_argument("--seeds-val", default=None, help=f"default {SPLITS['val']}")
    parser.add_argument(
        "--frames", type=int, default=None, help=f"per recording (default {FRAMES})"
    )
    parser.add_argument("--detectors", default=",".join(DETECTORS))
    parser.add_argument("--quick", action="store_true", help="3 seeds a split, 2 frames each")
    parser.add_argument("--no-real", action="store_true", help="skip the uc3m dev frames")
    parser.add_argument(
        "--jobs", type=int, default=os.cpu_count() or 1, help="processes (default: every core)"
    )
    parser.add_argument("--json", type=Path, default=None, metavar="FILE")
    parser.add_argument("--config", type=Path, default=None, help="detector parameters (TOML)")
    args = parser.parse_args(argv)
    cv2.setNumThreads(1)
    families = [f for f in args.families.split(",") if f]
    unknown = [f for f in families if f not in FAMILIES]
    if unknown:
        print(f"ERROR: unknown families {unknown}; valid: {', '.join(FAMILIES)}", file=sys.stderr)
        return 2
    names = [n for n in args.detectors.split(",") if n]
    params = None if args.config is None else load_config(args.config)
    defaults = QUICK_SEEDS if args.quick else SPLITS
    seeds = {"tune": args.seeds_tune or defaults["tune"], "val": args.seeds_val or defaults["val"]}
    frames = args.frames or (QUICK_FRAMES if args.quick else FRAMES)
    splits = ("tune", "val") if args.split == "both" else (args.split,)
    start, cpu, cpu_units = time.perf_counter(), time.process_time(), 0.0
    report: dict[str, Any] = {"gate_m": GATE_M, "frames": frames, "fps": FPS, "splits": {}}
    report["config"] = None if args.config is None else str(args.config)
    for split in splits:
        chosen = seeds_in(seeds[split])
        rows, unit_cpu = evaluate(families, chosen, frames, names, args.jobs, params)
        cpu_units += unit_cpu
        title = f"{split} seeds {seeds[split]}, {frames} frames each"
        print(quality_table(title, rows, names))
        report["splits"][split] = {
            "seeds": chosen,
            "rows": {k: {n: t.as_dict() for n, t in v.items()} for k, v in rows.items()},
        }
    if not args.no_real:
        real = {f"uc3m/{f}": real_tallies(f, names, params) for f in ("depth", "height")}
        if any(v is None for v in real.values()):
            print(f"(real dev frames skipped: {DATA} is missing)\n")
        else:
            rows = {k: v for k, v in real.items() if v is not None}
            print(quality_table("real dev frames (stills)", rows, names))
            report["real"] = {k: {n: t.as_dict() for n, t in v.items()} for k, v in rows.items()}
    seconds = time.perf_counter() - start
    # this process's CPU, plus the workers' when the recordings ran in other processes
    cpu_seconds = time.process_time() - cpu + (cpu_units if args.jobs > 1 else 0.0)
    report |= {"seconds": seconds, "cpu_seconds": cpu_seconds, "jobs": args.jobs}
    print(
        f"multimask* is an oracle (it reports the labels). {seconds:.0f} s wall,"
        f" {cpu_seconds:.0f} s CPU ({args.jobs} job(s))."
    )
    if args.json is not None:
        tmp = args.json.with_suffix(args.json.suffix + ".tmp")
        tmp.write_text(json.dumps(report, indent=1))
        tmp.replace(args.json)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
