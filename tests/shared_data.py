"""Where the real test data is (../shared/data beside the repository) and what happens without it.

Every test that reads that folder gets it from :func:`shared_data_dir` (through the
``shared_data`` fixture of tests/conftest.py, or a helper that calls it): without the folder
the test skips with :data:`SKIP_REASON`; with ``PEOPLEPOSE_REQUIRE_SHARED_DATA=1`` (set by
.ci/run) it fails instead, so CI cannot pass with those tests silently skipped.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

SHARED_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"
SKIP_REASON = f"shared test data missing: {SHARED_DATA} is not there"
REQUIRE_ENV = "PEOPLEPOSE_REQUIRE_SHARED_DATA"


def shared_data_dir() -> Path:
    """../shared/data, resolved; skips the calling test (fails it under CI) when it is missing."""
    if not SHARED_DATA.is_dir():
        if os.environ.get(REQUIRE_ENV) == "1":
            pytest.fail(f"{SKIP_REASON} and {REQUIRE_ENV}=1", pytrace=False)
        pytest.skip(SKIP_REASON)
    return SHARED_DATA.resolve()


def shared_data_present() -> bool:
    """Whether ../shared/data is there (for seeds that only add cases when it is)."""
    return SHARED_DATA.is_dir()
