"""The stages of p2p, once: what a maintainer changes when a stage is added or renamed.

Each row says, for one stage: its config key and registry name (``name``), the entry-point
group its plugins register in, the Protocol a plugin class must satisfy (checked when it
loads), the artifact its one verb returns, the name its step has in a run's progress and
times (``step``), its role in the run folder (``role``: the file is ``<role>.json``,
``c<i>-<role>.json`` for candidate ``i`` of a prompt run), the Prefect task that runs it,
the other stages' plugins it is handed (``uses``), and how to read its artifact's verdict
(``verdict``: None when the artifact says "yes", else the reason it says "no").

Everything that lists stages derives from :data:`STAGES`: the registry's groups, the config's
stage fields (:meth:`p2p_core.config.P2PConfig.stage_choices`), the flows' stage order and
task code versions, the robot chain's steps and verdicts, the progress display's order,
``p2p plan``'s files and the run-folder reader (:mod:`p2p_core.run_folder`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from p2p_core.artifact import Artifact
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
from p2p_core.learning.trainer import Trainer
from p2p_core.protocols import (
    Allocator,
    Generator,
    MotionPlanner,
    PlanScheduler,
    Ranker,
    Recovery,
    Renderer,
    Repairer,
    RobotBackend,
    Sequencer,
    StabilityChecker,
)

Verdict = Callable[[Any], "str | None"]


def _stability(report: StabilityReport) -> str | None:
    if report.stable:
        return None
    return f"unstable (failing bricks {list(report.failing)[:10]}, {report.status})"


def _sequence(sequence: AssemblySequence) -> str | None:
    return None if sequence.found else f"no assembly sequence: {sequence.reason}"


def _allocation(plan: TaskPlan) -> str | None:
    return None if plan.feasible else f"task allocation infeasible: {plan.reason}"


def _motion(motion: MotionPlan) -> str | None:
    return None if motion.found else f"no motion plan: {motion.failure}"


def _tpg(tpg: TemporalPlanGraph) -> str | None:
    return None if tpg.found else f"no temporal plan graph: {tpg.reason}"


def _repair(report: RepairReport) -> str | None:
    return None if report.buildable else f"no edit made it buildable: {report.reason}"


def _simulation(report: ExecutionReport) -> str | None:
    return None if report.success else "the simulated execution failed"


@dataclass(frozen=True)
class StageSpec:
    """One stage; see the module docstring for each field."""

    name: str
    group: str
    protocol: type
    artifact: type[Artifact] | None
    step: str
    task: str | None
    uses: tuple[str, ...] = ()
    verdict: Verdict | None = None
    # a "no" from this stage ends the robot chain there (the schedule's does not: a run
    # simulates what motion planning found, and ``p2p plan`` reports the TPG's reason)
    ends_chain: bool = False
    # a key of the run configuration (recovery and training are configured elsewhere)
    configured: bool = True
    # the stage's artifact is stored in the run folder as ``<role>.json`` under the role
    # ``role`` (default: the step's name); the generator's candidates have their own names
    stored: bool = True
    stem: str | None = None

    @property
    def role(self) -> str:
        """The key of this stage's file in a run summary (a candidate's: prefixed)."""
        return self.stem or self.step

    @property
    def file(self) -> str | None:
        """The run folder's file of this stage's artifact (a candidate's: prefixed)."""
        return f"{self.role}.json" if self.stored and self.artifact is not None else None

    def reason(self, artifact: Any) -> str | None:
        """Why ``artifact`` says "no" (None: it says "yes", or the stage has no verdict)."""
        return self.verdict(artifact) if self.verdict is not None else None


STAGES: tuple[StageSpec, ...] = (
    StageSpec("generator", "p2p.generators", Generator, Candidate, "generate", "generate",
              uses=("stability", "sequencer"), stored=False),
    StageSpec("ranker", "p2p.rankers", Ranker, Ranking, "rank", "rank",
              uses=("stability",), stem="ranking"),
    StageSpec("stability", "p2p.stability", StabilityChecker, StabilityReport, "stability",
              "verify", verdict=_stability, ends_chain=True),
    StageSpec("sequencer", "p2p.sequencers", Sequencer, AssemblySequence, "sequence",
              "sequence", uses=("stability",), verdict=_sequence, ends_chain=True),
    StageSpec("repairer", "p2p.repairers", Repairer, RepairReport, "repair", "repair",
              uses=("sequencer", "stability"), verdict=_repair),
    StageSpec("allocator", "p2p.allocators", Allocator, TaskPlan, "allocation", "allocate",
              verdict=_allocation, ends_chain=True),
    StageSpec("motion_planner", "p2p.motion_planners", MotionPlanner, MotionPlan, "motion",
              "plan-motion", uses=("robot",), verdict=_motion, ends_chain=True),
    StageSpec("scheduler", "p2p.schedulers", PlanScheduler, TemporalPlanGraph, "tpg",
              "schedule", uses=("robot",), verdict=_tpg),
    StageSpec("robot", "p2p.robots", RobotBackend, ExecutionReport, "simulation", "simulate",
              verdict=_simulation),
    StageSpec("renderer", "p2p.renderers", Renderer, None, "render", "render"),
    StageSpec("recovery", "p2p.recovery", Recovery, None, "recovery", None, configured=False),
    StageSpec("trainer", "p2p.trainers", Trainer, None, "train", None, configured=False),
)

BY_NAME: dict[str, StageSpec] = {spec.name: spec for spec in STAGES}
# the stages a run configuration chooses a plugin for, in the order a run meets them
CONFIGURED: tuple[str, ...] = tuple(spec.name for spec in STAGES if spec.configured)
# the robot chain from one design: stability .. simulation (generation and ranking come first)
CHAIN: tuple[StageSpec, ...] = tuple(
    BY_NAME[name] for name in ("stability", "sequencer", "allocator", "motion_planner",
                               "scheduler", "robot"))


def spec(name: str) -> StageSpec:
    """The row of stage ``name``; KeyError names the stages there are."""
    try:
        return BY_NAME[name]
    except KeyError:
        raise KeyError(f"unknown stage {name!r}; stages are {', '.join(BY_NAME)}") from None


def by_step(step: str) -> StageSpec | None:
    """The stage whose step (its name in progress and times) is ``step``."""
    return next((s for s in STAGES if s.step == step), None)
