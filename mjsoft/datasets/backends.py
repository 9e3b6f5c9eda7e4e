"""Where sweeps run: in this process, in a local process pool, or on a Ray cluster.

Every backend runs the same function on the same jobs and yields results as they complete; the
builder orders them, so completion order never reaches the data. A local worker writes each
sweep's log straight into the dataset folder; a Ray worker may sit on another machine, so it
sends the log's bytes back and the builder writes them.
"""

from __future__ import annotations

import ctypes
import functools
import os
import signal
import sys
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Callable, Iterable, Iterator

from mjsoft.errors import UsageError

BACKENDS = ("local", "ray")


def default_workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def _worker_init() -> None:
    # Ctrl-C is the parent's to handle: it lets running sweeps finish and cancels the rest.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # If the parent is killed (SIGKILL), take the workers with it instead of leaving orphans that
    # keep writing into the dataset folder while a rerun resumes there.
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL("libc.so.6", use_errno=True)
            libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG
            if os.getppid() == 1:  # the parent died before prctl took effect
                os._exit(1)
        except OSError:  # pragma: no cover - no libc.so.6
            pass


class LocalBackend:
    """A process pool on this machine (workers > 1) or this process itself (workers == 1)."""

    name = "local"
    writes_logs = True

    def __init__(self, workers: int | None = None):
        self.workers = default_workers() if workers is None else workers
        if self.workers < 1:
            raise UsageError(f"--workers: must be >= 1, got {self.workers}")
        self._pool = None

    def run(self, fn: Callable, jobs: Iterable) -> Iterator:
        jobs = list(jobs)
        if self.workers == 1 or len(jobs) <= 1:
            for job in jobs:
                yield fn(job)
            return
        import multiprocessing

        # fork on Linux: workers start at once with everything imported. Elsewhere the platform's
        # default (spawn), since forking a process with GUI or Objective-C runtimes is unsafe there.
        context = multiprocessing.get_context("fork" if sys.platform.startswith("linux") else None)
        self._pool = ProcessPoolExecutor(max_workers=min(self.workers, len(jobs)), mp_context=context,
                                         initializer=_worker_init)
        try:
            # A bounded window of jobs in flight keeps the queue short, so that an interrupt has
            # little to cancel and results stream back in about the order they were asked for.
            pending = set()
            it = iter(jobs)
            window = 4 * self.workers
            for job in it:
                pending.add(self._pool.submit(fn, job))
                if len(pending) >= window:
                    break
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    yield future.result()
                for job in it:
                    pending.add(self._pool.submit(fn, job))
                    if len(pending) >= window:
                        break
        finally:
            # On an interrupt: let the sweeps already running finish (their logs count on the next
            # run), drop the rest.
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


class RayBackend:
    """Ray tasks, on a cluster (`address`) or on a local Ray instance started here."""

    name = "ray"
    writes_logs = False

    def __init__(self, address: str | None = None, workers: int | None = None):
        try:
            import ray
        except ImportError:
            raise UsageError("--backend ray: Ray is not installed (pip install 'mjsoft[ray]')") from None
        self.ray = ray
        self._started = False
        if not ray.is_initialized():
            kwargs = dict(include_dashboard=False, log_to_driver=False)
            if address is None:
                kwargs["num_cpus"] = default_workers() if workers is None else workers
            try:
                ray.init(address=address, **kwargs)
            except (ConnectionError, RuntimeError, ValueError) as exc:
                raise UsageError(f"--address: cannot reach a Ray cluster at {address!r} ({exc})") from None
            self._started = True
        self.workers = int(ray.cluster_resources().get("CPU", 1))

    def run(self, fn: Callable, jobs: Iterable) -> Iterator:
        ray = self.ray
        remote = ray.remote(num_cpus=1)(_call)
        pending = [remote.remote(fn, job) for job in jobs]
        try:
            while pending:
                done, pending = ray.wait(pending, num_returns=1)
                yield ray.get(done[0])
        finally:
            for ref in pending:
                ray.cancel(ref, force=True)

    def close(self) -> None:
        if self._started:
            self.ray.shutdown()


def _call(fn, job):
    return fn(job)


def make_backend(name: str, address: str | None = None, workers: int | None = None):
    if name == "local":
        if address is not None:
            raise UsageError("--address: only with --backend ray")
        return LocalBackend(workers)
    if name == "ray":
        return RayBackend(address, workers)
    raise UsageError(f"--backend: one of {', '.join(BACKENDS)}, got {name!r}")


def bind(fn: Callable, **kwargs) -> Callable:
    return functools.partial(fn, **kwargs)
