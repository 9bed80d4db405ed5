"""``p2p.robots`` plugin ``pybullet``: the workcell as a pybullet collision world.

:class:`PybulletBackend` builds a :class:`~.world.PybulletWorld` (implements
:class:`p2p_core.protocols.CollisionWorld`) of the run's workcell, handed to
:meth:`~PybulletBackend.world` and :meth:`~PybulletBackend.execute` as ``workcell=`` (the
config's ``workcell:`` section, :mod:`p2p_core.robotics.run_workcell`), and executes plans in
a digital twin of it (see :mod:`.execution` and ``docs/twin.md``). Called without one, it
reads its own cell (``params.cell``, deprecated, else the default cell shipped with p2p).
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from p2p_core import registry
from p2p_core.artifacts import ExecutionReport, MotionPlan, TemporalPlanGraph
from p2p_core.bricks import BrickDesign
from p2p_core.robotics.cell import Workcell
from p2p_core.robotics.cell_files import resolve_cell
from p2p_core.robotics.run_workcell import check_same_cell
from p2p_plugins.robot_pybullet.execution import execute_plan
from p2p_plugins.robot_pybullet.settings import ExecutionParams
from p2p_plugins.robot_pybullet.world import PybulletWorld


class PybulletParams(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    cell: str | None = Field(default=None, description="deprecated: set the run's "
                             "workcell.cell instead; used only when no workcell is handed "
                             "in (a cell YAML path, or a shipped cell's name)")
    scene_margin_m: float = Field(default=0.004, ge=0, description="clearance of arm links "
                                  "and held bricks from plate, table, bricks, own links")
    arm_margin_m: float = Field(default=0.004, ge=0, description="clearance between arms")
    resolution_m: float = Field(default=0.004, gt=0, description="largest displacement of "
                                "any point of the arm between two checked samples")
    execution: ExecutionParams = Field(default_factory=ExecutionParams,
                                       description="the digital twin (execute)")


class PybulletBackend:
    """Implements :class:`p2p_core.protocols.RobotBackend`."""

    name = "pybullet"
    Params = PybulletParams

    def __init__(self, params: PybulletParams | None = None):
        self.params = params or PybulletParams()
        self._cell: Workcell | None = None
        self._world: PybulletWorld | None = None

    @property
    def cell(self) -> Workcell:
        """The cell of this backend: the last one handed in, else its own (read once)."""
        if self._cell is None:
            self._cell = Workcell.load(resolve_cell(self.params.cell))
        return self._cell

    def use_cell(self, workcell: Workcell | None) -> Workcell:
        """Work in ``workcell`` from now on (the run's; None: keep the current cell); the
        world is rebuilt only when the cell changes."""
        if workcell is not None and workcell is not self._cell:
            check_same_cell("robot pybullet", self.params.cell, workcell)
            self._cell, self._world = workcell, None
        return self.cell

    def world(self, design: BrickDesign, *, workcell: Workcell | None = None) -> PybulletWorld:
        """The cell's collision world; one per backend, reused (scenes replace each other),
        since loading the robots costs more than a scene change. ``design`` is not needed
        to build it: every scene brings its own boxes."""
        cell = self.use_cell(workcell)
        if self._world is None:
            p = self.params
            self._world = PybulletWorld(cell, scene_margin_m=p.scene_margin_m,
                                        arm_margin_m=p.arm_margin_m,
                                        resolution_m=p.resolution_m)
        return self._world

    def execute(self, design: BrickDesign, motion_plan: MotionPlan, tpg: TemporalPlanGraph,
                seed: int, *, workcell: Workcell | None = None) -> ExecutionReport:
        """Execute the plan in the digital twin (:mod:`.execution`); the recovery plugin is
        the one named in ``params.execution.recovery`` (group ``p2p.recovery``)."""
        choice = self.params.execution.recovery
        recovery = registry.create("recovery", choice.name, choice.params)
        report: ExecutionReport = execute_plan(self.use_cell(workcell), design, motion_plan,
                                               tpg, seed,
                                               self.params.execution, recovery,
                                               backend=self.name)
        return report


__all__ = ["ExecutionParams", "PybulletBackend", "PybulletParams", "PybulletWorld"]
