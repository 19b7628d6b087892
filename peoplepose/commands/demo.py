"""``peoplepose demo``: synthetic recordings -> run -> report, with no input needed."""

from __future__ import annotations

from pathlib import Path

from peoplepose.errors import write_failed
from peoplepose.jobs.runner import RunResult, run
from peoplepose.pipeline.settings import RunSettings

DEMO_SCENES = (
    ("lab", 60),
    ("living_room", 50),
    ("crowd", 40),
    ("low_robot", 40),
    ("partial", 30),
    ("empty", 30),
)


def synthesise_inputs(folder: Path, seed: int = 0) -> list[Path]:
    """The demo's recordings (made once; reused when they are already there); raises
    OutputError when ``folder`` or a recording cannot be written."""
    from peoplepose.synth import write_recording

    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise write_failed(folder, err, "cannot create the folder") from err
    paths = []
    for index, (scene, frames) in enumerate(DEMO_SCENES):
        path = folder / f"{scene}.mcap"
        if not path.exists():
            write_recording(path, scene=scene, frames=frames, seed=seed + index)
        paths.append(path)
    return paths


def demo(out_dir: Path, jobs: int | None = None, quiet: bool = False) -> RunResult:
    """Synthesise the example recordings into ``out_dir/inputs`` and run every detector into
    ``out_dir/run``; raises OutputError when ``out_dir`` cannot be written."""
    inputs = synthesise_inputs(out_dir / "inputs")
    return run(inputs, out_dir / "run", RunSettings(), jobs=jobs, quiet=quiet)
