"""The skills of a task plan that every stage reads alike, each set named once.

The allocator writes these skills, the motion planner moves through them and the twin
executes and checks them; each reads the same sets from here, so a new perception check or
support skill is added in one place.
"""

from __future__ import annotations

from p2p_core.artifacts.taskplan import SkillName

# Checks a camera makes while the arm stands still: a dwell in the motion plan, a count and
# a verdict in the twin's report (in this order).
PERCEPTION_SKILLS: tuple[SkillName, ...] = (
    "detect_pick", "detect_place", "detect_anomaly", "detect_error")
# Skills where the arm only stands (for its dwell time): the perception checks and a wait.
DWELL_SKILLS: tuple[SkillName, ...] = (*PERCEPTION_SKILLS, "wait")
# An arm pressing on the structure to hold it while the other presses a brick in; it stays
# there after the skill and backs out along its own waypoints before it moves on.
SUPPORT_SKILLS: tuple[SkillName, ...] = ("support_top", "support_bottom")
# Skills whose tool comes down onto its contact from above (the others come up from under a
# brick): a clear pose for them lies straight above.
FROM_ABOVE_SKILLS: tuple[SkillName, ...] = ("pick", "place_down", "handover", "support_top")
