"""Walking skill calls in order: planning them, or replaying them as a probe.

A probe walks the calls' waypoints, contact moves and scene events but plans no free move
and times nothing; it leaves the arms and the scene as planning the calls would (a part of
the plan starts from the probe's walk of the calls before it, :mod:`.parts`).
"""

from __future__ import annotations

from dataclasses import replace

from p2p_core.artifacts.motion import SkillFailure
from p2p_core.artifacts.taskplan import SkillCall
from p2p_plugins.motion_ompl.context import PlanContext
from p2p_plugins.motion_ompl.failures import PlanFailure, skill_failure
from p2p_plugins.motion_ompl.interpreter import SkillInterpreter


def walk(context: PlanContext, interpreter: SkillInterpreter, calls: list[SkillCall],
         past_failures: bool = True) -> list[SkillFailure]:
    """Plan ``calls`` in order, up to the first failure; ``past_failures``: a probe goes on
    past a failing call (as if it had worked) and reports every one."""
    failures: list[SkillFailure] = []
    for call in calls:
        try:
            context.check_time()
            interpreter.run(call)
        except PlanFailure as failure:
            failures.append(skill_failure(context.plan, call, failure))
            if not (past_failures and context.settings.probe) or \
                    failure.status == "timeout" or not interpreter.as_if_done(call):
                break
    return failures


def replay(context: PlanContext, interpreter: SkillInterpreter, calls: list[SkillCall]
           ) -> list[SkillFailure]:
    """Walk ``calls`` as a probe, stopping at the first failing one (which happens only
    where an earlier part fails too: the plan checks all that a probe does)."""
    settings = context.settings
    context.settings = replace(settings, probe=True)
    try:
        return walk(context, interpreter, calls, past_failures=False)
    finally:
        context.settings = settings
