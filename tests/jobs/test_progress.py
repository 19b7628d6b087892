"""The progress bar: silent off a terminal, informative on one."""

from __future__ import annotations

import io

from peoplepose.jobs.progress import ProgressBar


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
