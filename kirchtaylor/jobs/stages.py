"""The main job's stages run side by side in worker processes where they are independent.

A stage is a top-level function ``stage(job)`` that reads some of the job's fields and adds
to others. Each runs in a worker on a copy of the job made once the stages it depends on
have finished; the worker sends back what the stage added (new dictionary entries, items
appended to lists, its time). Dictionary entries are merged as soon as a stage ends (its
dependants read them); list items (files, statements) are appended in the stages' listed
order at the end, so the job is the same as when the stages run one after the other.

Processes, not threads: most of a stage's time is Python (Newton iterations around short
heyoka calls, matplotlib drawing), which holds the GIL.
"""

from __future__ import annotations

import copy
import multiprocessing
import os
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import fields
from typing import Any

__all__ = ["run_stages"]

Stage = tuple[str, Callable[[Any], None], tuple[str, ...]]


def _added(before: Any, after: Any) -> dict[str, Any]:
    """What a stage added to the job: per field, new dict entries or appended items."""
    out: dict[str, Any] = {}
    for f in fields(after):
        old, new = getattr(before, f.name), getattr(after, f.name)
        if isinstance(new, dict):
            d = {k: v for k, v in new.items() if k not in old}
            if d:
                out[f.name] = d
        elif isinstance(new, list) and len(new) > len(old):
            out[f.name] = new[len(old):]
    return out


def _die_with_parent(parent: int) -> None:
    """End this worker when the process that started it dies (even by SIGKILL).

    # NOTE: a killed ``reproduce`` left its two stage workers and the resource tracker
    # running for more than 20 minutes (issue 21), holding the job's stdout open, so
    # ``reproduce | tee`` never returned. On Linux the kernel sends SIGKILL to the worker
    # when its parent dies (PR_SET_PDEATHSIG); elsewhere, and as a second line, a thread
    # polls the parent pid. The resource tracker exits by itself once every process that
    # holds its pipe is gone.
    """
    import signal
    import sys
    import threading

    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)  # PR_SET_PDEATHSIG = 1
        except (OSError, AttributeError):  # pragma: no cover - no prctl
            pass
    if os.getppid() != parent:  # the parent died before the signal was armed
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(0.5)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="kirchtaylor-parent-watch", daemon=True).start()


def _worker_init(parent: int) -> None:
    """A stage worker's initializer (see `_die_with_parent`, `_leave_ctrl_c_to_the_parent`,
    `_one_thread` and `_thread_lock_for_bars`)."""
    _die_with_parent(parent)
    _leave_ctrl_c_to_the_parent()
    _one_thread()
    _thread_lock_for_bars()


def _thread_lock_for_bars() -> None:
    """Give tqdm a thread lock in this worker instead of the multiprocessing lock it makes
    with its first bar.

    # NOTE: that lock is a named semaphore registered with multiprocessing's resource
    # tracker. A failed stage (a full disk) ends the job by terminating the workers, whose
    # finalisers then never unregister it, and the tracker printed "There appear to be 2
    # leaked semaphore objects" after the job's one-line error: `reproduce` on a full disk
    # failed its one-line check in every trial. A worker's bars are its own (they print
    # nothing: the job's bar counts stages), so a lock across processes is not needed.
    """
    import threading

    from tqdm import tqdm

    tqdm.set_lock(threading.RLock())


