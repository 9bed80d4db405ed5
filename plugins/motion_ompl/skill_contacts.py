"""What each skill may touch and what it changes in the scene, keyed by skill name.

- ``pick``: its supply brick (or the relay's, for a relay pick) may touch its tool and be
  held; it attaches at ``down`` (becoming the design brick it is for); a station's slot is
  refilled at the skill's last waypoint;
- ``place_down`` / ``place_up`` (and a relay's ``handover``/``relay_put``): the brick's
  neighbours, and the supporting arm's tool; it detaches at ``down`` / ``up``;
- ``handover``: the giver's and the receiver's tools and held bricks may touch; the brick
  moves to the receiver's tool at the giver's ``down``;
- ``support_top`` / ``support_bottom``: the design brick the tool rests on.
"""

from __future__ import annotations

import numpy as np

from p2p_core.artifacts.taskplan import SkillCall
from p2p_core.motion.geometry import (
    design_footprint,
    design_key,
    held_contacts,
    relay_footprint,
    supply_footprint,
    supply_key,
    tool_contacts,
)
from p2p_core.motion.scene import arm_part
from p2p_core.robotics.skill_sets import SUPPORT_SKILLS
from p2p_core.robotics.spatial import Array
from p2p_plugins.motion_ompl.context import Contacts, Event, PlanContext
from p2p_plugins.motion_ompl.failures import PlanFailure

Footprint = tuple[int, int, int, int, int]


def joined(*events: Event | None) -> Event | None:
    """One event callback running the given ones in order (None when there are none)."""
    present = [e for e in events if e is not None]
    if not present:
        return None
    if len(present) == 1:
        return present[0]
    return lambda a, q: [event for e in present for event in e(a, q)]


class SkillContacts:
    def __init__(self, context: PlanContext):
        self.context = context
        self.rules = {
            "pick": self._pick, "place_down": self._place, "place_up": self._place,
            "handover": self._handover,
            **dict.fromkeys(SUPPORT_SKILLS, self._support),
        }

    def of(self, call: SkillCall, qs: list[Array]) -> Contacts:
        """``call``'s contacts and scene events, its waypoints at joints ``qs``."""
        rule = self.rules.get(call.skill)
        return rule(call, qs) if rule is not None else Contacts()

    def _pick(self, call: SkillCall, _: list[Array]) -> Contacts:
        context = self.context
        plan, design, tracker, world = context.plan, context.design, context.tracker, \
            context.world
        brick = self._brick(call)
        if call.role == "relay_pick":
            key = design_key(brick, design.bricks[brick])
            footprint = self._relay_footprint(call)
        else:
            key = supply_key(self._supply(call))
            footprint = supply_footprint(plan.supply[self._supply(call)])
        new_key = design_key(brick, design.bricks[brick])
        slot = context.slots.get(key)
        refill = None
        if call.role != "relay_pick" and plan.supply[self._supply(call)].station and slot:
            refill = lambda a, q: [tracker.restock(a, slot)]  # noqa: E731
        others = context.others
        return Contacts(
            tool_contacts(key, footprint, others), held_contacts(key, footprint, others),
            lambda a, q: [tracker.attach(a, key, new_key, world.tool_pose(a, q))],
            "down", finish=refill)

    def _place(self, call: SkillCall, _: list[Array]) -> Contacts:
        context = self.context
        brick = self._brick(call)
        key = design_key(brick, context.design.bricks[brick])
        footprint = (self._relay_footprint(call) if call.role == "relay_put"
                     else design_footprint(context.design.bricks[brick], context.offset))
        down = call.skill != "place_up"
        partner = self._supporter(call)
        others, tracker, world = context.others, context.tracker, context.world
        return Contacts(
            tool_contacts(key, footprint, others) | partner,
            held_contacts(key, footprint, others, pressed_down=down) | partner,
            lambda a, q: [tracker.detach(a, world.tool_pose(a, q))],
            "down" if down else "up", partner)

    def _handover(self, call: SkillCall, qs: list[Array]) -> Contacts:
        if call.role == "relay_put":  # a relay's put is a place onto the relay
            return self._place(call, qs)
        if call.role == "give":
            return self._give(call)
        if call.role == "receive":
            giver = self._partner(call, "give")
            parts = frozenset({arm_part(giver, "tool"), arm_part(giver, "held")})
            return Contacts(parts, parts)
        return Contacts()

    def _give(self, call: SkillCall) -> Contacts:
        context = self.context
        receiver = self._partner(call, "receive")
        parts = frozenset({arm_part(receiver, "tool"), arm_part(receiver, "held")})
        tracker, world = context.tracker, context.world
        return Contacts(parts, parts, lambda a, q: [tracker.handover(
            a, receiver, world.tool_pose(a, q),
            world.tool_pose(receiver, context.q[receiver]))], "down")

    def _support(self, call: SkillCall, qs: list[Array]) -> Contacts:
        key, footprint = self._brick_under_tool(call.arm, qs[-1],
                                                top=call.skill == "support_top")
        return Contacts(tool_contacts(key, footprint, self.context.others))

    # -- what a call names -----------------------------------------------------------------

    def _supporter(self, call: SkillCall) -> frozenset[str]:
        """The supporting arm's tool holds the structure right at the brick being pressed:
        the press may touch it."""
        for step in self.context.plan.steps:
            if step.step == call.step and step.support_arm is not None:
                if call.role == "relay_put" or step.support_arm == call.arm:
                    return frozenset()
                return frozenset({arm_part(step.support_arm, "tool"),
                                  arm_part(step.support_arm, "held")})
        return frozenset()

    def _brick(self, call: SkillCall) -> int:
        if call.brick is None:
            raise PlanFailure("failed", "the skill names no brick")
        return call.brick

    def _supply(self, call: SkillCall) -> int:
        if call.supply is None or not 0 <= call.supply < len(self.context.plan.supply):
            raise PlanFailure("failed", "the pick names no supply brick of the task plan")
        return call.supply

    def _relay_footprint(self, call: SkillCall) -> Footprint:
        relay = self.context.cell.spec.relay
        if relay is None:
            raise PlanFailure("failed", "the task plan uses a relay but the cell has none")
        return relay_footprint(relay, self.context.design.bricks[self._brick(call)])

    def _partner(self, call: SkillCall, role: str) -> int:
        for other in self.context.plan.skills:
            if other.step == call.step and other.skill == "handover" and other.role == role:
                return other.arm
        raise PlanFailure("failed", f"the handover has no '{role}' side in step {call.step}")

    def _brick_under_tool(self, arm: int, q: Array, top: bool) -> tuple[str, Footprint]:
        """The design brick whose top (or bottom) face the tool centre point rests on: a
        placed brick, or the brick this step is about to place (a support from below holds
        the new brick's overhang while it is pressed)."""
        context = self.context
        point = context.world.tool_pose(arm, q)[:3, 3]
        for index, brick in enumerate(context.design.bricks):
            box = context.design_box(index)
            local = np.linalg.solve(box.pose, np.append(point, 1.0))[:3]
            half = np.asarray(box.size) / 2.0 + np.array([1e-3, 1e-3, 2e-3])
            if np.all(np.abs(local) <= half):
                return box.key, design_footprint(brick, context.offset)
        face = "top" if top else "bottom"
        raise PlanFailure("invalid_goal", f"the support's tool rests on no design brick "
                          f"({face} face at {np.round(point, 4).tolist()})")
