"""Command line: a thin argparse front over the package's functions."""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from peoplepose.assignment import DEFAULT_GATE_M
from peoplepose.errors import PeopleposeError

if TYPE_CHECKING:
    from peoplepose.jobs.runner import RunResult
    from peoplepose.pipeline.settings import RunSettings

Handler = Callable[[argparse.Namespace], int]


def _topic_flags(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("stream selection (overrides discovery)")
    group.add_argument("--rgb-topic", metavar="T")
    group.add_argument("--depth-topic", metavar="T")
    group.add_argument("--info-topic", metavar="T")
    group.add_argument("--labels-topic", metavar="T")


def _positive_int(text: str) -> int:
    """An argparse type: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}")
    return value


def _detector_names(text: str) -> tuple[str, ...]:
    """An argparse type: a comma-separated list of registered detector names."""
    from peoplepose.detectors import available_detectors

    names = tuple(n.strip() for n in text.split(",") if n.strip())
    unknown = [n for n in names if n not in available_detectors()]
    if unknown or not names:
        bad = (unknown or [text])[0]
        msg = f"unknown detector {bad!r}; valid: {', '.join(available_detectors())}"
        raise argparse.ArgumentTypeError(msg)
    return names


def _job_flags(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("parallel work")
    group.add_argument(
        "--jobs", type=_positive_int, default=None, help="parallel workers, >= 1 (default: cores)"
    )
    group.add_argument("--backend", default="loky", choices=("loky", "dask", "ray", "sequential"))
    group.add_argument("--scheduler", metavar="ADDR", help="dask/ray cluster, tcp://HOST:PORT")
    group.add_argument("--quiet", action="store_true", help="no progress bar")
    group.add_argument(
        "--slice-frames",
        type=_positive_int,
        default=500,
        metavar="N",
        help="cut recordings into time slices of about N >= 1 frames (default: 500)",
    )


def _overrides(args: argparse.Namespace) -> dict[str, str | None]:
    return {
        "rgb_topic": args.rgb_topic,
        "depth_topic": args.depth_topic,
        "info_topic": args.info_topic,
        "labels_topic": args.labels_topic,
    }


def cmd_info(args: argparse.Namespace) -> int:
    """Print the streams of a recording; raises what ``describe`` raises (FileNotFoundError,
    RecordingError, StreamError)."""
    from peoplepose.commands.info import describe

    print(describe(args.recording, **_overrides(args)))
    return 0


def cmd_import(args: argparse.Namespace) -> int:
    """Import a folder of frames into an MCAP recording; raises RecordingError for a frame or
    file that cannot be read, ParameterError for a bad ``--fps`` or CameraInfo, OutputError
    when OUT cannot be written."""
    from peoplepose.io.importers import import_uc3m

    out = import_uc3m(args.src_dir, args.out, fps=args.fps, camera_info=args.camera_info)
    print(f"wrote {out}")
    return 0


def cmd_synth(args: argparse.Namespace) -> int:
    """Write a synthetic recording, or list the scene presets and families; returns 2 without
    OUT, raises ParameterError for an unknown scene or a bad frame count, seed or fps, and
    OutputError when OUT cannot be written."""
    from peoplepose.synth import FAMILIES, SCENES, write_recording

    if args.list:
        width = max(len(name) for name in [*SCENES, *FAMILIES])
        for kind, scenes in (("presets", SCENES), ("families (drawn per seed)", FAMILIES)):
            print(f"{kind}:")
            for name, scene in scenes.items():
                print(f"  {name:<{width}}  {scene.description}")
        return 0
    if args.out is None:
        print("ERROR: synth needs OUT.mcap (or --list)", file=sys.stderr)
        return 2
    out = write_recording(
        args.out, scene=args.scene, frames=args.frames, seed=args.seed, fps=args.fps, tf=args.tf
    )
    print(f"wrote {out}")
    return 0


def cmd_detectors(args: argparse.Namespace) -> int:
    """List the detectors with their streams and parameters."""
    from peoplepose.detectors import describe_detectors

    print(describe_detectors())
    return 0


def _settings(args: argparse.Namespace) -> RunSettings:
    from peoplepose.detectors import load_config
    from peoplepose.pipeline.settings import RunSettings

    params = load_config(args.config) if args.config else {}
    return RunSettings(
        detectors=args.detectors,
        params=params,
        gate_m=args.gate_m,
        scene=args.scene,
        **_overrides(args),
    )


def _print_run(result: RunResult) -> int:
    from peoplepose.metrics.report import format_summary

    print(format_summary(result.summary, result.agreement))
    if result.report is not None:
        print(f"report: {result.report}")
    if result.failures:
        print(f"{len(result.failures)} recording(s) failed:", file=sys.stderr)
        for stem, error in sorted(result.failures.items()):
            print(f"  {stem}: {error}", file=sys.stderr)
        return 1
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    """Run the detectors over recordings and write MCAP, tables and a report; returns 1 when
    a recording failed (each is reported), raises FileNotFoundError for a missing
    ``--config``, ParameterError for a bad config file or setting, and OutputError when
    ``--out`` cannot be written or would overwrite an input."""
    from peoplepose.jobs.runner import run

    result = run(
        args.recordings,
        args.out,
        _settings(args),
        jobs=args.jobs,
        backend=args.backend,
        scheduler=args.scheduler,
        quiet=args.quiet,
        slice_frames=args.slice_frames,
    )
    return _print_run(result)


def cmd_demo(args: argparse.Namespace) -> int:
    """Synthesise example recordings, run every detector on them, print the summary; raises
    OutputError when ``--out`` cannot be written."""
    from peoplepose.commands.demo import demo

    return _print_run(demo(args.out, jobs=args.jobs, quiet=args.quiet))


def cmd_verify(args: argparse.Namespace) -> int:
    """Check that a run output holds every input message unchanged; returns 1 when it does
    not, raises what ``open_recording`` raises for INPUT and RecordingError when OUTPUT
    cannot be read."""
    from peoplepose.commands.verify import verify

    problems = verify(args.input, args.output)
    for problem in problems:
        print(problem)
    print(f"{args.output}: {'OK' if not problems else f'{len(problems)} problem(s)'}")
    return 1 if problems else 0


def cmd_fit_fusion(args: argparse.Namespace) -> int:
    """Estimate the fusion reliabilities from a labelled run and write them as TOML; raises
    FileNotFoundError without a summary table, RecordingError when it has no scored rows,
    OutputError when ``--out`` cannot be written."""
    from peoplepose.commands.fit_fusion import fit_fusion

    print(f"wrote {fit_fusion(args.run_dir, args.out)}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every sub-command."""
    parser = argparse.ArgumentParser(prog="peoplepose", description=__doc__)
    parser.add_argument("-v", "--verbose", action="store_true", help="log debug messages")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    info = sub.add_parser("info", help="streams found, roles, counts, duration")
    info.add_argument("recording", type=Path, metavar="REC")
    _topic_flags(info)
    info.set_defaults(handler=cmd_info)

    imp = sub.add_parser("import", help="import a folder of frames as an MCAP recording")
    imp_sub = imp.add_subparsers(dest="format", required=True, metavar="FORMAT")
    uc3m = imp_sub.add_parser(
        "uc3m", help="<name>_rgb.png, _depth.png + _depth_params.yaml, _user_mask.png"
    )
    uc3m.add_argument("src_dir", type=Path, metavar="SRC_DIR")
    uc3m.add_argument("out", type=Path, metavar="OUT.mcap")
    uc3m.add_argument("--fps", type=float, default=5.0, help="frame rate of the stamps")
    uc3m.add_argument("--camera-info", type=Path, metavar="FILE", help="CameraInfo YAML")
    uc3m.set_defaults(handler=cmd_import)

    synth = sub.add_parser("synth", help="write a synthetic RGB-D recording with ground truth")
    synth.add_argument("out", type=Path, nargs="?", metavar="OUT.mcap")
    synth.add_argument("--scene", default="lab", help="scene preset or family (see --list)")
    synth.add_argument("--frames", type=int, default=60)
    synth.add_argument("--seed", type=int, default=0)
    synth.add_argument("--fps", type=float, default=30.0)
    synth.add_argument(
        "--tf", action="store_true", help="add the camera's pose to base_footprint on /tf_static"
    )
    synth.add_argument("--list", action="store_true", help="list the scene presets and families")
    synth.set_defaults(handler=cmd_synth)

    run = sub.add_parser("run", help="detect people in recordings; MCAP, tables and report")
    run.add_argument("recordings", type=Path, nargs="+", metavar="REC")
    run.add_argument("--out", type=Path, required=True, metavar="DIR")
    run.add_argument(
        "--detectors",
        type=_detector_names,
        metavar="LIST",
        help="comma-separated detector names (default: all the streams allow)",
    )
    run.add_argument("--config", type=Path, metavar="params.toml", help="detector parameters")
    run.add_argument(
        "--gate-m", type=float, default=DEFAULT_GATE_M, help="scoring gate in metres (inf: none)"
    )
    run.add_argument(
        "--no-scene",
        dest="scene",
        action="store_false",
        help="leave out the /people/<method>/scene channels (3-D people for Foxglove)",
    )
    _job_flags(run)
    _topic_flags(run)
    run.set_defaults(handler=cmd_run)

    demo = sub.add_parser("demo", help="synthetic recordings -> run -> report; needs no input")
    demo.add_argument("--out", type=Path, default=Path("demo_out"), metavar="DIR")
    demo.add_argument(
        "--jobs", type=_positive_int, default=None, help="parallel workers, >= 1 (default: cores)"
    )
    demo.add_argument("--quiet", action="store_true", help="no progress bar")
    demo.set_defaults(handler=cmd_demo)

    check = sub.add_parser("verify", help="check that OUT holds every message of IN unchanged")
    check.add_argument("input", type=Path, metavar="IN")
    check.add_argument("output", type=Path, metavar="OUT.mcap")
    check.set_defaults(handler=cmd_verify)

    fit = sub.add_parser("fit-fusion", help="fusion reliabilities from a labelled run -> TOML")
    fit.add_argument("run_dir", type=Path, metavar="DIR")
    fit.add_argument("--out", type=Path, default=Path("params.toml"), metavar="params.toml")
    fit.set_defaults(handler=cmd_fit_fusion)

    detectors = sub.add_parser("detectors", help="each detector, its streams and parameters")
    detectors.set_defaults(handler=cmd_detectors)

    report = sub.add_parser("report", help="rebuild DIR/report.md and figures from the tables")
    report.add_argument("out_dir", type=Path, metavar="DIR")
    report.set_defaults(handler=cmd_report)
    return parser


def cmd_report(args: argparse.Namespace) -> int:
    """Rebuild the report of a run directory from its tables; raises what ``write_report``
    raises (FileNotFoundError, TableError, OutputError)."""
    from peoplepose.metrics.report import write_report

    print(f"report: {write_report(args.out_dir)}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``peoplepose`` console script: returns the exit status.

    0 on success; 1 on the package's errors and missing files, each printed as one
    ``ERROR:`` line, or when a command finds problems; 2 on a usage error (argparse raises
    SystemExit(2)); 130 on Ctrl-C. Any other exception is a bug and surfaces with its
    traceback.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(
        level=logging.DEBUG if args.verbose else logging.WARNING,
        format="%(levelname)s: %(message)s",
    )
    handler: Handler = args.handler
    try:
        return handler(args)
    except PeopleposeError as err:
        print(f"ERROR: {err}", file=sys.stderr)
        return 1
    except FileNotFoundError as err:
        print(f"ERROR: {err.filename}: no such file or directory", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
