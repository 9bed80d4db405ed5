"""Each stage as one plain call: build the configured plugin once, call its one verb.

Used by the Prefect tasks and by the CLI commands that run stages directly, so a stage behaves
the same with and without Prefect. No algorithm lives here.
"""

from __future__ import annotations

import inspect
import os
import threading
from collections.abc import Callable, Iterable, Iterator, Mapping
from contextlib import contextmanager
from typing import Any

from p2p_core import registry
from p2p_core.artifacts import (
    AssemblySequence,
    Candidate,
    ExecutionReport,
    MotionPlan,
    Ranking,
    RepairReport,
    StabilityReport,
    TaskPlan,
    TemporalPlanGraph,
)
from p2p_core.artifacts.taskplan import AvoidedChoice
from p2p_core.bricks import BrickDesign
from p2p_core.config import ConfigSources, P2PConfig
from p2p_core.errors import PluginNotFoundError
from p2p_core.generation.constraints import Constraints
from p2p_core.resolution import overridden, required, resolve, with_params
from p2p_core.robotics.allocation.avoid import Replanned, move_or_reallocate
from p2p_core.robotics.cell import Workcell
from p2p_core.robotics.run_workcell import load_run_workcell, needs_workcell, with_workcell
from p2p_core.stage_table import CONFIGURED, spec
from p2p_flows.head_budget import HeadCheckBudget, noted_unchecked
from p2p_flows.head_workers import HeadWorkers

# every stage a run configures, in the order a run meets them (the stage table's)
STAGE_ORDER = CONFIGURED


def check_plugin_choices(config: P2PConfig, stages: Iterable[str], *, names_only: bool = False,
                         sources: ConfigSources | None = None) -> dict[str, str]:
    """:meth:`Stages.check_choices` for the named ``stages``; returns stage -> plugin name."""
    chosen = [(stage, choice) for stage in stages
              if (choice := getattr(config, stage)) is not None]
    allow, deny = config.plugins.allow, config.plugins.deny
    for stage, choice in chosen:  # names first: no plugin is imported for a typo
        try:
            registry.installed_entry(stage, choice.name, allow=allow, deny=deny)
        except PluginNotFoundError as exc:
            if sources is None:
                raise
            raise PluginNotFoundError(f"{sources.of(stage, 'name')}: {exc}") from None
    if not names_only:
        for stage, choice in chosen:
            cls = registry.load_class(stage, choice.name, allow=allow, deny=deny)
            registry.validate_params(
                cls, choice.params, where=stage,
                source=sources.source if sources else None,
                origins=sources.origins if sources else None)
    return {stage: choice.name for stage, choice in chosen}


