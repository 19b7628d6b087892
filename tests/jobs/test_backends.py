"""The ray backend on a real local ray cluster gives the outputs of one worker."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from outputs import assert_verified, run_args, run_outputs

from peoplepose.cli import main

ray = pytest.importorskip("ray", reason="ray is not installed: pip install 'peoplepose[ray]'")


@pytest.fixture(scope="session")
def ray_cluster() -> Iterator[None]:
    """One local ray cluster (two CPUs) for the session, started by ``ray.init``."""
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        yield
    finally:
        ray.shutdown()


@pytest.mark.slow
def test_ray_gives_the_outputs_of_one_worker(
    one_worker_run: tuple[list[Path], Path], tmp_path: Path, ray_cluster: None
) -> None:
    inputs, one = one_worker_run
    stems = [p.stem for p in inputs]
    args = run_args(inputs, tmp_path / "ray", "--backend", "ray", "--slice-frames", "16")
    assert main(args) == 0
    assert ray.is_initialized(), "the backend leaves a cluster it did not start connected"
    reference = run_outputs(one, stems)
    assert len(reference["frames/long"]) == 48 * 2
    assert any(topic.endswith("/scene") for topic, _, _ in reference["long.mcap"])
    assert run_outputs(tmp_path / "ray", stems) == reference
    assert_verified(inputs, tmp_path / "ray")
