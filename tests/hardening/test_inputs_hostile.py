"""Hostile names, bad parameters, outputs over inputs, and broken recordings through ``run``."""

from __future__ import annotations

import random
import shutil
import sys
from collections.abc import Callable
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer
from run_helpers import cheap_run, snapshot

from peoplepose.cli import main
from peoplepose.errors import OutputError, RecordingError
from peoplepose.synth import write_recording

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fuzz"))
from fuzz_mutations import KINDS, mutate

HOSTILE = {
    "/camera/depth/image_raw": "../../../depth_escape",
    "/camera/rgb/image_raw": "/../../etc/rgb",
    "/people/ground_truth": "/people/../../ground_truth",
}


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 160x120, 3-frame synthetic recording."""
    return write_recording(
        tmp_path_factory.mktemp("rec") / "lab.mcap", frames=3, width=160, height=120
    )


def renamed(src: Path, out: Path, names: dict[str, str]) -> Path:
    """``src`` with its topics renamed by ``names`` (messages unchanged)."""
    with src.open("rb") as handle, out.open("wb") as sink:
        writer = Writer(sink, compression=CompressionType.ZSTD)
        writer.start(profile="ros2", library="test")
        ids: dict[str, int] = {}
        for schema, channel, message in make_reader(handle).iter_messages():
            assert schema is not None
            topic = names.get(channel.topic, channel.topic)
            if topic not in ids:
                sid = writer.register_schema(schema.name, schema.encoding, schema.data)
                ids[topic] = writer.register_channel(topic, "cdr", sid)
            writer.add_message(ids[topic], message.log_time, message.data, message.publish_time)
        writer.finish()
    return out


def test_hostile_topic_names_write_nothing_outside_out(
    recording: Path, tmp_path: Path, nothing_lost: Callable[[Path, Path], None]
) -> None:
    """Topics like ``../../x`` are read, copied and never become paths."""
    work = tmp_path / "work"
    work.mkdir()
    hostile = renamed(recording, work / "hostile.mcap", HOSTILE)
    before = snapshot(tmp_path)
    result = cheap_run([hostile], work / "out")
    assert result.failures == {}
    created = set(snapshot(tmp_path)) - set(before)
    assert created and all(name.startswith("work/out/") for name in created), sorted(created)
    nothing_lost(hostile, work / "out" / "hostile.mcap")
    with (work / "out" / "hostile.mcap").open("rb") as handle:
        topics = {c.topic for c in make_reader(handle).get_summary().channels.values()}
    assert set(HOSTILE.values()) <= topics and "/people/ppm" in topics


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (["--gate-m", "nan"], "gate_m must be > 0"),
        (["--gate-m", "-1"], "gate_m must be > 0"),
    ],
)
def test_bad_run_parameters_are_refused(
    recording: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], says: str
) -> None:
    """Exit 1 with ``ERROR:`` naming the parameter; nothing is written."""
    out = tmp_path / "out"
    code = main(
        ["run", str(recording), "--out", str(out), "--backend", "sequential", "--quiet", *args]
    )
    err = capsys.readouterr().err
    assert code == 1 and err.startswith("ERROR: ") and says in err, err
    assert not out.exists() or not any(out.iterdir())


@pytest.mark.parametrize(
    ("command", "args", "says"),
    [
        ("run", ["--jobs", "0"], "--jobs: must be an integer >= 1, got '0'"),
        ("run", ["--jobs", "-2"], "--jobs: must be an integer >= 1, got '-2'"),
        ("run", ["--jobs", "two"], "--jobs: must be an integer >= 1, got 'two'"),
        ("demo", ["--jobs", "0"], "--jobs: must be an integer >= 1, got '0'"),
        ("run", ["--slice-frames", "0"], "--slice-frames: must be an integer >= 1, got '0'"),
        ("run", ["--detectors", "nosuch"], "--detectors: unknown detector 'nosuch'; valid: face"),
        ("run", ["--detectors", "ppm,bogus"], "--detectors: unknown detector 'bogus'; valid: "),
        ("run", ["--detectors", ","], "--detectors: unknown detector ','"),
    ],
)
def test_bad_flags_are_usage_errors(
    recording: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    command: str,
    args: list[str],
    says: str,
) -> None:
    """A bad flag value exits 2 with argparse's message naming the flag; nothing is written."""
    out = tmp_path / "o"
    inputs = [str(recording)] if command == "run" else []
    with pytest.raises(SystemExit) as caught:
        main([command, *inputs, "--out", str(out), *args])
    assert caught.value.code == 2
    assert says in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.parametrize(
    ("toml", "says"),
    [
        ("[detectors.ppm]\nbogus_key = 1\n", "bogus_key"),
        ("[detectors.ppm]\nmin_range_m = -1.0\n", "min_range_m must be in [0, 50], but got -1.0"),
        (
            "[detectors.ppm]\nmin_range_m = 9.0\nmax_range_m = 3.0\n",
            "min_range_m (9.0) must not exceed max_range_m (3.0)",
        ),
        ("[detectors.ppm]\nfov_deg = nan\n", "fov_deg must be a number in [1, 180], but got NaN"),
        ("[detectors.face]\ncanny_low = 200.0\ncanny_high = 10.0\n", "canny_low (200.0) must not"),
        ("[detectors.nosuch]\nx = 1\n", "unknown detector 'nosuch'"),
        ('[detectors.ppm]\nstep_px = "2"\n', "step_px must be int"),
    ],
)
def test_bad_config_is_refused(
    recording: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], toml: str, says: str
) -> None:
    """A TOML config with an unknown key, a value out of range, NaN or min > max: exit 1."""
    config = tmp_path / "params.toml"
    config.write_text(toml)
    code = main(
        [
            "run",
            str(recording),
            "--out",
            str(tmp_path / "out"),
            "--config",
            str(config),
            "--backend",
            "sequential",
            "--quiet",
        ]
    )
    err = capsys.readouterr().err
    assert code == 1 and str(config) in err and says in err, err


