"""``p2p.schedulers`` plugin ``tpg``: the temporal plan graph of a sequential motion plan.

All the algorithm lives in :mod:`p2p_core.tpg` (numpy only); this class maps its params and
passes the injected collision world through.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from p2p_core.artifacts import MotionPlan, TaskPlan, TemporalPlanGraph
from p2p_core.protocols import SchedulerWorld
from p2p_core.tpg import HomeSkipOptions, ShortcutOptions, TPGOptions, build_tpg


class TpgParams(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    clearance_m: float = Field(default=0.004, ge=0, description="least distance kept between "
                               "the arms wherever they move at the same time; the graph's "
                               "margin adds twice the motion plan's sample spacing")
    shortcuts: bool = Field(default=True, description="straighten planned moves on the "
                            "critical path where that is collision-free and faster")
    shortcut_tries: int = Field(default=20, ge=0, description="critical-path moves tried")
    min_gain_s: float = Field(default=0.05, ge=0, description="smallest makespan gain kept")
    skip_homes: bool = Field(default=True, description="let an arm go straight to its next "
                             "skill where its home visit is not needed (the rewritten "
                             "sequential plan checked against the scene and the other arm)")
    home_via_fractions: tuple[float, ...] = Field(
        default=(0.1, 0.2, 0.3, 0.5, 0.75), description="ways through a point this far "
        "along the home transit's path (the arm stops there), for where the straight way is "
        "blocked; the fastest that passes the checks is taken")
    workers: int = Field(default=2, ge=1, description="processes finding the collision "
                         "edges: each arm's segments fall into runs that can be searched "
                         "apart, and with 2 a forked process takes its share (the same "
                         "graph; 1 searches them one after the other)")


class TpgScheduler:
    """Implements :class:`p2p_core.protocols.PlanScheduler`."""

    name = "tpg"
    Params = TpgParams

    def __init__(self, params: TpgParams | None = None):
        self.params = params or TpgParams()

    def options(self) -> TPGOptions:
        p = self.params
        return TPGOptions(
            clearance_m=p.clearance_m,
            shortcuts=ShortcutOptions(enabled=p.shortcuts, max_tries=p.shortcut_tries,
                                      min_gain_s=p.min_gain_s),
            home_skips=HomeSkipOptions(enabled=p.skip_homes,
                                       via_fractions=p.home_via_fractions,
                                       min_gain_s=p.min_gain_s),
            scheduler=self.name,
            workers=p.workers,
        )

    def build(self, task_plan: TaskPlan, motion_plan: MotionPlan,
              world: SchedulerWorld) -> TemporalPlanGraph:
        return build_tpg(task_plan, motion_plan, world, self.options())


__all__ = ["TpgParams", "TpgScheduler"]
