"""Shared fixtures: the real test data beside the repository, and recordings made from it."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest
from shared_data import shared_data_dir

from peoplepose.io.importers import import_uc3m


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """../shared/data (real third-party recordings and frames); skips when it is missing."""
    return shared_data_dir()


@pytest.fixture(scope="session")
def uc3m_depth_mcap(shared_data: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """../shared/data/uc3m/depth imported once per session as an MCAP recording."""
    out = tmp_path_factory.mktemp("uc3m") / "uc3m_depth.mcap"
    return import_uc3m(shared_data / "uc3m" / "depth", out)


@pytest.fixture(scope="session")
def uc3m_height_mcap(shared_data: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """../shared/data/uc3m/height imported once per session as an MCAP recording."""
    out = tmp_path_factory.mktemp("uc3m") / "uc3m_height.mcap"
    return import_uc3m(shared_data / "uc3m" / "height", out)


@pytest.fixture
def nothing_lost() -> Callable[[Path, Path], None]:
    """``check(IN, OUT.mcap)``: fails unless OUT holds every IN message unchanged (``verify``)."""
    from peoplepose.commands.verify import verify

    def check(source: Path, output: Path) -> None:
        problems = verify(source, output)
        assert not problems, f"{output}: " + "; ".join(problems)

    return check
