"""The faster paths of issue 16 give the same numbers: strobe maps spread over worker
processes equal the one-thread maps bit for bit, in SIMD batches (what bulk workloads run)
the grid method equals the event method bit for bit, so bulk workloads can use it, and the
main job's stages run side by side with the results merged as if run in turn."""

from __future__ import annotations

import multiprocessing as mp
import time
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

import kirchtaylor as kt
from kirchtaylor.jobs.stages import _priorities, run_stages
from kirchtaylor.maps.spread import split_orbits


@pytest.fixture(scope="module")
def rod() -> kt.Rod:
    return kt.Rod.paper(omega_ratio=0.6, alpha=0.1)


# island, regular and chaotic-layer orbits
MANY = np.c_[np.linspace(0.4, 2.7, 11), np.linspace(-0.01, 0.01, 11)]


@pytest.fixture(scope="module")
def pool() -> Iterator[ProcessPoolExecutor]:
    with ProcessPoolExecutor(2, mp_context=mp.get_context("forkserver")) as ex:
        yield ex


@pytest.mark.parametrize("period_factor", [None, 2.0])
def test_batch_event_equals_batch_grid(rod: kt.Rod, period_factor: float | None) -> None:
    # with the profile's period the batch event shares E's phase (sin(omega s) upwards),
    # with another period it is sin(omega' s / 2): either way the same Taylor steps and
    # the same dense output as propagate_grid
    period = None if period_factor is None else period_factor * rod.period
    ev = kt.strobe(rod, MANY, 150, method="event", batch=True, period=period, threads=1)
    gr = kt.strobe(rod, MANY, 150, method="grid", batch=True, period=period, threads=1)
    assert ev.ok and gr.ok
    np.testing.assert_array_equal(ev.points, gr.points)
    np.testing.assert_array_equal(ev.steps, gr.steps)


@pytest.mark.parametrize("method", ["event", "grid"])
def test_processes_equal_one_thread(rod: kt.Rod, pool: ProcessPoolExecutor,
                                    method: str) -> None:
    one = kt.strobe(rod, MANY, 40, method=method, threads=1)
    two = kt.strobe(rod, MANY, 40, method=method, executor=pool, block=4)
    np.testing.assert_array_equal(two.points, one.points)
    np.testing.assert_array_equal(two.steps, one.steps)
    assert two.provenance == one.provenance and two.method == method


@pytest.mark.parametrize(("block", "batch"), [(4, None), (8, None), (3, False)])
def test_processes_keep_failures_and_their_numbers(rod: kt.Rod, pool: ProcessPoolExecutor,
                                                   block: int, batch: bool | None) -> None:
    # a budget that stops the fast orbits near the poles but not the slow ones; blocks of
    # one batch each, of two batches dealt in turn ({0-3, 8-10}, {4-7}), and of single
    # orbits dealt in turn ({0, 4, 8}, {1, 5, 9}, ...): the messages keep the run's numbers
    one = kt.strobe(rod, MANY, 20, max_steps=900, threads=1, batch=batch)
    two = kt.strobe(rod, MANY, 20, max_steps=900, executor=pool, block=block, batch=batch)
    assert not one.ok and (one.status == "ok").any()
    np.testing.assert_array_equal(two.status, one.status)
    assert two.messages == one.messages
    np.testing.assert_array_equal(two.points, one.points)


def test_split_orbits_whole_batches() -> None:
    blocks = split_orbits(11, 3, 4)
    assert [b.tolist() for b in blocks] == [[0, 1, 2, 3], [4, 5, 6, 7], [8, 9, 10]]
    with pytest.raises(ValueError, match="block"):
        split_orbits(11, 0, 4)


@dataclass
class ToyJob:
    values: dict[str, int] = field(default_factory=dict)
    files: list[str] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)


def stage_a(job: ToyJob) -> None:
    time.sleep(0.2)  # most likely finishes after stage_c; the files still come in order
    job.values["a"] = 1
    job.files.append("a")


def stage_b(job: ToyJob) -> None:
    job.values["b"] = job.values["a"] + 1  # needs stage_a's entry
    job.files.append("b")


def stage_c(job: ToyJob) -> None:
    job.values["c"] = 3
    job.files.append("c")


def test_stages_run_side_by_side_and_merge_in_order() -> None:
    job = ToyJob()
    done: list[str] = []
    run_stages(job, [("a", stage_a, ()), ("b", stage_b, ("a",)), ("c", stage_c, ())], 2,
               on_done=done.append)
    assert job.values == {"a": 1, "c": 3, "b": 2}
    assert job.files == ["a", "b", "c"]
    assert sorted(job.timings) == ["a", "b", "c"] and job.timings["a"] >= 0.2
    assert done.index("a") < done.index("b")