def test_out_in_the_inputs_folder_is_refused_only_when_it_would_overwrite(
    recording: Path, tmp_path: Path, nothing_lost: Callable[[Path, Path], None]
) -> None:
    """``--out`` = the input's folder would overwrite lab.mcap: refused, input untouched."""
    folder = tmp_path / "in"
    folder.mkdir()
    source = Path(shutil.copy(recording, folder / "lab.mcap"))
    before = snapshot(folder)
    with pytest.raises(OutputError, match="would overwrite the input"):
        cheap_run([source], folder)
    assert snapshot(folder) == before
    other = Path(shutil.copy(recording, folder / "other.mcap"))
    with pytest.raises(OutputError, match="would overwrite the input"):
        cheap_run([source, other], tmp_path / "x" / ".." / "in")
    renamed_input = Path(shutil.copy(recording, folder / "input.mcap"))
    result = cheap_run([renamed_input], folder / "results")
    assert result.failures == {}
    nothing_lost(renamed_input, folder / "results" / "input.mcap")


def test_out_inside_a_ros2_bag_folder_is_refused(tmp_path: Path) -> None:
    """A bag folder as input and ``--out`` inside it: refused before anything is written."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fuzz"))
    from fuzz_seeds import write_bag

    bag = write_bag(tmp_path / "bag", "ros2-sqlite3")
    before = snapshot(bag)
    with pytest.raises(OutputError, match="inside the input bag folder"):
        cheap_run([bag], bag / "out")
    assert {k: v for k, v in snapshot(bag).items() if not k.startswith("out")} == before


@pytest.mark.parametrize("salt", range(6))
def test_broken_recordings_through_run(
    recording: Path, tmp_path: Path, salt: int, nothing_lost: Callable[[Path, Path], None]
) -> None:
    """A mutated recording beside a good one: the bad one fails alone, with its name."""
    rng = random.Random(salt)
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(mutate(recording.read_bytes(), rng, KINDS[salt % len(KINDS)]))
    good = Path(shutil.copy(recording, tmp_path / "good.mcap"))
    result = cheap_run([bad, good], tmp_path / "out")
    assert "good" not in result.failures
    nothing_lost(good, tmp_path / "out" / "good.mcap")
    if "bad" in result.failures:
        assert str(bad) in result.failures["bad"]
        assert not (tmp_path / "out" / "bad.mcap").exists()
    else:
        try:
            nothing_lost(bad, tmp_path / "out" / "bad.mcap")
        except RecordingError as err:
            # Read through its summary (as mcap's seeking reader reads it), a file whose records
            # are out of the order a stream reader needs; verify's stream reader says so.
            assert str(bad) in str(err) and "not a valid MCAP" in str(err)
