"""Room for a skill: the other arm making way, and clear poses at a skill's entry and exit
where its first or last waypoint lies within the margins."""

from __future__ import annotations

import numpy as np

from p2p_core.artifacts.motion import SegmentKind
from p2p_core.artifacts.taskplan import SkillCall
from p2p_core.contract_types import HOME_GOAL
from p2p_core.robotics.skill_sets import FROM_ABOVE_SKILLS
from p2p_core.robotics.spatial import Array
from p2p_plugins.motion_ompl.contact_moves import ContactMoves
from p2p_plugins.motion_ompl.context import Contacts, PlanContext
from p2p_plugins.motion_ompl.tool_moves import ToolMoves
from p2p_plugins.motion_ompl.transit import Transit


class Clearance:
    def __init__(self, context: PlanContext, moves: ToolMoves, contact_moves: ContactMoves,
                 transit: Transit):
        self.context, self.moves = context, moves
        self.contact_moves, self.transit = contact_moves, transit

    def make_way(self, call: SkillCall, qs: list[Array], contacts: Contacts) -> None:
        """The other arm, idle where its last skill left it, may stand where this skill must
        go (the supply bands are near the build area, and the sensors are 116 mm across):
        then it first goes home, holding what it holds, as part of its last skill."""
        context = self.context
        arm = call.arm
        for other in range(context.n_arms):
            previous = context.last_call[other]
            if other == arm or previous is None or context.trails[other] is not None:
                continue
            home = context.home(other)
            if np.allclose(context.q[other], home):
                continue
            context.set_scene(arm, contacts)
            stack = np.stack(qs)
            if context.world.valid_many(arm, stack).all():
                continue
            if not context.clear_but_for_arms(arm, stack):
                continue  # something else is in the way: the skill's own checks say what
            # named HOME_GOAL: a scheduler may let the arm go past such a visit
            self.transit.move(previous, home, HOME_GOAL, frozenset(), message="makes way "
                              f"for skill {call.id} of arm {context.plan.arms[arm]}")

    def clear_entry(self, call: SkillCall, qs: list[Array], names: list[str],
                    contacts: Contacts) -> tuple[list[Array], list[str]]:
        """The free transit ends at the skill's first waypoint, which keeps the full margins.
        A fixed approach offset can leave it within them: a brick pressed down beside a
        neighbour one layer up (the held brick passes 1 mm over that neighbour's top), or a
        level tool backed out from under a brick so far that the arm folds into itself.
        From above, the transit then ends at a ``clear`` pose straight above the approach,
        and a straight move with the skill's contacts allowed goes down into it; from below,
        the approach moves nearer the next waypoint."""
        if call.role == "receive" or len(qs) < 2:
            return qs, names
        context = self.context
        context.set_free_scene(call.arm, contacts.arms)
        if context.world.valid(call.arm, qs[0]):
            return qs, names
        if call.skill in FROM_ABOVE_SKILLS:
            q = self.moves.free_pose(call.arm, qs[0], self.moves.lifts())
            return ([q, *qs], ["clear", *names]) if q is not None else (qs, names)
        robot = context.cell.arms[call.arm]
        toward = robot.fk_world(qs[1])[:3, 3] - robot.fk_world(qs[0])[:3, 3]
        q = self.moves.free_pose(call.arm, qs[0], [toward * f for f in (0.25, 0.5, 0.75)])
        return ([q, *qs[1:]], names) if q is not None else (qs, names)

    def clear_exit(self, call: SkillCall, last: str, contacts: Contacts,
                   kind: SegmentKind = "contact", skill: str | None = None) -> None:
        """Likewise out of a skill: where its last waypoint is within the margins, the tool
        first moves straight out, contacts allowed, to a pose that keeps them: up from a
        skill from above; back along its axis and down from under a brick. (Also after a
        support's retreat, ``skill`` naming the support: a brick pressed while it held may
        now stand within the margins of its approach.)"""
        context = self.context
        arm = call.arm
        if call.role == "receive":
            return
        q = context.q[arm]
        context.set_free_scene(arm, contacts.arms)
        if context.world.valid(arm, q):
            return
        if (skill or call.skill) in FROM_ABOVE_SKILLS:
            moves = self.moves.lifts()
        else:
            # back along its axis and down; or, where backing out would fold the arm into
            # itself, straight down first (the layer under a brick pressed up is empty)
            axis = context.cell.arms[arm].fk_world(q)[:3, 2]
            lifts = context.settings.entry_lifts_m
            moves = [-axis * d + np.array([0.0, 0.0, -d / 2]) for d in lifts]
            moves += [np.array([0.0, 0.0, -d]) for d in lifts]
            moves += [-axis * d for d in lifts]
        out = self._exit_pose(arm, q, moves, contacts)
        if out is not None:
            self.contact_moves.move(call, kind, q, out, names=(last, "clear"),
                                    contacts=contacts)

    def _exit_pose(self, arm: int, q: Array, moves: list[Array], contacts: Contacts
                   ) -> Array | None:
        """The first of :meth:`.ToolMoves.free_poses` that a straight move from ``q``
        reaches with the skill's contacts allowed (a brick below may block the way down, not
        the way back); the first free pose where none does, so the move's failure says what
        blocks."""
        context = self.context
        first = None
        for moved in self.moves.free_poses(arm, q, moves):
            first = moved if first is None else first
            context.set_scene(arm, contacts)
            reached = context.world.valid_edge(arm, q, moved)
            context.set_free_scene(arm, contacts.arms)
            if reached:
                return moved
        return first
