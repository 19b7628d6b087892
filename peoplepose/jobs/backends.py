"""joblib backends: loky on this machine, dask.distributed or ray for a cluster."""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Callable, Iterator

import joblib
from joblib.parallel import get_active_backend

from peoplepose.errors import ParameterError

BACKENDS = ("loky", "dask", "ray", "sequential")


def default_jobs() -> int:
    """All cores this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def lost_worker_errors() -> tuple[type[BaseException], ...]:
    """The exceptions by which the backends in use say that a worker died under a task."""
    from concurrent.futures.process import BrokenProcessPool

    from joblib.externals.loky.process_executor import TerminatedWorkerError

    errors: list[type[BaseException]] = [TerminatedWorkerError, BrokenProcessPool]
    if "distributed" in sys.modules:
        from distributed import KilledWorker

        errors.append(KilledWorker)
    if "ray" in sys.modules:
        from ray.exceptions import RayActorError, WorkerCrashedError

        errors += [WorkerCrashedError, RayActorError]
    return tuple(errors)


def results_as() -> str:
    """joblib's ``return_as`` for the active backend: each result as it finishes where the
    backend can hand results over one by one, else all at once (ray's joblib backend)."""
    backend, _ = get_active_backend()
    return "generator_unordered" if backend.supports_return_generator else "list"


@contextlib.contextmanager
def _ray(jobs: int, scheduler: str | None) -> Iterator[int]:
    """joblib on ray: the cluster at ``scheduler``, a local one, or the one this process is
    already connected to (which is left connected)."""
    try:
        import ray
        from ray.util.joblib import register_ray
    except ImportError as err:
        msg = "--backend ray needs ray, which is not installed: pip install 'peoplepose[ray]'"
        raise ParameterError(msg) from err
    register: Callable[[], None] = register_ray  # untyped in ray
    register()
    connected = ray.is_initialized()
    if not connected:
        ray.init(address=scheduler, log_to_driver=False)
    try:
        with joblib.parallel_config(backend="ray"):
            yield jobs
    finally:
        if not connected:
            ray.shutdown()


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

        client = Client(scheduler)
        with client, joblib.parallel_config(backend="dask"):
            threads = client.nthreads()
            yield sum(threads.values()) or jobs
        return
    if backend == "ray":
        with _ray(jobs, scheduler) as n_jobs:
            yield n_jobs
        return
    if backend == "sequential" or jobs == 1:
        with joblib.parallel_config(backend="sequential"):
            yield 1
        return
    with joblib.parallel_config(backend="loky", inner_max_num_threads=1):
        yield jobs
