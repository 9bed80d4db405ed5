"""How a skill call of the sequential plan fails: the exception that ends it, its report."""

from __future__ import annotations

from p2p_core.artifacts.motion import MotionStatus, SkillFailure
from p2p_core.artifacts.taskplan import SkillCall, TaskPlan


class PlanFailure(Exception):
    """``blocked_by``: the other arm, where it alone is in the way."""

    def __init__(self, status: MotionStatus, reason: str, blocked_by: int | None = None):
        super().__init__(reason)
        self.status, self.reason, self.blocked_by = status, reason, blocked_by


def skill_failure(plan: TaskPlan, call: SkillCall, failure: PlanFailure) -> SkillFailure:
    """The report of ``call``'s failure, its message naming step, skill, role and arm."""
    arm = plan.arms[call.arm]
    message = (f"step {call.step}, skill {call.id} ({call.skill}"
               f"{'/' + call.role if call.role else ''}, arm {arm}): "
               f"{failure.status}: {failure.reason}")
    return SkillFailure(step=call.step, skill=call.id, status=failure.status,
                        message=message, blocked_by=failure.blocked_by)
