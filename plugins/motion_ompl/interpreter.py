"""One skill call at a time, by its skill's name.

- a dwell skill (the perception checks, a wait) stands the arm still for its dwell time;
- a skill with waypoints: a support the arm ended in is backed out of first (*retreat*),
  the other arm makes way if it stands in this skill's path, a *transit* goes to the first
  waypoint (or a clear pose before it), a pick at a station waits for its restock, then
  straight *contact* moves go through the waypoints with the skill's contacts allowed and
  its scene events at their waypoints; a support stays where it pressed, the other skills
  leave through a clear pose where their last waypoint is within the margins.
"""

from __future__ import annotations

from collections.abc import Callable

from p2p_core.artifacts.taskplan import SkillCall
from p2p_core.motion.geometry import supply_key
from p2p_core.robotics.skill_sets import DWELL_SKILLS, SUPPORT_SKILLS
from p2p_plugins.motion_ompl.clearance import Clearance
from p2p_plugins.motion_ompl.contact_moves import ContactMoves
from p2p_plugins.motion_ompl.context import PlanContext, Trail
from p2p_plugins.motion_ompl.failures import PlanFailure
from p2p_plugins.motion_ompl.segments import SegmentBuilder
from p2p_plugins.motion_ompl.skill_contacts import SkillContacts, joined
from p2p_plugins.motion_ompl.transit import Transit
from p2p_plugins.motion_ompl.waypoints import waypoint_joints


class SkillInterpreter:
    def __init__(self, context: PlanContext, segments: SegmentBuilder, transit: Transit,
                 contact_moves: ContactMoves, clearance: Clearance, contacts: SkillContacts):
        self.context, self.segments, self.transit = context, segments, transit
        self.contact_moves, self.clearance, self.contacts = contact_moves, clearance, contacts
        # skill name -> how it runs; any other skill moves through its waypoints, if any
        self.handlers: dict[str, Callable[[SkillCall], None]] = dict.fromkeys(
            DWELL_SKILLS, self._dwell_skill)

    def run(self, call: SkillCall) -> None:
        """Plan ``call`` from where the plan stands; raises :class:`PlanFailure`."""
        try:
            self.handlers.get(call.skill, self._waypoint_skill)(call)
        finally:
            self.context.last_call[call.arm] = call

    def _dwell_skill(self, call: SkillCall) -> None:
        self.dwell(call, self.context.settings.dwell_s.get(call.skill, 0.0))

    def _waypoint_skill(self, call: SkillCall) -> None:
        if not call.waypoints:
            return
        context, clearance = self.context, self.clearance
        names = [w.name for w in call.waypoints]
        qs = waypoint_joints(context.cell, call, context.q[call.arm])
        contacts = self.contacts.of(call, qs)
        self._retreat(call)
        clearance.make_way(call, qs, contacts)
        qs, names = clearance.clear_entry(call, qs, names, contacts)
        self.transit.move(call, qs[0], names[0], contacts.arms)
        self._await_restock(call)
        for k in range(1, len(qs)):
            event = joined(contacts.event if names[k] == contacts.event_at else None,
                           contacts.finish if k == len(qs) - 1 else None)
            self.contact_moves.move(call, "contact", qs[k - 1], qs[k],
                                    names=(names[k - 1], names[k]), contacts=contacts,
                                    event=event)
        if call.skill in SUPPORT_SKILLS:
            context.trails[call.arm] = Trail(names[::-1], qs[::-1], contacts, call.skill)
        else:
            clearance.clear_exit(call, names[-1], contacts)

    def dwell(self, call: SkillCall, duration: float, message: str = "") -> None:
        if duration <= 0 or self.context.settings.probe:
            return
        self.segments.add_dwell(call, duration, message)

    def _await_restock(self, call: SkillCall) -> None:
        """A station slot is refilled by an operator within ``restock_s`` of the pick that
        emptied it: the arm waits above the slot for what is left of that time. The wait is
        measured on the arm's own time, which a schedule of the graph can only stretch (one
        arm picks each station), so every schedule keeps it too."""
        if call.skill != "pick" or call.role == "relay_pick" or call.supply is None:
            return
        brick = self.context.plan.supply[call.supply]
        since = self.segments.restocked_at.get(supply_key(call.supply))
        if not brick.station or since is None:
            return
        left = brick.restock_s - (self.segments.arm_time[call.arm] - since)
        self.dwell(call, left, f"waits {left:.2f} s for the operator to restock station "
                   f"{call.supply}")

    def _retreat(self, call: SkillCall) -> None:
        """Back out of the support this arm ended its last skill in, along its waypoints."""
        trail = self.context.trails[call.arm]
        if trail is None:
            return
        self.context.trails[call.arm] = None
        for k in range(1, len(trail.qs)):
            self.contact_moves.move(call, "retreat", trail.qs[k - 1], trail.qs[k],
                                    names=(trail.names[k - 1], trail.names[k]),
                                    contacts=trail.contacts)
        self.clearance.clear_exit(call, trail.names[-1], trail.contacts, "retreat",
                                  trail.skill)

    def as_if_done(self, call: SkillCall) -> bool:
        """Leave the arm and the scene as the failed skill would have (its last waypoint,
        its scene event, its hold), so the probe can judge the skills after it; False
        where even that is unknown (no joints for its waypoints)."""
        if not call.waypoints:
            return True
        context = self.context
        try:
            qs = waypoint_joints(context.cell, call, context.q[call.arm])
        except PlanFailure:
            return False
        contacts = self.contacts.of(call, qs)
        names = [w.name for w in call.waypoints]
        context.trails[call.arm] = None
        at = names.index(contacts.event_at) if contacts.event_at in names else len(names) - 1
        for event, k in ((contacts.event, at), (contacts.finish, len(names) - 1)):
            if event is not None and (call.id, names[k]) not in context.fired:
                event(call.arm, qs[k])
                context.fired.add((call.id, names[k]))
        context.q[call.arm] = qs[-1]
        if call.skill in SUPPORT_SKILLS:
            context.trails[call.arm] = Trail(names[::-1], qs[::-1], contacts, call.skill)
        return True
