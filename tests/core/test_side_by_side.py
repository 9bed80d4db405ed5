"""Jobs run side by side in forked processes give what they give one after the other."""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
from collections.abc import Callable
from functools import partial
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from p2p_core.side_by_side import run_side_by_side


def _square(value: int) -> int:
    return value * value


@settings(max_examples=15, deadline=None)
@given(values=st.lists(st.integers(-1000, 1000), max_size=4), workers=st.integers(1, 3))
def test_results_come_in_the_jobs_order_whatever_the_workers(values: list[int],
                                                             workers: int) -> None:
    jobs = [partial(_square, v) for v in values]
    assert run_side_by_side(jobs, workers) == [v * v for v in values]


def test_two_workers_run_two_jobs_at_the_same_time() -> None:
    started = multiprocessing.get_context("fork").Event()

    def waits_for_the_other() -> int:  # alone, this would wait the whole 20 s
        started.wait(20)
        return os.getpid()

    def starts() -> int:
        started.set()
        return os.getpid()

    began = time.perf_counter()
    pids = run_side_by_side([waits_for_the_other, starts], workers=2)
    assert time.perf_counter() - began < 15
    assert os.getpid() in pids and len(set(pids)) == 2
    assert run_side_by_side([os.getpid, os.getpid], workers=1) == [os.getpid()] * 2


def test_every_job_runs_once_however_the_workers_share_them() -> None:
    marks = multiprocessing.get_context("fork").Array("i", 40)

    def mark(k: int) -> int:
        with marks.get_lock():
            marks[k] += 1
        return k

    assert run_side_by_side([partial(mark, k) for k in range(40)], workers=3) == list(
        range(40))
    assert list(marks) == [1] * 40


def test_jobs_may_close_over_objects_that_cannot_be_pickled() -> None:
    lock = threading.Lock()  # stands for a live collision world: the child gets its copy
    both = multiprocessing.get_context("fork").Barrier(2, timeout=20)

    def job(value: int) -> int:
        both.wait()  # one job in each process
        with lock:
            return value * 10

    assert run_side_by_side([partial(job, 1), partial(job, 2)], workers=2) == [10, 20]


def _misbehaving_in_the_child(misbehave: Callable[[], object]
                              ) -> tuple[list[Callable[[], str]], Any]:
    """Two jobs that run at the same time, one in each process (each waits until the other
    has started); the one the child took calls ``misbehave`` instead of returning, and
    says so in shared memory."""
    context = multiprocessing.get_context("fork")
    started = [context.Event(), context.Event()]
    misbehaved = context.Value("i", 0)
    parent = os.getpid()

    def job(k: int) -> str:
        started[k].set()
        started[1 - k].wait(20)
        if os.getpid() != parent:
            misbehaved.value = 1
            misbehave()
        return f"job {k} done here"

    return [partial(job, 0), partial(job, 1)], misbehaved


def test_a_child_that_dies_is_replaced_by_running_its_job_here() -> None:
    jobs, misbehaved = _misbehaving_in_the_child(lambda: os._exit(3))
    assert run_side_by_side(jobs, workers=2) == ["job 0 done here", "job 1 done here"]
    assert misbehaved.value == 1


def test_a_failing_job_raises_its_own_error_here() -> None:
    def fails() -> int:
        raise ValueError("segment 7 has no trajectory")

    with pytest.raises(ValueError, match="segment 7 has no trajectory"):
        run_side_by_side([lambda: 1, fails], workers=2)


def test_a_child_that_keeps_silent_is_killed_and_its_job_run_here() -> None:
    jobs, misbehaved = _misbehaving_in_the_child(lambda: time.sleep(60))
    began = time.perf_counter()
    assert run_side_by_side(jobs, workers=2, grace_s=0.3) == [
        "job 0 done here", "job 1 done here"]
    assert time.perf_counter() - began < 30
    assert misbehaved.value == 1



def _squares_side_by_side(values: list[int]) -> list[int]:
    return run_side_by_side([partial(_square, v) for v in values], workers=2)


def test_a_pool_worker_that_may_not_fork_runs_the_jobs_itself() -> None:
    context = multiprocessing.get_context("fork")
    with context.Pool(1) as pool:  # its worker is daemonic: no children of its own
        assert pool.apply(_squares_side_by_side, ([1, 2, 3],)) == [1, 4, 9]
