"""joblib backends: loky on this machine, dask.distributed or ray for a cluster."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator

import joblib

from peoplepose.errors import ParameterError

BACKENDS = ("loky", "dask", "ray", "sequential")


def default_jobs() -> int:
    """All cores this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


@contextlib.contextmanager
def parallel_backend(backend: str, jobs: int, scheduler: str | None) -> Iterator[int]:
    """Enter a joblib backend; yields the number of jobs to ask joblib for."""
    if backend not in BACKENDS:
        msg = f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}"
        raise ParameterError(msg)
    if jobs < 1:
        msg = f"jobs must be >= 1, got {jobs}"
        raise ParameterError(msg)
    if backend == "dask":
        if scheduler is None:
            msg = "--backend dask needs --scheduler tcp://HOST:PORT of a running cluster"
            raise ParameterError(msg)
        from distributed import Client

        with Client(scheduler) as client, joblib.parallel_config(backend="dask"):
            workers = sum(client.nthreads().values()) or jobs
            yield workers
        return
    if backend == "ray":
        import ray
        from ray.util.joblib import register_ray

        register_ray()
        ray.init(address=scheduler, ignore_reinit_error=True, log_to_driver=False)
        try:
            with joblib.parallel_config(backend="ray"):
                yield jobs
        finally:
            ray.shutdown()
        return
    if backend == "sequential" or jobs == 1:
        with joblib.parallel_config(backend="sequential"):
            yield 1
        return
    with joblib.parallel_config(backend="loky", inner_max_num_threads=1):
        yield jobs