class Stages:
    """The configured plugins of one run, created on first use and shared by its tasks."""

    def __init__(self, config: P2PConfig, needed_by: str = "this run"):
        self.config = config
        self.needed_by = needed_by  # who needs a stage the config sets to null
        self._plugins: dict[str, Any] = {}
        self._lock = threading.RLock()  # a plugin is built with the plugins it uses
        self._workcell: Workcell | None = None
        self._head_workers: HeadWorkers | None = None
        self._check_budget: HeadCheckBudget | None = None

    def __getstate__(self) -> dict[str, Any]:
        # Sent to process or Dask workers: plugins are rebuilt there from the config.
        return {"config": self.config, "needed_by": self.needed_by}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(state["config"], state.get("needed_by", "this run"))  # type: ignore[misc]

    def check_choices(self, *, names_only: bool = False,
                      sources: ConfigSources | None = None) -> None:
        """Every configured stage names an installed plugin whose params validate; else the
        first that does not, as an :class:`InputError` (before anything runs), blamed on
        the file or override that chose it where ``sources`` says.
        ``names_only``: the names alone, importing no plugin."""
        check_plugin_choices(self.config, STAGE_ORDER, names_only=names_only, sources=sources)
        if not names_only and needs_workcell(self.config):
            self.workcell()  # the cell file too: a bad one fails before anything runs

    def enabled(self, stage: str) -> bool:
        return getattr(self.config, stage) is not None

    @classmethod
    def for_command(cls, config: P2PConfig, overrides: Mapping[str, tuple[str, str | None]],
                    warn: Callable[[str], None],
                    params: Mapping[str, Mapping[str, Any]] | None = None) -> Stages:
        """The stages of a CLI command: each of its options that names a plugin (stage ->
        (flag, name or None)) resolved against the config, then its options that set a
        stage's params (stage -> params); ``warn`` gets a line for each override that could
        not keep the config's params (:func:`resolve`)."""
        resolved, notes = overridden(config, overrides)
        for note in notes:
            warn(note)
        for stage, extra in (params or {}).items():
            resolved = with_params(resolved, stage, extra)
        return cls(resolved, needed_by="this command")

    def plugin(self, stage: str, *, flag: str | None = None,
               needed_by: str | None = None) -> Any:
        """The stage's plugin, built once with the run's own plugins of the stages it uses
        (the stage table's ``uses``: the ranker gets the run's stability checker). A null
        stage is a one-line :class:`ConfigError` (``flag``: the option that names one)."""
        with self._lock:
            if stage not in self._plugins:
                choice = required(resolve(self.config, stage), flag,
                                  needed_by or self.needed_by)
                uses = {use: (lambda use=use: self.plugin(use))  # built only if taken
                        for use in spec(stage).uses if self.enabled(use)}
                self._plugins[stage] = registry.create(
                    stage, choice.name, choice.params,
                    allow=self.config.plugins.allow, deny=self.config.plugins.deny,
                    inject=uses,
                )
            return self._plugins[stage]

    def workcell(self) -> Workcell:
        """The run's workcell (the config's ``workcell:``), loaded once, handed to the
        allocator, the motion planner and the robot that take it (``workcell=``)."""
        with self._lock:
            if self._workcell is None:
                self._workcell = load_run_workcell(self.config)
            return self._workcell

    def plugin_name(self, stage: str) -> str | None:
        choice = getattr(self.config, stage)
        return choice.name if choice is not None else None

    def constraints(self, check_build_order: bool = True) -> Constraints:
        sequencer = self.plugin("sequencer") if self.enabled("sequencer") else None
        return Constraints(
            stability=self.plugin("stability"), inventory=self.config.inventory,
            world=self.config.run.world, sequencer=sequencer,
            check_build_order=check_build_order,
        )

    # -- one method per stage ---------------------------------------------------------------

    @contextmanager
    def head_workers(self, heads: int) -> Iterator[None]:
        """One generation stage of ``heads`` heads: while open, the heads share a build-order
        check budget (:mod:`p2p_flows.head_budget`), and :meth:`generate` of a pure-Python
        generator runs in one of ``min(heads, cores)`` worker processes
        (:mod:`p2p_flows.head_workers`)."""
        self._check_budget = HeadCheckBudget(self.config.run.head_check_budget_s)
        try:
            workers = min(heads, os.cpu_count() or 1) if self.config.run.head_processes else 1
            if (workers < 2 or self._head_workers is not None
                    or not self._pure_python_generator()):
                yield
                return
            self._head_workers = HeadWorkers(self.config, workers)
            try:
                yield
            except BaseException as exc:  # an interrupt above all: heads are not waited for
                pool, self._head_workers = self._head_workers, None
                # a Ctrl-C ends the workers here; anything else (Prefect's TerminationSignal
                # for a SIGTERM) leaves them to the interrupt guard, which silences the
                # errors their heads' tasks then log before it ends them
                pool.abandon(terminate=isinstance(exc, KeyboardInterrupt))
                raise
            pool, self._head_workers = self._head_workers, None
            pool.close()
        finally:
            self._check_budget = None

    @property
    def head_worker_count(self) -> int:
        """Worker processes the heads go to now (0: they run where they are called)."""
        return 0 if self._head_workers is None else self._head_workers.workers

    def _checks_build_orders(self) -> bool:
        """Whether the generator would check build orders (built-in ones: ``buildable``)."""
        params = getattr(self.plugin("generator"), "params", None)
        return self.enabled("sequencer") and bool(getattr(params, "buildable", True))

    def _pure_python_generator(self) -> bool:
        choice = self.config.generator
        if choice is None:
            return False
        cls = registry.load_class("generator", choice.name, allow=self.config.plugins.allow,
                                  deny=self.config.plugins.deny)
        return getattr(cls, "HEAD_EXECUTOR", "thread") == "process"

    def generate(self, prompt: str, seed: int, check: bool | None = None) -> Candidate:
        """One head's candidate; ``check``: whether it checks its build order (None: as the
        stage's shared check budget says, where one is open, else yes)."""
        budget = self._check_budget
        if self._head_workers is not None:
            candidate = self._head_workers.generate(
                prompt, seed, budget.may_check if budget is not None else lambda: True)
        else:
            if check is None:
                check = budget.may_check() if budget is not None else True
            candidate = self.plugin("generator").generate(prompt, seed,
                                                          self.constraints(check))
            if not check and self._checks_build_orders():
                candidate = noted_unchecked(candidate)
        if budget is not None:
            budget.record(candidate)
        return candidate

    def rank(self, prompt: str, candidates: list[Candidate]) -> Ranking:
        ranking: Ranking = self.plugin("ranker").rank(prompt, candidates)
        return ranking

    def verify(self, design: BrickDesign) -> StabilityReport:
        report: StabilityReport = self.plugin("stability").check(design)
        return report

    def sequence(self, design: BrickDesign,
                 given: AssemblySequence | None = None) -> AssemblySequence:
        """The sequencer's order; ``given`` (the generator's) is handed to a sequencer that
        takes one, to replay before it searches."""
        sequencer = self.plugin("sequencer")
        args = (design, self.plugin("stability"), self.config.run.seed)
        if given is not None and "given" in inspect.signature(sequencer.sequence).parameters:
            replayed: AssemblySequence = sequencer.sequence(*args, given=given)
            return replayed
        sequence: AssemblySequence = sequencer.sequence(*args)
        return sequence

    def repair(self, design: BrickDesign) -> RepairReport:
        report: RepairReport = self.plugin("repairer").repair(
            design, self.plugin("sequencer"), self.plugin("stability"), self.config.run.seed,
            self.config.inventory,
        )
        return report

    def allocate(self, design: BrickDesign, sequence: AssemblySequence,
                 avoid: tuple[AvoidedChoice, ...] = ()) -> TaskPlan:
        allocate = with_workcell(self.plugin("allocator").allocate, self.workcell)
        # an allocator written before ``avoid`` existed still serves a first allocation
        plan: TaskPlan = (allocate(design, sequence, avoid) if avoid
                          else allocate(design, sequence))
        return plan

    def move(self, design: BrickDesign, sequence: AssemblySequence, plan: TaskPlan,
             allocate: Callable[[tuple[AvoidedChoice, ...]], TaskPlan] | None = None,
             plan_motion: Callable[[TaskPlan], MotionPlan] | None = None) -> Replanned:
        """Motions for ``plan``, re-allocated (``run.reallocations`` times at most) without
        each choice motion planning fails on. ``allocate``/``plan_motion`` replace the
        direct calls (the flows pass their Prefect tasks, the CLI its timers)."""
        return move_or_reallocate(
            plan,
            plan_motion or (lambda p: self.plan_motion(design, p)),
            allocate or (lambda avoid: self.allocate(design, sequence, avoid)),
            self.config.run.reallocations,
        )

    def plan_motion(self, design: BrickDesign, task_plan: TaskPlan) -> MotionPlan:
        motion: MotionPlan = with_workcell(self.plugin("motion_planner").plan, self.workcell)(
            design, task_plan, self.world(design), self.config.run.seed
        )
        return motion

    def schedule(self, task_plan: TaskPlan, motion_plan: MotionPlan) -> TemporalPlanGraph:
        # The motion plan carries its design; the world of that design answers the checks.
        design = motion_plan.design if motion_plan.design is not None else BrickDesign()
        tpg: TemporalPlanGraph = self.plugin("scheduler").build(
            task_plan, motion_plan, self.world(design)
        )
        return tpg

    def world(self, design: BrickDesign) -> Any:
        """The robot's collision world of the run's workcell."""
        return with_workcell(self.plugin("robot").world, self.workcell)(design)

    def render(self, design: BrickDesign, scores: tuple[float, ...] | None = None) -> bytes:
        picture: bytes = self.plugin("renderer").render(design, scores=scores)
        return picture

    def execute(
        self, design: BrickDesign, motion_plan: MotionPlan, tpg: TemporalPlanGraph
    ) -> ExecutionReport:
        report: ExecutionReport = with_workcell(self.plugin("robot").execute, self.workcell)(
            design, motion_plan, tpg, self.config.run.seed
        )
        return report