def test_stage_priorities_are_the_costliest_chain_ahead() -> None:
    stages = [("a", stage_a, ()), ("b", stage_b, ("a",)), ("c", stage_c, ())]
    assert _priorities(stages, {"a": 1.0, "b": 10.0, "c": 0.5}) == {"a": 11.0, "b": 10.0,
                                                                    "c": 0.5}
    assert _priorities(stages, {}) == {"a": 2.0, "b": 1.0, "c": 1.0}  # default cost 1


def test_a_free_worker_takes_the_costliest_ready_stage() -> None:
    # one worker: "c" is ready from the start, but "b" (ready once "a" is done) leads the
    # costlier chain, so it goes first; stages are handed out, not queued
    job = ToyJob()
    done: list[str] = []
    run_stages(job, [("a", stage_a, ()), ("b", stage_b, ("a",)), ("c", stage_c, ())], 1,
               on_done=done.append, costs={"a": 1.0, "b": 10.0, "c": 0.5})
    assert done == ["a", "b", "c"]
    assert job.files == ["a", "b", "c"]
    done.clear()
    run_stages(ToyJob(), [("a", stage_a, ()), ("b", stage_b, ("a",)), ("c", stage_c, ())], 1,
               on_done=done.append, costs={"a": 1.0, "b": 0.1, "c": 5.0})
    assert done == ["c", "a", "b"]


def test_split_orbits_deals_batches_in_turn() -> None:
    # neighbouring orbits cost alike (a line of initial conditions): each block gets some
    # of every part of the line, in whole batches of neighbours
    blocks = split_orbits(64, 16, 4)
    assert [b[:8].tolist() for b in blocks] == [[0, 1, 2, 3, 16, 17, 18, 19],
                                               [4, 5, 6, 7, 20, 21, 22, 23],
                                               [8, 9, 10, 11, 24, 25, 26, 27],
                                               [12, 13, 14, 15, 28, 29, 30, 31]]
    got = np.sort(np.concatenate(split_orbits(65, 16, 4)))
    np.testing.assert_array_equal(got, np.arange(65))
    assert max(len(b) for b in split_orbits(65, 16, 4)) <= 16
    assert split_orbits(0, None, 4) == []


def stage_threads(job: ToyJob) -> None:
    from kirchtaylor.engine import runner

    job.values["threads"] = runner.DEFAULT_THREADS or 0


def test_stage_workers_run_one_thread_each() -> None:
    # the stages fill the cores themselves: a call inside one that leaves threads unset
    # runs one thread (this process keeps one per core)
    from kirchtaylor.engine import runner

    job = ToyJob()
    run_stages(job, [("t", stage_threads, ())], 2)
    assert job.values == {"threads": 1}
    assert runner.DEFAULT_THREADS is None


STAGES_THAT_FAIL = '''
import sys, time
from dataclasses import dataclass, field

def busy(job):
    from kirchtaylor.engine.runner import progress_bar
    progress_bar(False, 1).close()  # a bar in the worker, as the job's stages make
    time.sleep(5)

def full_disk(job):
    from kirchtaylor.engine.runner import progress_bar
    progress_bar(False, 1).close()
    time.sleep(0.5)
    raise OSError("no space left on the device")

@dataclass
class Job:
    timings: dict = field(default_factory=dict)

if __name__ == "__main__":
    sys.path.insert(0, sys.argv[1])
    import stagemod
    from kirchtaylor.jobs.stages import run_stages
    try:
        run_stages(Job(), [("busy", stagemod.busy, ()), ("full", stagemod.full_disk, ())], 2)
    except OSError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
'''


def test_a_failed_stage_ends_the_job_with_its_error_alone(tmp_path: Path) -> None:
    # Regression (issue 21): the workers stopped after a failed stage left their tqdm
    # locks (named semaphores) with the resource tracker, which printed "2 leaked
    # semaphore objects" after the job's one-line error
    import subprocess
    import sys

    (tmp_path / "stagemod.py").write_text(STAGES_THAT_FAIL)
    r = subprocess.run([sys.executable, str(tmp_path / "stagemod.py"), str(tmp_path)],
                       capture_output=True, text=True, timeout=120, check=False)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == ["error: no space left on the device"], r.stderr
