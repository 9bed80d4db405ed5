"""Heads of a pure-Python generator run in worker processes: the same candidates as in the
task runner's threads, and a bad input comes back as the same error."""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import pickle
import threading
import time

import pytest

from p2p_core.artifacts import AssemblySequence, Candidate
from p2p_core.bricks import BrickDesign
from p2p_core.config import load_config
from p2p_core.errors import DesignError, FormatError, InputError, StageError
from p2p_flows.head_budget import HeadCheckBudget
from p2p_flows.stages import Stages

# no sequencer: nothing time-budgeted, so a head gives the same design wherever it runs
UNCHECKED = ["sequencer=null", "run.heads=2"]


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="one core: heads stay in threads")
def test_a_head_in_a_worker_gives_the_same_candidate_as_in_process() -> None:
    stages = Stages(load_config(None, overrides=UNCHECKED))
    with stages.head_workers(2):
        assert stages.head_worker_count == 2
        remote = [stages.generate("a small table", seed) for seed in (0, 1)]
    local = [Stages(load_config(None, overrides=UNCHECKED)).generate("a small table", seed)
             for seed in (0, 1)]
    assert [c.design.bricks for c in remote] == [c.design.bricks for c in local]
    assert remote[0].design.bricks != remote[1].design.bricks


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="one core: heads stay in threads")
def test_an_input_error_in_a_worker_keeps_its_class_and_message() -> None:
    config = load_config(None, overrides=[*UNCHECKED, "generator.params.strict=true"])
    with pytest.raises(InputError) as local:
        Stages(config).generate("a flurbleglop", 0)
    stages = Stages(config)
    with stages.head_workers(2), pytest.raises(InputError) as remote:
        stages.generate("a flurbleglop", 0)
    assert type(remote.value) is type(local.value) and str(remote.value) == str(local.value)


def test_heads_stay_in_threads_when_asked_or_with_one_head() -> None:
    off = Stages(load_config(None, overrides=[*UNCHECKED, "run.head_processes=false"]))
    with off.head_workers(8):
        assert off.head_worker_count == 0
    one_head = Stages(load_config(None, overrides=UNCHECKED))
    with one_head.head_workers(1):
        assert one_head.head_worker_count == 0


@pytest.mark.parametrize("error", [
    FormatError("bad brick line", file="chair.txt", line=3),
    DesignError("bricks 1 and 2 overlap", file="chair.json", bricks=(1, 2)),
    StageError("the solver crashed", stage="stability", plugin="piqp", item="chair"),
])
def test_errors_cross_processes_unchanged(error: Exception) -> None:
    again = pickle.loads(pickle.dumps(error))
    assert type(again) is type(error) and str(again) == str(error)
    assert vars(again) == vars(error)


def test_heads_check_until_the_shared_budget_is_spent_and_one_has_an_order() -> None:
    now = [0.0]
    budget = HeadCheckBudget(10.0, clock=lambda: now[0])
    unchecked = Candidate(prompt="p", design=BrickDesign(), generator="g", seed=0)
    with_order = unchecked.model_copy(update={"build_order": AssemblySequence(found=True)})
    now[0] = 11.0
    assert budget.may_check()  # past the budget, but no head has an order yet
    budget.record(unchecked)
    assert budget.may_check()
    budget.record(with_order)
    assert not budget.may_check()
    assert HeadCheckBudget(None, clock=lambda: now[0]).may_check()
    early = HeadCheckBudget(10.0, clock=lambda: now[0])
    early.record(with_order)
    assert early.may_check()  # an order, but the budget is not spent


@pytest.mark.parametrize("processes", [False, True])
def test_a_head_after_the_spent_budget_keeps_its_design_unchecked(processes: bool) -> None:
    if processes and (os.cpu_count() or 1) < 2:
        pytest.skip("one core: heads stay in threads")
    config = load_config(None, overrides=[
        "run.heads=2", "run.head_check_budget_s=0.001", f"run.head_processes={processes}"])
    stages = Stages(config)
    with stages.head_workers(2):
        first, second = (stages.generate("a small table", seed) for seed in (0, 1))
    assert first.build_order is not None and first.build_order.found
    assert second.build_order is None and second.stable
    assert any("not checked" in w for w in second.warnings)
    with stages.head_workers(2):  # a new stage: a new budget
        assert stages.generate("a small table", 1).build_order is not None


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="one core: heads stay in threads")
def test_a_ctrl_c_during_the_heads_does_not_wait_for_them() -> None:
    stages = Stages(load_config(None, overrides=["run.heads=2"]))  # a build-order check each
    before = {process.pid for process in multiprocessing.active_children()}
    began = time.monotonic()
    with pytest.raises(KeyboardInterrupt), stages.head_workers(2):
        heads = [threading.Thread(target=_quietly, args=(stages, seed), daemon=True)
                 for seed in (0, 1)]
        for head in heads:
            head.start()
        time.sleep(1.0)  # the workers are making their heads
        workers = [p for p in multiprocessing.active_children() if p.pid not in before]
        raise KeyboardInterrupt
    assert time.monotonic() - began < 4  # a head with its check takes longer
    assert len(workers) == 2 and all(_ended(process) for process in workers)


def _quietly(stages: Stages, seed: int) -> None:
    with contextlib.suppress(Exception):  # the worker it was given was ended
        stages.generate("a small table", seed)


def _ended(process: multiprocessing.process.BaseProcess) -> bool:
    process.join(timeout=3)
    return not process.is_alive()
