"""The progress bar: silent off a terminal, informative on one."""

from __future__ import annotations

import contextlib
import io
import os
import pty
import re
import subprocess
import sys
from pathlib import Path

from peoplepose.jobs.progress import ProgressBar, ProgressFile, ProgressWatcher, read_progress
from peoplepose.synth import write_recording

FRAMES = 300


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_bar_is_silent_when_not_a_terminal() -> None:
    stream = io.StringIO()
    bar = ProgressBar(10, stream=stream)
    bar.update(10)
    bar.close()
    assert stream.getvalue() == ""


def test_progress_bar_shows_frames_rate_and_eta_on_a_terminal() -> None:
    stream = Terminal()
    bar = ProgressBar(10, stream=stream)
    bar.update(10)
    bar.close()
    text = stream.getvalue()
    assert "10/10 frames" in text
    assert "fps" in text
    assert "ETA" in text


def test_quiet_silences_the_bar_on_a_terminal() -> None:
    stream = Terminal()
    bar = ProgressBar(10, quiet=True, stream=stream)
    bar.update(5)
    assert stream.getvalue() == ""


def test_progress_file_counts_frames_and_watcher_sums_the_running_units(tmp_path: Path) -> None:
    files = {"a": tmp_path / "a.progress", "b": tmp_path / "b.progress"}
    first = ProgressFile(files["a"], every_s=0.0)
    assert read_progress(files["a"]) == 0
    assert read_progress(files["b"]) == 0
    first(3)
    ProgressFile(files["b"], every_s=0.0)(2)
    stream = Terminal()
    bar = ProgressBar(20, stream=stream)
    watcher = ProgressWatcher(bar, files)
    watcher.poll()
    assert bar.done == 5
    watcher.finished("a", 10)
    assert bar.done == 12
    assert "5/20 frames" in stream.getvalue()
    assert "12/20 frames" in bar.line(bar.started + 1.0)


def test_run_on_a_terminal_draws_the_bar_per_frame_and_quiet_silences_it(
    tmp_path: Path,
) -> None:
    # long enough (several REPORT_EVERY_S at any plausible speed) for the bar to move
    recording = write_recording(
        tmp_path / "walk.mcap", scene="lab", frames=FRAMES, seed=3, width=160, height=120
    )

    def stderr_of(*flags: str) -> str:
        leader, follower = pty.openpty()
        command = [
            sys.executable,
            "-m",
            "peoplepose",
            "run",
            str(recording),
            "--out",
            str(tmp_path / f"out{len(flags)}"),
            "--jobs",
            "1",
            "--detectors",
            "multimask",
            *flags,
        ]
        with subprocess.Popen(
            command, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=follower
        ) as process:
            os.close(follower)
            chunks = []
            with contextlib.suppress(OSError):
                while chunk := os.read(leader, 4096):
                    chunks.append(chunk)
            process.wait(timeout=120)
        os.close(leader)
        assert process.returncode == 0
        return b"".join(chunks).decode(errors="replace")

    drawn = stderr_of()
    counts = {int(n) for n in re.findall(rf"(\d+)/{FRAMES} frames", drawn)}
    assert FRAMES in counts
    assert len(counts) >= 2, drawn
    assert "fps" in drawn and "ETA" in drawn
    assert "frames" not in stderr_of("--quiet")
