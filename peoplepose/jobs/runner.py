"""``peoplepose run``: many recordings in parallel, resumable, failures isolated."""

from __future__ import annotations

import logging
import shutil
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import pyarrow as pa
from joblib import Parallel, delayed

from peoplepose.errors import OutputError, describe_failure
from peoplepose.jobs.backends import default_jobs, parallel_backend
from peoplepose.jobs.manifest import Manifest
from peoplepose.jobs.plan import RecordingPlan, Unit, plan_run
from peoplepose.jobs.progress import ProgressBar
from peoplepose.metrics.tables import read_tables, summarize, write_table
from peoplepose.metrics.track_scores import tracking_scores
from peoplepose.pipeline.assemble import RecordingOutputs, assemble
from peoplepose.pipeline.detect import SlicePart, detect_slice
from peoplepose.pipeline.settings import RunSettings

log = logging.getLogger(__name__)
PARTS = ".parts"


@dataclass(frozen=True)
class UnitOutcome:
    """What a worker returns for one unit: its part, or the error that stopped it."""

    key: str
    part: SlicePart | None
    error: str | None


@dataclass
class RunResult:
    """The outcome of a run: the summary table, the failures, where the report is."""

    out_dir: Path
    summary: pa.Table
    failures: dict[str, str] = field(default_factory=dict)
    report: Path | None = None
    outputs: dict[str, RecordingOutputs] = field(default_factory=dict)


def run_unit(unit: Unit, settings: RunSettings, part_dir: Path) -> UnitOutcome:
    """Detect one unit in a worker; errors come back as text, never as a crash of the run."""
    try:
        part_dir.mkdir(parents=True, exist_ok=True)
        part = detect_slice(unit.path, unit.stem, settings, part_dir, unit.start_ns, unit.end_ns)
    except Exception as err:
        return UnitOutcome(unit.key, None, describe_failure(err, unit.path))
    return UnitOutcome(unit.key, part, None)


def assemble_unit(plan: RecordingPlan, settings: RunSettings, parts: list[SlicePart],
                  out_dir: Path) -> tuple[str, RecordingOutputs | None, str | None]:
    """Assemble one recording's outputs in a worker."""
    try:
        return plan.stem, assemble(plan.path, plan.stem, settings, parts, out_dir), None
    except Exception as err:
        return plan.stem, None, describe_failure(err, plan.path)


def check_outputs(paths: Sequence[Path], plans: Iterable[RecordingPlan], out_dir: Path) -> None:
    """Refuse a run whose outputs would overwrite one of its inputs."""
    inputs = {path.resolve() for path in paths}
    for plan in plans:
        candidates = [out_dir / f"{plan.stem}.mcap",
                      out_dir / "detections" / f"{plan.stem}.parquet",
                      out_dir / "frames" / f"{plan.stem}.parquet"]
        for candidate in candidates:
            if candidate.resolve() in inputs:
                msg = f"{candidate}: output would overwrite the input; choose another --out"
                raise OutputError(msg)
    for path in inputs:
        if path.is_dir() and (out_dir.resolve() == path or path in out_dir.resolve().parents):
            msg = f"{out_dir}: --out lies inside the input bag folder {path}"
            raise OutputError(msg)


