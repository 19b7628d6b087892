"""``peoplepose run``: many recordings in parallel, resumable, failures isolated."""

from __future__ import annotations

import logging
import shutil
from collections.abc import Collection, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import pyarrow as pa
from joblib import Parallel, delayed

from peoplepose.errors import OutputError, describe_failure, write_failed
from peoplepose.jobs.backends import default_jobs, parallel_backend, results_as
from peoplepose.jobs.manifest import Manifest
from peoplepose.jobs.plan import SLICE_FRAMES, RecordingPlan, Unit, plan_run
from peoplepose.jobs.progress import ProgressBar, ProgressWatcher
from peoplepose.jobs.schedule import RETRIES, UnitOutcome, Work, progress_path, run_unit, schedule
from peoplepose.metrics.agreement import agreement_table, confirmations, people_stats
from peoplepose.metrics.review import write_reviews
from peoplepose.metrics.tables import read_frames, read_tables, summarize, write_table
from peoplepose.metrics.track_scores import tracked_recordings, tracking_scores
from peoplepose.pipeline.assemble import TABLE_KINDS, RecordingOutputs, assemble
from peoplepose.pipeline.detect import SlicePart
from peoplepose.pipeline.settings import RunSettings

log = logging.getLogger(__name__)
PARTS = ".parts"


@dataclass
class RunResult:
    """The outcome of a run: the summary table, the failures, where the report is."""

    out_dir: Path
    summary: pa.Table
    failures: dict[str, str] = field(default_factory=dict)
    report: Path | None = None
    outputs: dict[str, RecordingOutputs] = field(default_factory=dict)
    agreement: pa.Table | None = None


def assemble_unit(
    plan: RecordingPlan, parts: list[SlicePart], out_dir: Path
) -> tuple[str, RecordingOutputs | None, str | None]:
    """Assemble one recording's outputs in a worker."""
    try:
        return plan.stem, assemble(plan.stem, parts, out_dir), None
    except Exception as err:
        return plan.stem, None, describe_failure(err, plan.path)


def check_outputs(paths: Sequence[Path], plans: Iterable[RecordingPlan], out_dir: Path) -> None:
    """Refuse a run whose outputs would overwrite one of its inputs."""
    inputs = {path.resolve() for path in paths}
    for plan in plans:
        candidates = [out_dir / f"{plan.stem}.mcap"]
        candidates += [out_dir / kind / f"{plan.stem}.parquet" for kind in TABLE_KINDS]
        for candidate in candidates:
            if candidate.resolve() in inputs:
                msg = "output would overwrite the input; choose another --out"
                raise OutputError(candidate, msg)
    for path in inputs:
        if path.is_dir() and (out_dir.resolve() == path or path in out_dir.resolve().parents):
            raise OutputError(out_dir, f"--out lies inside the input bag folder {path}")


def remove_stale_temporaries(out_dir: Path) -> None:
    """Drop the temporary files a killed run left behind (``.<name>.<random>.tmp``)."""
    folders = [out_dir, out_dir / "review", *(out_dir / kind for kind in TABLE_KINDS)]
    stale = [p for folder in folders for p in folder.glob(".*.tmp")]
    stale += (out_dir / PARTS).rglob(".*.tmp")
    for path in stale:
        path.unlink(missing_ok=True)


def pending_units(
    plans: Sequence[RecordingPlan], manifest: Manifest, out_dir: Path, failures: dict[str, str]
) -> list[Unit]:
    """The units still to do; failed plans go to ``failures`` and the manifest."""
    todo: list[Unit] = []
    for plan in plans:
        entry = manifest.entry(plan.stem, plan.fingerprint, plan.path)
        if plan.error is not None:
            failures[plan.stem] = plan.error
            entry["status"], entry["error"] = "failed", plan.error
            continue
        keys = [unit.key for unit in plan.units]
        outputs = entry.get("outputs", [])
        ok = entry["status"] == "ok" and entry.get("plan") == keys
        tables = [out_dir / kind / f"{plan.stem}.parquet" for kind in TABLE_KINDS]
        if ok and all(p.exists() for p in [*(out_dir / p for p in outputs), *tables]):
            continue
        entry["plan"], entry["status"], entry["error"] = keys, "pending", None
        done = {k: v for k, v in entry["units"].items() if k in keys}
        entry["units"] = done
        todo += [
            u
            for u in plan.units
            if u.key not in done or not SlicePart.from_record(done[u.key]).complete()
        ]
    return todo


