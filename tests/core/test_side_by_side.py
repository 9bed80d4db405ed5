"""Jobs run side by side in forked processes give what they give one after the other."""

from __future__ import annotations

import os
import time
from functools import partial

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


def test_the_jobs_after_the_first_run_in_another_process() -> None:
    here = os.getpid()
    pids = run_side_by_side([os.getpid, os.getpid], workers=2)
    assert pids[0] == here and pids[1] != here
    assert run_side_by_side([os.getpid, os.getpid], workers=1) == [here, here]


def test_a_job_may_close_over_live_objects_and_return_them_changed() -> None:
    state = {"seen": []}  # a forked child reads it without any pickling of the input

    def grow() -> list[int]:
        state["seen"].append(1)
        return list(state["seen"])

    assert run_side_by_side([lambda: 0, grow], workers=2) == [0, [1]]
    assert state["seen"] == []  # the child worked on its own copy


def test_a_child_that_dies_is_replaced_by_running_its_job_here() -> None:
    parent = os.getpid()

    def dies_in_a_child() -> str:
        if os.getpid() != parent:
            os._exit(3)
        return "done here"

    assert run_side_by_side([lambda: "first", dies_in_a_child], workers=2) == [
        "first", "done here"]


def test_a_failing_job_raises_its_own_error_here() -> None:
    def fails() -> int:
        raise ValueError("segment 7 has no trajectory")

    with pytest.raises(ValueError, match="segment 7 has no trajectory"):
        run_side_by_side([lambda: 1, fails], workers=2)


def test_a_child_that_keeps_silent_is_killed_and_its_job_run_here() -> None:
    parent = os.getpid()

    def hangs_in_a_child() -> str:
        if os.getpid() != parent:
            time.sleep(60)
        return "done here"

    began = time.perf_counter()
    assert run_side_by_side([lambda: "first", hangs_in_a_child], workers=2,
                            grace_s=0.3) == ["first", "done here"]
    assert time.perf_counter() - began < 30