def run(paths: Sequence[Path], out_dir: Path, settings: RunSettings | None = None,
        jobs: int | None = None, backend: str = "loky", scheduler: str | None = None,
        quiet: bool = False, slice_frames: int = 500, report: bool = True) -> RunResult:
    """Process every recording into ``out_dir``; skip what a previous run already did."""
    settings = settings or RunSettings()
    paths = [Path(p) for p in paths]
    workers = jobs or default_jobs()
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise OutputError(f"{out_dir}: cannot create the output folder: {err.strerror}") from err
    plans = plan_run(paths, settings, workers, slice_frames)
    check_outputs(paths, plans, out_dir)
    manifest = Manifest.load(out_dir, settings.fingerprint())
    part_root = out_dir / PARTS
    failures: dict[str, str] = {}
    todo: list[Unit] = []
    for plan in plans:
        if plan.error is not None:
            failures[plan.stem] = plan.error
            continue
        entry = manifest.entry(plan.stem, plan.fingerprint, plan.path)
        if entry["status"] == "ok" and all((out_dir / p).exists()
                                           for p in entry.get("outputs", [])):
            continue
        entry["status"] = "pending"
        done = entry["units"]
        todo += [u for u in plan.units
                 if u.key not in done or not SlicePart.from_record(done[u.key]).complete()]
    manifest.save()

    total = sum(unit.frames for unit in todo)
    bar = ProgressBar(total, quiet=quiet)
    with parallel_backend(backend, workers, scheduler) as n_jobs:
        parallel = Parallel(n_jobs=n_jobs, return_as="generator_unordered")
        by_key = {unit.key: unit for unit in todo}
        for outcome in parallel(delayed(run_unit)(unit, settings, part_root / unit.stem)
                                for unit in todo):
            unit = by_key[outcome.key]
            entry = manifest.recordings[unit.stem]
            if outcome.part is None:
                failures[unit.stem] = outcome.error or "unknown failure"
                entry["status"], entry["error"] = "failed", failures[unit.stem]
            else:
                entry["units"][unit.key] = outcome.part.to_record()
            manifest.save()
            bar.update(unit.frames)
        bar.close()

        ready = [plan for plan in plans if plan.error is None and plan.stem not in failures
                 and manifest.recordings[plan.stem]["status"] != "ok"]
        jobs_args = [(plan, [SlicePart.from_record(manifest.recordings[plan.stem]["units"][u.key])
                             for u in plan.units]) for plan in ready]
        outputs: dict[str, RecordingOutputs] = {}
        for stem, produced, error in parallel(delayed(assemble_unit)(plan, settings, parts,
                                                                     out_dir)
                                              for plan, parts in jobs_args):
            entry = manifest.recordings[stem]
            if produced is None:
                failures[stem] = error or "unknown failure"
                entry["status"], entry["error"] = "failed", failures[stem]
            else:
                outputs[stem] = produced
                entry["status"], entry["error"] = "ok", None
                entry["outputs"] = [str(p.relative_to(out_dir))
                                    for p in (produced.mcap, *produced.tables.values())]
                shutil.rmtree(part_root / stem, ignore_errors=True)
            manifest.save()

    result = finish(out_dir, plans, manifest, failures, report, settings.gate_m)
    result.outputs = outputs
    return result


def finish(out_dir: Path, plans: Sequence[RecordingPlan], manifest: Manifest,
           failures: dict[str, str], report: bool, gate_m: float) -> RunResult:
    """Write the summary (and the report) over every recording of the run."""
    statuses: dict[str, tuple[str, str | None]] = {}
    frames_tables = []
    for plan in plans:
        if plan.stem in failures:
            statuses[plan.stem] = ("failed", failures[plan.stem])
            continue
        errors = sum(int(u.get("frame_errors", 0))
                     for u in manifest.recordings[plan.stem]["units"].values())
        statuses[plan.stem] = ("partial" if errors else "ok", None)
        frames_tables.append(out_dir / "frames" / f"{plan.stem}.parquet")
    stems = [p.stem for p in frames_tables]
    tracking = tracking_scores(read_tables(out_dir, "frames", stems),
                               read_tables(out_dir, "detections", stems),
                               read_tables(out_dir, "truth", stems), gate_m)
    summary = summarize(frames_tables, statuses, gate_m=gate_m, tracking=tracking)
    write_table(summary, out_dir / "summary.parquet")
    report_path = None
    if report:
        from peoplepose.metrics.report import write_report

        report_path = write_report(out_dir)
    return RunResult(out_dir, summary, failures, report_path)