def _leave_ctrl_c_to_the_parent() -> None:
    """A worker ignores Ctrl-C: the command stops it.

    # NOTE: Ctrl-C reaches the whole process group. The parent stops the workers itself
    # (`run_stages`), and the command's one line is its own; a worker waiting for its next
    # stage printed a KeyboardInterrupt traceback of its own (seen with SIGINT sent to an
    # idle worker; under a group's SIGINT it races the parent's terminate()). An
    # interrupted `reproduce` also ended with the tracker's "leaked semaphore" warning
    # (3 of 3 probes): tqdm's lock, see `_thread_lock_for_bars`.
    """
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "pthread_sigmask"):  # blocked while it started (`_submit`)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def _submit(pool: ProcessPoolExecutor, fn: Callable[[Any], None], job: Any
            ) -> Future[tuple[dict[str, Any], float]]:
    """``pool.submit(run_one, fn, job)`` with Ctrl-C held back while it may start a worker.

    # NOTE: a worker that got Ctrl-C while it started (importing the package, before its
    # initializer could ignore it) printed a KeyboardInterrupt traceback after the one
    # line (1 of 50 interrupted `reproduce` runs, at 9.4 s). As CPython does for its
    # resource tracker, SIGINT is blocked while the worker is spawned: the worker starts
    # with it blocked, then ignores it (`_leave_ctrl_c_to_the_parent`); a Ctrl-C that came
    # meanwhile reaches this process as soon as its mask is restored.
    """
    import signal

    if not hasattr(signal, "pthread_sigmask"):  # pragma: no cover - not POSIX
        return pool.submit(run_one, fn, job)
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        return pool.submit(run_one, fn, job)
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _one_thread() -> None:
    """A stage worker's initializer: calls that leave ``threads`` unset run one thread.

    # NOTE: the workers already keep every core busy; a second thread per worker only
    # contends for them (quick job, cold, 2 workers: 26.5-26.8 s of CPU against 28.2-28.8 s
    # with one thread per core in each worker). The numbers do not depend on the threads.
    """
    from ..engine import runner

    runner.DEFAULT_THREADS = 1


def run_one(fn: Callable[[Any], None], job: Any) -> tuple[dict[str, Any], float]:
    """Run one stage on ``job`` (in a worker) and return what it added and its time."""
    before = copy.copy(job)
    for f in fields(job):  # shallow copies of the containers, to diff against
        v = getattr(job, f.name)
        if isinstance(v, (dict, list)):
            setattr(before, f.name, copy.copy(v))
    t0 = time.perf_counter()
    fn(job)
    return _added(before, job), time.perf_counter() - t0


def _priorities(stages: Sequence[Stage], costs: Mapping[str, float]) -> dict[str, float]:
    """Each stage's cost plus the costliest chain of stages waiting on it: the time from
    its start to the end of the job at best (list scheduling runs the largest first)."""
    level: dict[str, float] = {}
    for name, _, _ in reversed(stages):
        after = [level[n] for n, _, deps in stages if name in deps]
        level[name] = costs.get(name, 1.0) + max(after, default=0.0)
    return level


def run_stages(job: Any, stages: Sequence[Stage], workers: int,
               on_done: Callable[[str], None] | None = None,
               costs: Mapping[str, float] | None = None) -> None:
    """Run ``stages`` (name, function, names it depends on; each listed after those) on
    ``job`` in place with ``workers`` processes, each once its dependencies are merged.

    ``costs`` (seconds, roughly; default 1 each) order the ready stages: a free worker
    takes the one with the costliest chain ahead of it (see `_priorities`). Stages are
    handed out one per free worker, never queued, so a stage that becomes ready later can
    still go before one that was ready earlier.
    """
    order = [name for name, _, _ in stages]
    fn = {name: f for name, f, _ in stages}
    deps = {name: set(d) for name, _, d in stages}
    level = _priorities(stages, costs or {})
    done: set[str] = set()
    deferred: dict[str, dict[str, list[Any]]] = {}
    running: dict[Future[tuple[dict[str, Any], float]], str] = {}
    ctx = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(workers, mp_context=ctx, initializer=_worker_init,
                               initargs=(os.getpid(),))
    try:
        while len(done) < len(order):
            started = set(running.values())
            ready = [n for n in order if n not in done and n not in started
                     and deps[n] <= done]
            ready.sort(key=lambda n: (-level[n], order.index(n)))
            for n in ready[:workers - len(running)]:
                running[_submit(pool, fn[n], job)] = n
            finished, _ = wait(list(running), return_when=FIRST_COMPLETED)
            for fut in finished:
                name = running.pop(fut)
                added, seconds = fut.result()
                deferred[name] = {}
                for field, value in added.items():
                    if isinstance(value, dict):
                        getattr(job, field).update(value)
                    else:
                        deferred[name][field] = value
                job.timings[name] = seconds
                done.add(name)
                if on_done is not None:
                    on_done(name)
    except BaseException:
        # NOTE: a failed stage (a full disk, say) ends the job now: the other workers are
        # stopped instead of waited for, so the one-line error comes at once.
        for proc in list(getattr(pool, "_processes", {}).values()):
            proc.terminate()
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
    for name in order:
        for field, items in deferred[name].items():
            if field != "timings":
                getattr(job, field).extend(items)
