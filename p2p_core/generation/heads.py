"""K generation heads in parallel; one head failing never fails the others.

A head is one ``generate(prompt, seed + k, constraints)`` call. Plugins are named by their
registry names and params (:class:`HeadPlan`), so each worker builds its own generator and
stability checker: that works the same for threads and for processes, and a generator that
keeps state (a loaded model) never shares it across processes.

Executor: a generator class may say ``HEAD_EXECUTOR = "process"`` when it is pure Python
work that the GIL would serialise (the procedural and mesh generators); otherwise heads run
in threads (a torch model releases the GIL and should be loaded once).
"""

from __future__ import annotations

import multiprocessing
import os
import time
from collections.abc import Callable
from concurrent.futures import Executor, Future, ProcessPoolExecutor, ThreadPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from typing import Any, Literal

from p2p_core import registry
from p2p_core.artifacts import Candidate
from p2p_core.bricks import DEFAULT_INVENTORY, Inventory, WorldSize
from p2p_core.errors import InputError
from p2p_core.generation.constraints import Constraints

ExecutorKind = Literal["thread", "process"]


@dataclass(frozen=True)
class HeadPlan:
    """Everything a worker needs to build its plugins: picklable, no live objects."""

    generator: str
    stability: str
    generator_params: dict[str, Any] = field(default_factory=dict)
    stability_params: dict[str, Any] = field(default_factory=dict)
    inventory: Inventory = DEFAULT_INVENTORY
    world: WorldSize = field(default_factory=WorldSize)
    allow: tuple[str, ...] | None = None
    deny: tuple[str, ...] = ()
    # the sequencer a generator checks build orders with (None: designs are not checked)
    sequencer: str | None = None
    sequencer_params: dict[str, Any] = field(default_factory=dict)

    def build(self) -> tuple[Any, Constraints]:
        allow = list(self.allow) if self.allow is not None else None
        generator = registry.create("generator", self.generator, self.generator_params,
                                    allow=allow, deny=self.deny)
        checker = registry.create("stability", self.stability, self.stability_params,
                                  allow=allow, deny=self.deny)
        sequencer = (None if self.sequencer is None else registry.create(
            "sequencer", self.sequencer, self.sequencer_params, allow=allow, deny=self.deny))
        return generator, Constraints(stability=checker, inventory=self.inventory,
                                      world=self.world, sequencer=sequencer)


@dataclass(frozen=True)
class HeadOutcome:
    head: int
    seed: int
    candidate: Candidate | None = None
    error: str | None = None
    input_error: bool = False  # the error was the input's fault (the same for every head)
    wall_time_s: float = 0.0


def _run_one(built: tuple[Any, Constraints], prompt: str, head: int, seed: int) -> HeadOutcome:
    start = time.perf_counter()
    generator, constraints = built
    try:
        candidate = generator.generate(prompt, seed, constraints)
    except Exception as exc:  # one head failing never fails the others: record it
        return HeadOutcome(head, seed, error=f"{type(exc).__name__}: {exc}",
                           input_error=isinstance(exc, InputError),
                           wall_time_s=time.perf_counter() - start)
    return HeadOutcome(head, seed, candidate.model_copy(update={"head": head}),
                       wall_time_s=time.perf_counter() - start)


# Process workers build their plugins once, in the initializer; this dict lives only in a
# worker process (the parent never writes it).
_WORKER: dict[str, tuple[Any, Constraints]] = {}


def _init_worker(plan: HeadPlan) -> None:
    _WORKER["built"] = plan.build()


def _run_in_worker(prompt: str, head: int, seed: int) -> HeadOutcome:
    return _run_one(_WORKER["built"], prompt, head, seed)


def executor_for(plan: HeadPlan) -> ExecutorKind:
    cls = registry.load_class("generator", plan.generator)
    return "process" if getattr(cls, "HEAD_EXECUTOR", "thread") == "process" else "thread"


def _process_pool(plan: HeadPlan, workers: int) -> Executor:
    methods = multiprocessing.get_all_start_methods()
    context = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
    return ProcessPoolExecutor(workers, mp_context=context, initializer=_init_worker,
                               initargs=(plan,))


def run_heads(plan: HeadPlan, prompt: str, seed: int, heads: int, *, workers: int | None = None,
              executor: ExecutorKind | None = None) -> list[HeadOutcome]:
    """Run heads ``0..heads-1`` with seeds ``seed..seed+heads-1``; outcomes in head order."""
    workers = max(1, min(heads, workers or os.cpu_count() or 1))
    kind = executor or executor_for(plan)
    if kind == "process" and workers > 1:
        plan.build()  # bad names or params fail here, once, with their own message
        pool = _process_pool(plan, workers)
        submit: Callable[[int], Future[HeadOutcome]] = lambda k: pool.submit(  # noqa: E731
            _run_in_worker, prompt, k, seed + k)
    else:
        pool = ThreadPoolExecutor(workers)
        built = plan.build()  # one generator shared by the threads (a model loads once)
        submit = lambda k: pool.submit(_run_one, built, prompt, k, seed + k)  # noqa: E731
    outcomes: list[HeadOutcome] = []
    with pool:
        futures = [submit(k) for k in range(heads)]
        for k, future in enumerate(futures):
            try:
                outcomes.append(future.result())
            except BrokenProcessPool as exc:
                outcomes.append(HeadOutcome(k, seed + k, error=f"worker crashed: {exc}"))
    return outcomes
