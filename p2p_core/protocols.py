"""One Protocol per stage, one verb each. A plugin implements one of these and nothing else.

Every plugin class is built as ``PluginClass(params)`` where ``params`` is an instance of the
plugin's own ``Params`` model (a pydantic model; plugins without settings use
:class:`p2p_core.registry.NoParams`). The docstrings below are the plugin author's manual
(``docs/plugins.md`` adds the artifacts' required fields and the conformance suites,
:mod:`p2p_core.testing`).

This module depends on the artifacts and the plain types of :mod:`p2p_core.contract_types`
only, never on an engine (the planners, the search, the physics).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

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
from p2p_core.artifacts.execution import Detection, RecoveryAction
from p2p_core.artifacts.stability import StabilityRequest, StabilityVariant
from p2p_core.artifacts.taskplan import AvoidedChoice
from p2p_core.bricks import BrickDesign, Inventory, WorldSize
from p2p_core.contract_types import Array, Scene
from p2p_core.contract_types import Joints as Joints  # also importable from here, as before


class GenerationConstraints(Protocol):
    """What a generator must respect: inventory, world, and an injected stability checker."""

    @property
    def inventory(self) -> Inventory: ...

    @property
    def world(self) -> WorldSize: ...

    @property
    def stability(self) -> StabilityChecker: ...

    @property
    def sequencer(self) -> Sequencer | None:
        """The configured sequencer, for a generator that checks build orders as it makes a
        design (None: none is configured)."""
        ...


@runtime_checkable
class StabilityChecker(Protocol):
    """``p2p.stability``: decide whether a design stands, with a score per brick.

    Must never report ``stable=True`` when the solver failed, timed out or was inaccurate:
    report ``status`` and ``max_residual`` instead. Virtual loads and support pillars in the
    request are part of the structure but are left out of ``scores``.

    Optional batch method (see :class:`BatchStabilityChecker`)::

        def check_many(self, design: BrickDesign,
                       variants: Sequence[StabilityVariant]) -> list[StabilityReport]: ...

    One report per variant, in order. A variant is a subset of the design's bricks
    (``bricks``, design indices; ``None`` = all) plus its own loads and supports
    (``request``); its report's ``scores`` follow ``report.bricks`` (ascending design
    indices) and ``failing``/``worst_brick`` are design indices. The point is to reuse one
    model of the design for all the related structures a search asks about (every one-brick
    removal, every prefix, with and without the press). A variant with a brick that has no
    stud chain to the ground is certainly unstable and may be answered without a solve
    (``status="skipped"``, ``stable=False``, the unlinked bricks in ``failing``). Callers
    use :func:`p2p_core.physics.check_many`, which falls back to one ``check`` per variant
    for checkers without this method.
    """

    name: str

    def check(
        self, design: BrickDesign, request: StabilityRequest | None = None
    ) -> StabilityReport: ...


@runtime_checkable
class BatchStabilityChecker(StabilityChecker, Protocol):
    """A :class:`StabilityChecker` that also answers whole batches from one model build."""

    def check_many(
        self, design: BrickDesign, variants: Sequence[StabilityVariant]
    ) -> list[StabilityReport]: ...


@runtime_checkable
class Generator(Protocol):
    """``p2p.generators``: one head of generation; deterministic for a given ``seed``."""

    name: str

    def generate(
        self, prompt: str, seed: int, constraints: GenerationConstraints
    ) -> Candidate: ...


@runtime_checkable
class Ranker(Protocol):
    """``p2p.rankers``: order the candidates of one prompt, best first, with score terms."""

    name: str

    def rank(self, prompt: str, candidates: Sequence[Candidate]) -> Ranking: ...


@runtime_checkable
class Renderer(Protocol):
    """``p2p.renderers``: a picture (or viewer) of a design, as the bytes of one file.

    ``media_type`` (e.g. ``"image/png"``, ``"text/html"``) and ``suffix`` (``".png"``) say what
    the bytes are. ``view`` is a named view (``iso``, ``front``, ``side``, ``top``, ``back``,
    ``left``) or ``"AZ:EL"`` in degrees; ``size`` the edge of the square picture in pixels.

    - ``scores`` (per brick, input order): colour by stability score, with a legend; a score
      of 0 or less (failing) is red.
    - ``highlight`` (a brick index): that brick in its colour, the others muted.
    - ``order`` (brick indices, an assembly order): a viewer offers a step slider; a still
      picture with ``highlight`` shows the bricks up to and including ``highlight`` in that
      order only (a step image), framed as the whole design.

    An empty design gives a picture that says so, not an error. A design too large to draw
    raises :class:`p2p_core.errors.InputError` naming the limit.
    """

    name: str
    media_type: str
    suffix: str

    def render(
        self,
        design: BrickDesign,
        *,
        view: str = "iso",
        size: int = 512,
        scores: Sequence[float] | None = None,
        highlight: int | None = None,
        order: Sequence[int] | None = None,
    ) -> bytes: ...


@runtime_checkable
class Sequencer(Protocol):
    """``p2p.sequencers``: a physically executable assembly order, or why there is none.

    Optional: ``quick_check(seconds, place_up_min_layer) -> Sequencer``, the same rules
    (or stricter: no press from below under that layer) with a shorter
    search, which generators use for their quick check while they make a design.
    """

    name: str

    def sequence(
        self, design: BrickDesign, stability: StabilityChecker, seed: int
    ) -> AssemblySequence: ...


@runtime_checkable
class Repairer(Protocol):
    """``p2p.repairers``: edit a design the sequencer finds no order for until it finds one.

    The sequencer and the checker are injected and judge every edit; the report carries the
    design the order is for (the original when no edit helped), every edit, and why not.
    A repairer never writes over its input.
    """

    name: str

    def repair(self, design: BrickDesign, sequencer: Sequencer, stability: StabilityChecker,
               seed: int, inventory: Inventory = ...) -> RepairReport: ...


@runtime_checkable
class Allocator(Protocol):
    """``p2p.allocators``: assign arms, grasps and supply bricks to each assembly step.

    ``avoid``: choices motion planning failed on in an earlier allocation of the same
    sequence (each with the failure); the plan must not make them again and should record
    them in ``TaskPlan.avoided``. An allocator that cannot honour one returns the same
    choice, and the re-allocation loop stops there
    (:func:`p2p_core.robotics.allocation.avoid.move_or_reallocate`).
    """

    name: str

    def allocate(self, design: BrickDesign, sequence: AssemblySequence,
                 avoid: tuple[AvoidedChoice, ...] = ()) -> TaskPlan: ...


@runtime_checkable
class WorldQueries(Protocol):
    """What both motion stages ask of the collision world (see :class:`CollisionWorld`).

    A world holds the cell (arms, plate, table) and one :class:`~p2p_core.contract_types.
    Scene` at a time (:meth:`set_scene`): the bricks on the plate as boxes, the box each arm
    holds (it moves with the tool), where every arm stands, and per arm the keys its tool
    and held brick may touch (a skill's contact set, e.g. the brick being pressed and its
    neighbours: these pairs are not checked at all). Everything else is checked with a
    clearance margin:

    - ``scene_margin_m``: arm links and held bricks against the plate, table, bricks on the
      plate and the arm's own non-adjacent links;
    - ``arm_margin_m``: one arm (with its held brick) against another.

    ``valid_many(arm, qs)``: per row of ``qs``, whether ``arm`` there keeps both margins
    against the scene and the other arms at the scene's ``arm_q`` (``others=False``: against
    the scene only). ``valid_edge``: whether the straight joint-space motion keeps them at
    every sample ``resolution_m`` apart (displacement of any point). ``lever_arms``: per
    joint, an upper bound (m per rad) on how fast any point of the arm (and anything it may
    hold) moves, for any configuration. ``body_points``: corners ``(N, P, 3)`` of boxes
    around every collision body (held brick included) at each configuration; between two
    configurations no point of the arm moves farther than the farthest-moving corner.
    """

    arm_margin_m: float

    def set_scene(self, scene: Scene) -> None: ...

    def tool_pose(self, arm: int, q: Joints) -> Array: ...

    def valid_many(self, arm: int, qs: Array, others: bool = True) -> Array: ...

    def valid_edge(self, arm: int, q0: Joints, q1: Joints, others: bool = True) -> bool:
        """Whether the straight motion is free, without locating its first invalid sample
        (what a planner's edge check needs)."""
        ...

    def lever_arms(self, arm: int) -> Array: ...

    def body_points(self, arm: int, qs: Array) -> Array: ...


@runtime_checkable
class PlannerWorld(WorldQueries, Protocol):
    """The world as a :class:`MotionPlanner` sees it: the queries both stages share, plus
    the arms' joints and limits and single-configuration and single-motion checks.

    ``name`` is the cell's name (a planner refuses a world of another cell than its task
    plan's). ``valid(arm, q)``: ``arm`` at ``q`` keeps both margins. ``valid_motion``: the
    straight motion keeps them at every sample ``resolution_m`` apart, so the whole motion
    keeps at least the margin less half the resolution; it also says where the first
    invalid sample is.
    """

    name: str
    scene_margin_m: float
    resolution_m: float

    def joint_names(self, arm: int) -> tuple[str, ...]: ...

    def joint_limits(self, arm: int) -> tuple[Array, Array, Array]:
        """Lower, upper (rad) and velocity (rad/s) limits per joint."""
        ...

    def valid(self, arm: int, q: Joints) -> bool: ...

    def valid_motion(self, arm: int, q0: Joints, q1: Joints,
                     others: bool = True) -> tuple[bool, float]:
        """Whether the straight motion is valid, and the path fraction of the first invalid
        sample (1.0 when valid). ``others=False`` leaves the other arms out."""
        ...


@runtime_checkable
class SchedulerWorld(WorldQueries, Protocol):
    """The world as a :class:`PlanScheduler` sees it: the queries both stages share, plus
    the arm-to-arm pair checks and broad-phase boxes it builds the plan graph's edges from.

    ``valid_pairs(qa, qb)``: arms 0 and 1 at rows of ``qa``/``qb`` with the scene's held
    bricks, arm-to-arm only (no scene), with ``margin_m`` (default ``arm_margin_m``).
    ``link_boxes``: conservative axis-aligned boxes ``[xmin, ymin, zmin, xmax, ymax, zmax]``
    of every collision body of the arm (held brick included) for broad-phase culling.
    """

    def valid_pairs(self, qa: Array, qb: Array, margin_m: float | None = None) -> Array: ...

    def link_boxes(self, arm: int, qs: Array) -> Array: ...


@runtime_checkable
class CollisionWorld(PlannerWorld, SchedulerWorld, Protocol):
    """The geometry the motion stages plan against; built by a robot backend
    (:meth:`RobotBackend.world`) and injected into planners and schedulers, never imported.

    A backend's world serves both stages: it is a :class:`PlannerWorld` and a
    :class:`SchedulerWorld` (the methods are documented there and in
    :class:`WorldQueries`), with ``n_arms`` arms. Planners and schedulers type what they
    receive with their own view, so a world made for one stage alone needs only its view.
    """

    n_arms: int


@runtime_checkable
class MotionPlanner(Protocol):
    """``p2p.motion_planners``: joint-space motions for every skill of a task plan.

    One arm moves at a time (the sequential plan); every motion is checked in ``world``
    (scene updated as bricks are picked, placed and handed over). A step that cannot be
    planned gives ``found=False`` with ``failure`` naming the step and skill, never an
    exception. A fixed ``seed`` gives the same plan. A transit that takes an arm to its home
    configuration has ``goal`` :data:`~p2p_core.contract_types.HOME_GOAL`: the scheduler may
    skip such a visit.
    """

    name: str

    def plan(self, design: BrickDesign, task_plan: TaskPlan, world: PlannerWorld,
             seed: int) -> MotionPlan: ...


@runtime_checkable
class PlanScheduler(Protocol):
    """``p2p.schedulers``: the temporal plan graph of a motion plan, and its schedule.

    ``world`` answers the pair checks between the two arms' configurations. Transits whose
    ``goal`` is :data:`~p2p_core.contract_types.HOME_GOAL` are home visits the schedule may
    skip where the arm need not go home.
    """

    name: str

    def build(self, task_plan: TaskPlan, motion_plan: MotionPlan,
              world: SchedulerWorld) -> TemporalPlanGraph: ...


@runtime_checkable
class RobotBackend(Protocol):
    """``p2p.robots``: the cell's collision world, and executing (or exporting) a plan."""

    name: str

    def world(self, design: BrickDesign) -> CollisionWorld:
        """A collision world of the backend's cell for scenes of ``design``."""
        ...

    def execute(
        self, design: BrickDesign, motion_plan: MotionPlan, tpg: TemporalPlanGraph, seed: int
    ) -> ExecutionReport:
        """Run (or export) the plan: each arm's segments in order, each when the graph's
        edges allow; ``seed`` drives any randomness (failure injection). Expected outcomes
        (a collision, a brick off target, a failure not recovered) are in the report
        (``success=False``), not exceptions."""
        ...


@runtime_checkable
class Recovery(Protocol):
    """``p2p.recovery``: what is done about a failure a perception skill detected.

    A robot backend calls :meth:`recover` when detect-pick, -place, -anomaly or -error finds
    a brick that is not where the plan needs it (:class:`~p2p_core.artifacts.execution.
    Detection`: which brick, what is wrong, where it should be). The arm that found it is
    blocked, and everything in the plan graph that waits on that arm waits too, for
    ``delay_s``; then, when ``fixed``, the backend puts the brick where ``detection.expected``
    says (at its target, in the tool, in the supply) and execution goes on without a restart.
    ``fixed=False`` leaves the brick as it is (the run cannot succeed). Deterministic for a
    given ``seed``.
    """

    name: str

    def recover(self, detection: Detection, seed: int) -> RecoveryAction: ...
