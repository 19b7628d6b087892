"""Fuzz suite settings: case budget from PEOPLEPOSE_FUZZ_EXAMPLES, seeds built once, case count."""

from __future__ import annotations

from pathlib import Path

import pytest
from fuzz_seeds import CASES, make_seeds


@pytest.fixture(scope="session")
def seeds(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The seed recordings by name (real files in place, generated ones in a temp folder)."""
    return make_seeds(tmp_path_factory.mktemp("seeds"))


@pytest.fixture(scope="session")
def case_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A scratch folder where each case writes its mutated file."""
    return tmp_path_factory.mktemp("cases")


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter) -> None:
    """Print how many fuzz cases ran, per test."""
    if CASES:
        parts = ", ".join(f"{name} {n}" for name, n in sorted(CASES.items()))
        terminalreporter.write_line(f"fuzz cases: {sum(CASES.values())} ({parts})")
