"""Where sweeps run: in this process, in a local process pool, or on a Ray cluster.

Every backend runs the same function on the same jobs and yields results as they complete; the
builder orders them, so completion order never reaches the data. A local worker writes each
sweep's log straight into the dataset folder; a Ray worker may sit on another machine, so it
sends the log's bytes back and the builder writes them.

A worker that dies (killed by the kernel's out-of-memory killer, or by hand) loses the jobs it
was running; as Ray retries a task whose worker died, they run again on a fresh worker, at most
MAX_RETRIES times each, with a one-line warning. Every job is deterministic from its own seed,
and a job's outputs appear only complete (renamed into place), so a retry gives the same data as
a first run. The Ray backend leaves this to Ray (`max_retries` on the task).
"""

from __future__ import annotations

import ctypes
import functools
import os
import signal
import sys
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Callable, Iterable, Iterator

from mjsoft.errors import MjsoftError, UsageError

BACKENDS = ("local", "ray")
# Times a job whose worker died is run again (Ray's default for a task whose worker died).
MAX_RETRIES = 3


class WorkerLost(MjsoftError, RuntimeError):
    """A job's worker died more than MAX_RETRIES times (each time, e.g., killed for memory); raised
    once every other job has run."""


def _label(job) -> str:
    return str(getattr(job, "id", job))


def default_workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


# Per job of the round, in memory the workers share (made before they start): 0 queued, 1 running,
# 2 done. When a worker dies, the jobs marked running are the ones that were on a worker (the one
# that died, and the others the pool then stops); only they are charged a retry.
_QUEUED, _RUNNING, _DONE = 0, 1, 2
_STATE = None


def _worker_init(state=None) -> None:
    global _STATE
    _STATE = state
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


def _tracked(fn: Callable, slot: int, job):
    _STATE[slot] = _RUNNING
    result = fn(job)
    _STATE[slot] = _DONE
    return result


class LocalBackend:
    """A process pool on this machine (workers > 1) or this process itself (workers == 1)."""

    name = "local"
    writes_logs = True

    def __init__(self, workers: int | None = None):
        self.workers = default_workers() if workers is None else workers
        if self.workers < 1:
            raise UsageError(f"--workers: must be >= 1, got {self.workers}")
        self._pool = None

    def run(self, fn: Callable, jobs: Iterable, warn: Callable[[str], None] | None = None) -> Iterator:
        """Yield fn(job) for every job as they complete; `warn` gets the one line said when a
        worker dies and the jobs it took down run again. A job on a worker that died more than
        MAX_RETRIES times is given up: WorkerLost, once every other job has run."""
        jobs = list(jobs)
        if self.workers == 1 or len(jobs) <= 1:
            for job in jobs:
                yield fn(job)
            return
        deaths = [0] * len(jobs)
        given_up: list[int] = []
        todo = list(range(len(jobs)))
        while todo:
            lost, running = yield from self._round(fn, jobs, todo)
            for i in running:
                deaths[i] += 1
            dropped = [i for i in running if deaths[i] > MAX_RETRIES]
            given_up += dropped
            todo = [i for i in lost if deaths[i] <= MAX_RETRIES]
            if running and warn is not None:
                retried = [deaths[i] for i in running if deaths[i] <= MAX_RETRIES]
                warn(f"warning: a worker died (killed, e.g. for memory?) while running "
                     f"{', '.join(_label(jobs[i]) for i in running)}: {len(todo)} unfinished job(s) run again on "
                     f"fresh workers" + (f" (retry {max(retried)} of at most {MAX_RETRIES})" if retried else "")
                     + (f"; given up: {', '.join(_label(jobs[i]) for i in dropped)}" if dropped else ""))
        if given_up:
            raise WorkerLost(f"{_label(jobs[given_up[0]])}: its worker died {deaths[given_up[0]]} times "
                             f"(killed, e.g. for memory?); the rest finished and is kept, run again to resume")

    def _round(self, fn: Callable, jobs: list, todo: list[int]):
        """Run jobs[todo] on a fresh pool, yielding results. Returns (lost, running): every job
        not finished when a worker died (the pool runs nothing after that) and, of those, the
        ones that were on a worker; ([], []) when none died."""
        import multiprocessing

        # fork on Linux: workers start at once with everything imported. Elsewhere the platform's
        # default (spawn), since forking a process with GUI or Objective-C runtimes is unsafe there.
        context = multiprocessing.get_context("fork" if sys.platform.startswith("linux") else None)
        state = context.RawArray("b", len(todo))
        self._pool = ProcessPoolExecutor(max_workers=min(self.workers, len(todo)), mp_context=context,
                                         initializer=_worker_init, initargs=(state,))
        pending: dict = {}  # future -> slot (index into todo)
        unsent: list[int] = []
        slots = iter(range(len(todo)))
        broken = False
        try:
            # A bounded window of jobs in flight keeps the queue short, so that an interrupt has
            # little to cancel and results stream back in about the order they were asked for.
            window = 4 * self.workers

            def fill() -> None:
                for slot in slots:
                    try:
                        pending[self._pool.submit(_tracked, fn, slot, jobs[todo[slot]])] = slot
                    except BrokenProcessPool:
                        unsent.append(slot)
                        raise
                    if len(pending) >= window:
                        break

            fill()
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    try:
                        result = future.result()
                    except BrokenProcessPool:
                        broken = True
                        continue
                    del pending[future]
                    yield result
                if broken:
                    break
                fill()
        except BrokenProcessPool:  # from submit, once the pool knows
            broken = True
        finally:
            # On an interrupt: let the sweeps already running finish (their logs count on the next
            # run), drop the rest.
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
        if not broken:
            return [], []
        lost = []
        for future, slot in pending.items():
            if future.done() and not future.cancelled() and future.exception() is None:
                yield future.result()  # finished just before the pool broke
            else:
                lost.append(slot)
        lost += unsent + list(slots)
        running = [todo[slot] for slot in lost if state[slot] == _RUNNING]
        return [todo[slot] for slot in lost], running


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

    def run(self, fn: Callable, jobs: Iterable, warn: Callable[[str], None] | None = None) -> Iterator:
        ray = self.ray
        # A task whose worker died runs again on another, as the local pool does (Ray says so in
        # its own logs; a task still failing after that raises WorkerCrashedError here).
        remote = ray.remote(num_cpus=1, max_retries=MAX_RETRIES)(_call)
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