def run(
    paths: Sequence[Path],
    out_dir: Path,
    settings: RunSettings | None = None,
    jobs: int | None = None,
    backend: str = "loky",
    scheduler: str | None = None,
    quiet: bool = False,
    slice_frames: int = SLICE_FRAMES,
    report: bool = True,
    retries: int = RETRIES,
    work: Work = run_unit,
) -> RunResult:
    """Process every recording into ``out_dir``; skip what a previous run already did.

    Recordings longer than ``slice_frames`` are cut into time slices that run in parallel;
    the outputs depend on ``slice_frames``, never on ``jobs`` or ``backend``. A unit whose
    worker dies is retried ``retries`` times. ``work`` runs one unit in a worker. A recording
    that fails is reported in the result (``failures``), never raised; the run raises
    OutputError when ``out_dir`` cannot be written or would overwrite an input, and
    ParameterError for a bad backend or setting.
    """
    settings = settings or RunSettings()
    paths = [Path(p) for p in paths]
    out_dir = Path(out_dir)
    workers = jobs or default_jobs()
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise write_failed(out_dir, err, "cannot create the output folder") from err
    plans = plan_run(paths, settings, slice_frames)
    check_outputs(paths, plans, out_dir)
    remove_stale_temporaries(out_dir)
    manifest = Manifest.load(out_dir, settings.fingerprint())
    failures: dict[str, str] = {}
    todo = pending_units(plans, manifest, out_dir, failures)
    manifest.save()
    part_root = out_dir / PARTS
    fresh_frames: dict[str, pa.Table] = {}

    def record(unit: Unit, outcome: UnitOutcome) -> None:
        entry = manifest.recordings[unit.stem]
        if outcome.part is None:
            failures.setdefault(unit.stem, outcome.error or "unknown failure")
            entry["status"], entry["error"] = "failed", failures[unit.stem]
        else:
            entry["units"][unit.key] = outcome.part.to_record()
            if outcome.part.frames_table is not None:
                fresh_frames[unit.key] = outcome.part.frames_table
        manifest.save()
        watcher.finished(unit.key, unit.frames if outcome.part is None else outcome.part.frames)

    bar = ProgressBar(sum(unit.frames for unit in todo), quiet=quiet)
    files = {unit.key: progress_path(part_root / unit.stem, unit) for unit in todo}
    outputs: dict[str, RecordingOutputs] = {}
    with parallel_backend(backend, workers, scheduler) as n_jobs:
        with ProgressWatcher(bar, files) as watcher:
            schedule(todo, n_jobs, settings, part_root, record, work, retries)
        ready = [
            plan
            for plan in plans
            if plan.error is None
            and plan.stem not in failures
            and manifest.recordings[plan.stem]["status"] != "ok"
        ]
        outputs = assemble_all(ready, manifest, out_dir, n_jobs, failures)
    if part_root.is_dir() and not any(part_root.iterdir()):
        part_root.rmdir()
    result = finish(
        out_dir, plans, manifest, failures, report, settings.gate_m, fresh_frames, set(outputs)
    )
    result.outputs = outputs
    return result


def assemble_all(
    ready: Sequence[RecordingPlan],
    manifest: Manifest,
    out_dir: Path,
    n_jobs: int,
    failures: dict[str, str],
) -> dict[str, RecordingOutputs]:
    """Merge the parts of every finished recording into its outputs, in parallel; a recording
    that fails goes to ``failures`` and the manifest, and only the manifest's write raises
    (OutputError)."""
    outputs: dict[str, RecordingOutputs] = {}
    if not ready:
        return outputs
    tasks = [
        delayed(assemble_unit)(
            plan,
            [
                SlicePart.from_record(manifest.recordings[plan.stem]["units"][u.key])
                for u in plan.units
            ],
            out_dir,
        )
        for plan in ready
    ]
    parallel = Parallel(n_jobs=n_jobs, return_as=results_as())
    assembled = []
    for stem, produced, error in parallel(tasks):
        entry = manifest.recordings[stem]
        if produced is None:
            failures[stem] = error or "unknown failure"
            entry["status"], entry["error"] = "failed", failures[stem]
        else:
            outputs[stem] = produced
            entry["status"], entry["error"] = "ok", None
            entry["outputs"] = [
                str(p.relative_to(out_dir)) for p in (produced.mcap, *produced.tables.values())
            ]
            assembled.append(stem)
    manifest.save()
    for stem in assembled:
        shutil.rmtree(out_dir / PARTS / stem, ignore_errors=True)
    return outputs


def finish(
    out_dir: Path,
    plans: Sequence[RecordingPlan],
    manifest: Manifest,
    failures: dict[str, str],
    report: bool,
    gate_m: float,
    fresh_frames: Mapping[str, pa.Table] | None = None,
    assembled: Collection[str] = (),
) -> RunResult:
    """Write the summary, the agreement table (and the report) over every recording of the
    run, and the review table of each recording ``assembled`` in this run or lacking one.

    ``fresh_frames`` holds the frame rows of units done in this run, by unit key: a recording
    all of whose units are there is summarised from memory, the others from their tables.
    Raises OutputError when a table or the report cannot be written, and what ``read_table``
    raises for a table left by an earlier run.
    """
    fresh = fresh_frames or {}
    statuses: dict[str, tuple[str, str | None]] = {}
    frames_parts = []
    for plan in plans:
        if plan.stem in failures:
            statuses[plan.stem] = ("failed", failures[plan.stem])
            continue
        units = manifest.recordings[plan.stem]["units"]
        errors = sum(int(u.get("frame_errors", 0)) for u in units.values())
        statuses[plan.stem] = ("partial" if errors else "ok", None)
        keys = [unit.key for unit in plan.units]
        if all(key in fresh for key in keys):
            frames_parts += [read_frames(fresh[key]) for key in keys]
        else:
            frames_parts.append(read_frames([out_dir / "frames" / f"{plan.stem}.parquet"]))
    frames = pa.concat_tables(frames_parts) if frames_parts else read_frames([])
    ran = [plan.stem for plan in plans if plan.stem not in failures]
    detections = read_tables(out_dir, "detections", ran)
    tracked = tracked_recordings(detections)
    truth = read_tables(out_dir, "truth", sorted(tracked))
    tracking = tracking_scores(frames, detections, truth, gate_m)
    found = confirmations(detections, frames, gate_m)
    review = [
        s for s in ran if s in assembled or not (out_dir / "review" / f"{s}.parquet").exists()
    ]
    write_reviews(out_dir, review, frames, detections, found.confirmed)
    agreement = agreement_table(found)
    write_table(agreement, out_dir / "agreement.parquet")
    people = people_stats(detections, found)
    summary = summarize(frames, statuses, gate_m=gate_m, tracking=tracking, people=people)
    write_table(summary, out_dir / "summary.parquet")
    report_path = None
    if report:
        from peoplepose.metrics.report import write_report

        report_path = write_report(out_dir)
    return RunResult(out_dir, summary, failures, report_path, agreement=agreement)
