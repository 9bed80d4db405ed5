"""The sequential motion plan: every skill call of a task plan, one arm moving at a time.

For each skill call, in id order (the task plan's execution order):

- a perception skill is a dwell where the arm stands;
- a skill with waypoints starts with a *transit* from where the arm is to its first waypoint
  (straight in joint space when that is collision-free, else RRT-Connect), then moves
  straight between its waypoints (*contact* segments) with the skill's contact set allowed;
- an arm that ended a skill pressing on the structure (a support) first backs out along that
  skill's own waypoints (*retreat*) before its next transit.

Scene events: a pick attaches its supply brick at the ``down`` waypoint (it becomes the
design brick it is for), a place (or a relay put) detaches it at ``down``/``up``, a handover
moves it to the receiving arm's tool at the giver's ``down``. Every segment is checked in the
world against the scene of that moment (the other arm standing where it is). The first step
that cannot be planned ends the plan with a status and a message naming step and skill.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from p2p_core.artifacts.motion import (
    MotionPlan,
    MotionSegment,
    MotionStatus,
    Pose,
    SceneEvent,
    SegmentKind,
    SkillFailure,
    Trajectory,
)
from p2p_core.artifacts.taskplan import SkillCall, TaskPlan
from p2p_core.bricks import BrickDesign
from p2p_core.motion.geometry import (
    brick_box,
    design_footprint,
    design_footprints,
    design_key,
    held_contacts,
    relay_footprint,
    supply_footprint,
    supply_footprints,
    supply_key,
    tool_contacts,
)
from p2p_core.motion.scene import Box, SceneTracker, arm_part, box_to_artifact, pose_to_matrix
from p2p_core.motion.timing import displacement_bound, samples_needed, thin_samples
from p2p_core.protocols import CollisionWorld
from p2p_core.robotics.cell import Workcell
from p2p_core.robotics.spatial import Array, pose_errors
from p2p_plugins.motion_ompl.experience import PathLibrary
from p2p_plugins.motion_ompl.rrt import plan_rrt
from p2p_plugins.motion_ompl.timing import (
    Limits,
    TimedPath,
    time_pieces,
    time_straight,
    time_toppra,
)

PERCEPTION = ("detect_pick", "detect_place", "detect_anomaly", "detect_error")
FROM_ABOVE = ("pick", "place_down", "handover", "support_top")
SUPPORTS = ("support_top", "support_bottom")
EVENT_WAYPOINTS = ("down", "up")
WAYPOINT_TOLERANCE_M = 0.001


_UNKNOWN: Any = object()  # a tool move not worked out yet (None: unreachable)


@dataclass(frozen=True)
class Settings:
    velocity_scale: float = 0.5
    contact_speed_scale: float = 0.2
    acceleration_per_velocity: float = 2.0
    dwell_s: dict[str, float] = field(default_factory=lambda: {
        "detect_error": 0.3, "detect_pick": 0.3, "detect_place": 0.3, "detect_anomaly": 0.5,
        "wait": 0.0})
    sample_spacing_m: float = 0.008
    rrt_time_limit_s: float = 2.0
    total_time_limit_s: float = 120.0
    rrt_range_rad: float = 0.6
    simplify: str = "rope"  # rope: reduceVertices + ropeShortcutPath; max: simplifyMax
    timing: str = "auto"  # auto: closed form for straight paths, toppra otherwise
    back_off_m: float = 0.08
    entry_lifts_m: tuple[float, ...] = (0.01, 0.02, 0.03, 0.05, 0.08)
    # A probe checks every skill's waypoints and contact moves, scene events included, but
    # jumps over free moves and times nothing: a failing waypoint shows in a fraction of
    # the full plan's time (the RRT queries), and the allocation can be re-solved without it.
    probe: bool = False


class PlanFailure(Exception):
    """``blocked_by``: the other arm, where it alone is in the way."""

    def __init__(self, status: MotionStatus, reason: str, blocked_by: int | None = None):
        super().__init__(reason)
        self.status, self.reason, self.blocked_by = status, reason, blocked_by


@dataclass(frozen=True)
class _Contacts:
    """What a skill's tool and held brick may touch, and the scene event at a waypoint.
    ``arms``: the other arm's parts the tools may touch from the transit in (a supported
    press: both tools work side by side on the same bricks)."""

    tool: frozenset[str] = frozenset()
    held: frozenset[str] = frozenset()
    event: Callable[[int, Array], list[SceneEvent]] | None = None
    event_at: str = ""
    arms: frozenset[str] = frozenset()
    # at the skill's last waypoint (a station's slot refilled once the tool has left it)
    finish: Callable[[int, Array], list[SceneEvent]] | None = None


@dataclass(frozen=True)
class PartPlan:
    """What one part of a plan gives (:meth:`SequentialPlanner.run_part`): its segments
    (numbered from 0), failures, transits that were planned or straight, collision checks."""

    segments: tuple[MotionSegment, ...]
    failures: tuple[SkillFailure, ...]
    n_planned: int
    n_straight: int
    checks: int


@dataclass
class _Trail:
    """How an arm backs out of a contact it ended in: waypoints in reverse, contact sets."""

    names: list[str]
    qs: list[Array]
    contacts: _Contacts
    skill: str  # the support skill it backs out of


class SequentialPlanner:
    def __init__(self, world: CollisionWorld, plan: TaskPlan, design: BrickDesign,
                 cell: Workcell, settings: Settings, seed: int, planner_name: str,
                 moved_cache: dict[tuple[int, bytes, bytes], Array | None] | None = None,
                 began: float | None = None):
        self.world, self.plan, self.design, self.cell = world, plan, design, cell
        self.settings, self.seed, self.planner_name = settings, seed, planner_name
        self.n_arms = len(plan.arms)
        self.q = [np.asarray(q, dtype=float) for q in plan.home_q_rad]
        offset = plan.plate_offset_studs
        self.offset = offset
        self.others = [*design_footprints(design, offset), *supply_footprints(plan)]
        self.initial = self._initial_boxes()
        # a station's slot as laid out: what each restock puts back, whatever the slot holds
        # now (a pick that failed after its attach still refills it)
        self.slots = {box.key: box for box in self.initial}
        self.tracker = SceneTracker.start(self.n_arms, self.initial)
        self.targets = [self._design_box(i) for i, b in enumerate(design.bricks) if not b.fixed]
        self.segments: list[MotionSegment] = []
        self.trails: list[_Trail | None] = [None] * self.n_arms
        self.limits = [self._limits(a, settings.velocity_scale) for a in range(self.n_arms)]
        self.contact_limits = [self._limits(a, settings.contact_speed_scale)
                               for a in range(self.n_arms)]
        self.queries = 0
        self.n_planned = self.n_straight = self.n_via = self.n_reused = 0
        self.library = PathLibrary()  # this part's planned paths, tried before a new query
        self.first_call = 0  # the part's first skill call (in id order): its RRT seeds
        # the plan's start: one time limit for all its parts
        self.began = time.perf_counter() if began is None else began
        self.calls = {c.id: c for c in plan.skills}
        self.last_call: list[SkillCall | None] = [None] * self.n_arms
        self.fired: set[tuple[int, str]] = set()  # (skill, waypoint) whose events happened
        self.arm_time = [0.0] * self.n_arms  # each arm's own time in the plan so far
        self.restocked_at: dict[str, float] = {}  # station slot -> its arm's time at restock
        # (arm, q, move) -> _moved's answer: the same back-offs and exits recur (a support's
        # way in and out, home's legs; the probe's again in the plan), and each costs an
        # inverse-kinematics solve
        self.moved_cache = {} if moved_cache is None else moved_cache

    # -- set-up -------------------------------------------------------------------------------

    def _limits(self, arm: int, scale: float) -> Limits:
        _, _, velocity = self.world.joint_limits(arm)
        scaled = velocity * scale
        return Limits(scaled, scaled * self.settings.acceleration_per_velocity,
                      self.world.lever_arms(arm))

    def _design_box(self, index: int) -> Box:
        brick = self.design.bricks[index]
        size, where = brick_box(self.cell.spec.plate, design_footprint(brick, self.offset))
        return Box(design_key(index, brick), size, where)

    def _initial_boxes(self) -> list[Box]:
        boxes = [self._design_box(i) for i, b in enumerate(self.design.bricks) if b.fixed]
        for brick in self.plan.supply:
            size, where = brick_box(self.cell.spec.plate, supply_footprint(brick))
            boxes.append(Box(supply_key(brick.id), size, where))
        return boxes

    # -- the plan -----------------------------------------------------------------------------

    def run(self) -> MotionPlan:
        """The plan, or the first failure; a probe goes on past each failing skill as if
        it had worked, and reports every one (``MotionPlan.failures``)."""
        return self.assemble([self.run_part(0, None)])

    def ordered_calls(self) -> list[SkillCall]:
        """The skill calls in execution (id) order."""
        return sorted(self.plan.skills, key=lambda c: c.id)

    def run_part(self, start: int, stop: int | None) -> PartPlan:
        """The calls ``[start, stop)`` planned from where the calls before ``start`` leave
        the arms and the scene: those are walked as a probe walks them (waypoints, contact
        moves, scene events; no free move planned, nothing timed), which leaves the same
        state as planning them would. The part's path library starts empty."""
        calls = self.ordered_calls()
        failures = self._replay(calls[:start]) if start else []
        checks = int(getattr(self.world, "checks", 0))
        self.first_call = start
        if not failures:
            failures = self._run_calls(calls[start:stop])
        return PartPlan(tuple(self.segments), tuple(failures), self.n_planned + self.n_via
                        + self.n_reused, self.n_straight,
                        int(getattr(self.world, "checks", 0)) - checks)

    def _replay(self, calls: list[SkillCall]) -> list[SkillFailure]:
        """Walk ``calls`` as a probe, stopping at the first failing one (which happens only
        where an earlier part fails too: the plan checks all that a probe does)."""
        settings = self.settings
        self.settings = replace(settings, probe=True)
        try:
            return self._run_calls(calls, past_failures=False)
        finally:
            self.settings = settings

    def _run_calls(self, calls: list[SkillCall], past_failures: bool = True
                   ) -> list[SkillFailure]:
        """``past_failures``: a probe goes on past a failing call (as if it had worked)."""
        failures: list[SkillFailure] = []
        for call in calls:
            try:
                self._check_time()
                self._skill(call)
            except PlanFailure as failure:
                failures.append(self._failure(call, failure))
                if not (past_failures and self.settings.probe) or \
                        failure.status == "timeout" or not self._as_if_done(call):
                    break
        return failures

    def assemble(self, parts: list[PartPlan]) -> MotionPlan:
        """One motion plan of parts planned in order: up to and including the first part
        that fails (its first failure is the plan's)."""
        segments: list[MotionSegment] = []
        failures: tuple[SkillFailure, ...] = ()
        planned = straight = checks = 0
        for part in parts:
            segments += [s.model_copy(update={"index": len(segments) + s.index})
                         for s in part.segments] if segments else part.segments
            planned, straight = planned + part.n_planned, straight + part.n_straight
            checks += part.checks
            if part.failures:
                failures = part.failures
                break
        if not failures:
            return self._result(True, segments, planned, straight, checks)
        first = failures[0]
        return self._result(False, segments, planned, straight, checks,
                            failure=first.message, failed_step=first.step,
                            failed_skill=first.skill, failed_status=first.status,
                            failures=failures)

    def _failure(self, call: SkillCall, failure: PlanFailure) -> SkillFailure:
        arm = self.plan.arms[call.arm]
        message = (f"step {call.step}, skill {call.id} ({call.skill}"
                   f"{'/' + call.role if call.role else ''}, arm {arm}): "
                   f"{failure.status}: {failure.reason}")
        return SkillFailure(step=call.step, skill=call.id, status=failure.status,
                            message=message, blocked_by=failure.blocked_by)

    def _as_if_done(self, call: SkillCall) -> bool:
        """Leave the arm and the scene as the failed skill would have (its last waypoint,
        its scene event, its hold), so the probe can judge the skills after it; False
        where even that is unknown (no joints for its waypoints)."""
        if not call.waypoints:
            return True
        try:
            qs = self._waypoint_joints(call)
        except PlanFailure:
            return False
        contacts = self._contacts(call, qs)
        names = [w.name for w in call.waypoints]
        self.trails[call.arm] = None
        at = names.index(contacts.event_at) if contacts.event_at in names else len(names) - 1
        for event, k in ((contacts.event, at), (contacts.finish, len(names) - 1)):
            if event is not None and (call.id, names[k]) not in self.fired:
                event(call.arm, qs[k])
                self.fired.add((call.id, names[k]))
        self.q[call.arm] = qs[-1]
        if call.skill in SUPPORTS:
            self.trails[call.arm] = _Trail(names[::-1], qs[::-1], contacts, call.skill)
        return True

    def _result(self, found: bool, segments: list[MotionSegment], planned: int,
                straight: int, checks: int, **failure: Any) -> MotionPlan:
        world = self.world
        return MotionPlan(
            found=found, segments=tuple(segments), planner=self.planner_name,
            seed=self.seed, time_s=time.perf_counter() - self.began, design=self.design,
            cell=self.plan.cell, arms=self.plan.arms,
            joint_names=tuple(world.joint_names(a) for a in range(self.n_arms)),
            home_q_rad=self.plan.home_q_rad,
            scene=tuple(box_to_artifact(b) for b in self.initial),
            targets=tuple(box_to_artifact(b) for b in self.targets),
            sequential_makespan_s=float(sum(s.duration_s for s in segments)),
            sample_spacing_m=self.settings.sample_spacing_m,
            scene_margin_m=world.scene_margin_m, arm_margin_m=world.arm_margin_m,
            resolution_m=world.resolution_m,
            velocity_limits_rad_s=tuple(tuple(float(v) for v in lim.velocity)
                                        for lim in self.limits),
            acceleration_limits_rad_s2=tuple(tuple(float(v) for v in lim.acceleration)
                                             for lim in self.limits),
            n_planned=planned, n_straight=straight, collision_checks=checks,
            **failure,
        )

    def _check_time(self) -> None:
        spent = time.perf_counter() - self.began
        if spent > self.settings.total_time_limit_s:
            raise PlanFailure("timeout", f"the planning time limit "
                              f"({self.settings.total_time_limit_s:g} s) ran out")

    def _skill(self, call: SkillCall) -> None:
        try:
            self._run_skill(call)
        finally:
            self.last_call[call.arm] = call

    def _run_skill(self, call: SkillCall) -> None:
        if call.skill in PERCEPTION or call.skill == "wait":
            self._dwell(call, self.settings.dwell_s.get(call.skill, 0.0))
            return
        if not call.waypoints:
            return
        names = [w.name for w in call.waypoints]
        qs = self._waypoint_joints(call)
        contacts = self._contacts(call, qs)
        self._retreat(call)
        self._make_way(call, qs, contacts)
        qs, names = self._clear_entry(call, qs, names, contacts)
        self._transit(call, qs[0], names[0], contacts.arms)
        self._await_restock(call)
        for k in range(1, len(qs)):
            event = _joined(contacts.event if names[k] == contacts.event_at else None,
                            contacts.finish if k == len(qs) - 1 else None)
            self._straight(call, "contact", qs[k - 1], qs[k], names[k - 1], names[k],
                           contacts, event)
        if call.skill in SUPPORTS:
            self.trails[call.arm] = _Trail(names[::-1], qs[::-1], contacts, call.skill)
        else:
            self._clear_exit(call, names[-1], contacts)

    def _make_way(self, call: SkillCall, qs: list[Array], contacts: _Contacts) -> None:
        """The other arm, idle where its last skill left it, may stand where this skill must
        go (the supply bands are near the build area, and the sensors are 116 mm across):
        then it first goes home, holding what it holds, as part of its last skill."""
        arm = call.arm
        for other in range(self.n_arms):
            previous = self.last_call[other]
            if other == arm or previous is None or self.trails[other] is not None:
                continue
            home = np.asarray(self.plan.home_q_rad[other], dtype=float)
            if np.allclose(self.q[other], home):
                continue
            self._scene(arm, contacts)
            stack = np.stack(qs)
            if self.world.valid_many(arm, stack).all():
                continue
            if not self._clear_but_for_arms(arm, stack):
                continue  # something else is in the way: the skill's own checks say what
            self._transit(previous, home, "home", frozenset(), message="makes way for "
                          f"skill {call.id} of arm {self.plan.arms[arm]}")

    def _clear_entry(self, call: SkillCall, qs: list[Array], names: list[str],
                     contacts: _Contacts) -> tuple[list[Array], list[str]]:
        """The free transit ends at the skill's first waypoint, which keeps the full margins.
        A fixed approach offset can leave it within them: a brick pressed down beside a
        neighbour one layer up (the held brick passes 1 mm over that neighbour's top), or a
        level tool backed out from under a brick so far that the arm folds into itself.
        From above, the transit then ends at a ``clear`` pose straight above the approach,
        and a straight move with the skill's contacts allowed goes down into it; from below,
        the approach moves nearer the next waypoint."""
        if call.role == "receive" or len(qs) < 2:
            return qs, names
        self._scene(call.arm, _Contacts(tool=contacts.arms, held=contacts.arms))
        if self.world.valid(call.arm, qs[0]):
            return qs, names
        if call.skill in FROM_ABOVE:
            q = self._free_pose(call.arm, qs[0], self._lifts())
            return ([q, *qs], ["clear", *names]) if q is not None else (qs, names)
        robot = self.cell.arms[call.arm]
        toward = robot.fk_world(qs[1])[:3, 3] - robot.fk_world(qs[0])[:3, 3]
        q = self._free_pose(call.arm, qs[0], [toward * f for f in (0.25, 0.5, 0.75)])
        return ([q, *qs[1:]], names) if q is not None else (qs, names)

    def _clear_exit(self, call: SkillCall, last: str, contacts: _Contacts,
                    kind: SegmentKind = "contact", skill: str | None = None) -> None:
        """Likewise out of a skill: where its last waypoint is within the margins, the tool
        first moves straight out, contacts allowed, to a pose that keeps them: up from a
        skill from above; back along its axis and down from under a brick. (Also after a
        support's retreat, ``skill`` naming the support: a brick pressed while it held may
        now stand within the margins of its approach.)"""
        arm = call.arm
        if call.role == "receive":
            return
        q = self.q[arm]
        self._scene(arm, _Contacts(tool=contacts.arms, held=contacts.arms))
        if self.world.valid(arm, q):
            return
        if (skill or call.skill) in FROM_ABOVE:
            moves = self._lifts()
        else:
            # back along its axis and down; or, where backing out would fold the arm into
            # itself, straight down first (the layer under a brick pressed up is empty)
            axis = self.cell.arms[arm].fk_world(q)[:3, 2]
            moves = [-axis * d + np.array([0.0, 0.0, -d / 2]) for d in
                     self.settings.entry_lifts_m]
            moves += [np.array([0.0, 0.0, -d]) for d in self.settings.entry_lifts_m]
            moves += [-axis * d for d in self.settings.entry_lifts_m]
        out = self._exit_pose(arm, q, moves, contacts)
        if out is not None:
            self._straight(call, kind, q, out, last, "clear", contacts, None)

    def _exit_pose(self, arm: int, q: Array, moves: list[Array], contacts: _Contacts
                   ) -> Array | None:
        """The first of :meth:`_free_poses` that a straight move from ``q`` reaches
        with the skill's contacts allowed (a brick below may block the way down, not the way
        back); the first free pose where none does, so the move's failure says what blocks."""
        first = None
        for moved in self._free_poses(arm, q, moves):
            first = moved if first is None else first
            self._scene(arm, contacts)
            reached = self.world.valid_edge(arm, q, moved)
            self._scene(arm, _Contacts(tool=contacts.arms, held=contacts.arms))
            if reached:
                return moved
        return first

    def _lifts(self) -> list[Array]:
        return [np.array([0.0, 0.0, d]) for d in self.settings.entry_lifts_m]

    def _free_pose(self, arm: int, q: Array, moves: list[Array]) -> Array | None:
        """The first configuration with the tool moved by one of ``moves`` (world metres,
        orientation kept; inverse kinematics nearest ``q``) that keeps the margins."""
        return next(self._free_poses(arm, q, moves), None)

    def _free_poses(self, arm: int, q: Array, moves: list[Array]) -> Iterator[Array]:
        """The configurations with the tool moved by each of ``moves`` in turn that keep
        the margins in the current scene (worked out one at a time, as they are asked for)."""
        for move in moves:
            moved = self._moved(arm, q, move)
            if moved is not None and self.world.valid(arm, moved):
                yield moved

    def _moved(self, arm: int, q: Array, move: Array) -> Array | None:
        """The configuration with the tool moved by ``move`` (world metres, orientation kept;
        inverse kinematics from ``q`` alone), or None where there is none: a solution only
        another seed would find is on another branch of the arm, no small move away."""
        key = (arm, np.asarray(q, dtype=float).tobytes(), np.asarray(move, dtype=float).tobytes())
        found = self.moved_cache.get(key, _UNKNOWN)  # one lookup: the cache may be shared
        if found is _UNKNOWN:
            robot = self.cell.arms[arm]
            target = robot.fk_world(q)
            target[:3, 3] += move
            result = robot.ik_world(target[None], q[None], reference_only=True)
            found = result.q[0] if bool(result.reachable[0]) else None
            self.moved_cache[key] = found
        return None if found is None else np.array(found)

    # -- waypoints and contacts ---------------------------------------------------------------

    def _waypoint_joints(self, call: SkillCall) -> list[Array]:
        """The allocator's joints for each waypoint, checked by forward kinematics; inverse
        kinematics (nearest the previous joints) where they are missing or do not fit."""
        arm = self.cell.arms[call.arm]
        previous = self.q[call.arm]
        joints = []
        for waypoint in call.waypoints:
            target = pose_to_matrix_from(waypoint.position_m, waypoint.quaternion_xyzw)
            q = np.asarray(waypoint.q_rad, dtype=float)
            fits = q.shape == (arm.chain.dof,)
            if fits:
                position, _ = pose_errors(arm.fk_world(q)[None], target[None])
                fits = bool(position[0] <= WAYPOINT_TOLERANCE_M)
            if not fits:
                result = arm.ik_world(target[None], previous[None])
                if not bool(result.reachable[0]):
                    raise PlanFailure("invalid_goal", f"waypoint {waypoint.name} has no "
                                      "inverse kinematics solution")
                q = result.q[0]
            joints.append(q)
            previous = q
        return joints

    def _contacts(self, call: SkillCall, qs: list[Array]) -> _Contacts:
        skill, role, arm = call.skill, call.role, call.arm
        others = self.others
        if skill == "pick":
            brick = self._brick(call)
            if role == "relay_pick":
                key = design_key(brick, self.design.bricks[brick])
                footprint = self._relay_footprint(call)
            else:
                key = supply_key(self._supply(call))
                footprint = supply_footprint(self.plan.supply[self._supply(call)])
            new_key = design_key(brick, self.design.bricks[brick])
            slot = self.slots.get(key)
            refill = None
            if role != "relay_pick" and self.plan.supply[self._supply(call)].station and slot:
                refill = lambda a, q: [self.tracker.restock(a, slot)]  # noqa: E731
            return _Contacts(
                tool_contacts(key, footprint, others), held_contacts(key, footprint, others),
                lambda a, q: [self.tracker.attach(a, key, new_key, self.world.tool_pose(a, q))],
                "down", finish=refill)
        if skill in ("place_down", "place_up") or (skill == "handover" and role == "relay_put"):
            brick = self._brick(call)
            key = design_key(brick, self.design.bricks[brick])
            footprint = (self._relay_footprint(call) if role == "relay_put"
                         else design_footprint(self.design.bricks[brick], self.offset))
            down = skill != "place_up"
            partner = self._supporter(call)
            return _Contacts(
                tool_contacts(key, footprint, others) | partner,
                held_contacts(key, footprint, others, pressed_down=down) | partner,
                lambda a, q: [self.tracker.detach(a, self.world.tool_pose(a, q))],
                "down" if down else "up", partner)
        if skill == "handover" and role == "give":
            receiver = self._partner(call, "receive")
            parts = frozenset({arm_part(receiver, "tool"), arm_part(receiver, "held")})
            return _Contacts(parts, parts, lambda a, q: [self.tracker.handover(
                a, receiver, self.world.tool_pose(a, q),
                self.world.tool_pose(receiver, self.q[receiver]))], "down")
        if skill == "handover" and role == "receive":
            giver = self._partner(call, "give")
            parts = frozenset({arm_part(giver, "tool"), arm_part(giver, "held")})
            return _Contacts(parts, parts)
        if skill in SUPPORTS:
            key, footprint = self._brick_under_tool(arm, qs[-1], top=skill == "support_top")
            return _Contacts(tool_contacts(key, footprint, others))
        return _Contacts()

    def _supporter(self, call: SkillCall) -> frozenset[str]:
        """The supporting arm's tool holds the structure right at the brick being pressed:
        the press may touch it."""
        for step in self.plan.steps:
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
        if call.supply is None or not 0 <= call.supply < len(self.plan.supply):
            raise PlanFailure("failed", "the pick names no supply brick of the task plan")
        return call.supply

    def _relay_footprint(self, call: SkillCall) -> tuple[int, int, int, int, int]:
        relay = self.cell.spec.relay
        if relay is None:
            raise PlanFailure("failed", "the task plan uses a relay but the cell has none")
        return relay_footprint(relay, self.design.bricks[self._brick(call)])

    def _partner(self, call: SkillCall, role: str) -> int:
        for other in self.plan.skills:
            if other.step == call.step and other.skill == "handover" and other.role == role:
                return other.arm
        raise PlanFailure("failed", f"the handover has no '{role}' side in step {call.step}")

    def _brick_under_tool(self, arm: int, q: Array, top: bool
                          ) -> tuple[str, tuple[int, int, int, int, int]]:
        """The design brick whose top (or bottom) face the tool centre point rests on: a
        placed brick, or the brick this step is about to place (a support from below holds
        the new brick's overhang while it is pressed)."""
        point = self.world.tool_pose(arm, q)[:3, 3]
        for index, brick in enumerate(self.design.bricks):
            box = self._design_box(index)
            local = np.linalg.solve(box.pose, np.append(point, 1.0))[:3]
            half = np.asarray(box.size) / 2.0 + np.array([1e-3, 1e-3, 2e-3])
            if np.all(np.abs(local) <= half):
                return box.key, design_footprint(brick, self.offset)
        face = "top" if top else "bottom"
        raise PlanFailure("invalid_goal", f"the support's tool rests on no design brick "
                          f"({face} face at {np.round(point, 4).tolist()})")

    # -- segments -----------------------------------------------------------------------------

    def _scene(self, arm: int, contacts: _Contacts) -> None:
        tool = [frozenset[str]() for _ in range(self.n_arms)]
        held = [frozenset[str]() for _ in range(self.n_arms)]
        tool[arm], held[arm] = contacts.tool, contacts.held
        self.world.set_scene(self.tracker.scene([tuple(q) for q in self.q], tool, held))

    def _obstacles(self, arm: int, q: Array) -> str:
        describe = getattr(self.world, "obstacles", None)
        found = describe(arm, q) if describe is not None else []
        return f" (too close: {', '.join(found[:4])})" if found else ""

    def _blocked(self, status: MotionStatus, reason: str, arm: int, q: Array) -> PlanFailure:
        """A collision failure at ``q``, naming what is too close, and the other arm where
        nothing else is (the allocation can then change what that arm does meanwhile)."""
        only_arm = 1 - arm if self.n_arms == 2 and self._clear_but_for_arms(arm, q[None]) \
            else None
        return PlanFailure(status, reason + self._obstacles(arm, q), only_arm)

    def _clear_but_for_arms(self, arm: int, qs: Array) -> bool:
        """Whether every configuration ``qs (k, n)`` keeps the margins from all but the
        other arms."""
        return bool(self.world.valid_many(arm, qs, others=False).all())

    def _dwell(self, call: SkillCall, duration: float, message: str = "") -> None:
        if duration <= 0 or self.settings.probe:
            return
        q = self.q[call.arm]
        trajectory = self._trajectory(call.arm, np.array([0.0, duration]), np.stack([q, q]))
        self._add(call, "dwell", "dwell", trajectory, duration, _Contacts(), (), 1, "none", 0.0,
                  "", "", message)

    def _await_restock(self, call: SkillCall) -> None:
        """A station slot is refilled by an operator within ``restock_s`` of the pick that
        emptied it: the arm waits above the slot for what is left of that time. The wait is
        measured on the arm's own time, which a schedule of the graph can only stretch (one
        arm picks each station), so every schedule keeps it too."""
        if call.skill != "pick" or call.role == "relay_pick" or call.supply is None:
            return
        brick = self.plan.supply[call.supply]
        since = self.restocked_at.get(supply_key(call.supply))
        if not brick.station or since is None:
            return
        left = brick.restock_s - (self.arm_time[call.arm] - since)
        self._dwell(call, left, f"waits {left:.2f} s for the operator to restock station "
                    f"{call.supply}")

    def _retreat(self, call: SkillCall) -> None:
        trail = self.trails[call.arm]
        if trail is None:
            return
        self.trails[call.arm] = None
        for k in range(1, len(trail.qs)):
            self._straight(call, "retreat", trail.qs[k - 1], trail.qs[k], trail.names[k - 1],
                           trail.names[k], trail.contacts, None)
        self._clear_exit(call, trail.names[-1], trail.contacts, "retreat", trail.skill)

    def _transit(self, call: SkillCall, goal: Array, goal_name: str,
                 arms: frozenset[str], message: str = "") -> None:
        arm = call.arm
        start = self.q[arm]
        free = _Contacts(tool=arms, held=arms)
        self._scene(arm, free)
        if np.allclose(start, goal, atol=1e-9):
            return
        world = self.world
        if not world.valid(arm, goal):
            raise self._blocked("invalid_goal", f"waypoint {goal_name} is in collision",
                                arm, goal)
        if not world.valid(arm, start):
            raise self._blocked("invalid_start", "the arm's current configuration is in "
                                "collision", arm, start)
        if self.settings.probe:
            self.q[arm] = goal
            return
        began = time.perf_counter()
        if world.valid_edge(arm, start, goal):
            self.n_straight += 1
            timed = self._time(arm, np.stack([start, goal]))
            self._add(call, "transit", "straight", self._from_timed(arm, timed),
                      timed.duration, free, (), 1, timed.timing, time.perf_counter() - began,
                      "", goal_name, message)
            self.q[arm] = goal
            return
        via = self._via_home(arm, start, goal)
        if via is not None:
            self.n_via += 1
            timed = self._time_checked(arm, via, smooth=False)
            self._add(call, "transit", "exact", self._from_timed(arm, timed), timed.duration,
                      free, (), len(via) - 1, timed.timing, time.perf_counter() - began,
                      "", goal_name, message=message or "via the home configuration")
            self.q[arm] = goal
            return
        vertices = self.library.reuse(world, arm, start, goal)
        if vertices is not None:
            self.n_reused += 1
            message = message or "through a path planned earlier in this plan"
        else:
            vertices = self._planned(arm, start, goal, goal_name)
        self.library.add(arm, vertices)
        timed = self._time_checked(arm, vertices, smooth=True)
        self._add(call, "transit", "exact", self._from_timed(arm, timed), timed.duration,
                  free, (), len(vertices) - 1, timed.timing,
                  time.perf_counter() - began, "", goal_name, message)
        self.q[arm] = goal

    def _planned(self, arm: int, start: Array, goal: Array, goal_name: str) -> Array:
        self.queries += 1
        result = plan_rrt(self.world, arm, start, goal,
                          seed=self.seed * 100_003 + self.first_call * 1_000 + self.queries,
                          time_limit_s=self.settings.rrt_time_limit_s,
                          range_rad=self.settings.rrt_range_rad,
                          simplify=self.settings.simplify)
        if result.status != "exact":
            raise PlanFailure(result.status, f"RRT-Connect found no path to waypoint "
                              f"{goal_name} in {result.time_s:.2f} s")
        self.n_planned += 1
        return result.vertices

    def _via_home(self, arm: int, start: Array, goal: Array) -> Array | None:
        """A path through the home configuration when its straight legs are free, backing
        the tool out along its own axis first (and in along it last) where needed: home is
        high above the plate, clear of the build area, and often all a blocked move needs
        (tried before RRT-Connect, which costs far more)."""
        home = np.asarray(self.plan.home_q_rad[arm], dtype=float)
        world = self.world
        if not world.valid(arm, home):
            return None

        def free(path: list[Array | None]) -> bool:
            points = [q for q in path if q is not None]
            if len(points) != len(path) or any(
                    np.allclose(a, b) for a, b in itertools.pairwise(points)):
                return False
            return all(world.valid(arm, q) for q in points[1:-1]) and all(
                world.valid_edge(arm, a, b) for a, b in itertools.pairwise(points))

        if free([start, home, goal]):  # before any back-off is worked out (an IK solve each)
            return np.stack([start, home, goal])
        leave, enter = self._backed_off(arm, start), self._backed_off(arm, goal)
        for path in ([start, leave, home, goal], [start, home, enter, goal],
                     [start, leave, home, enter, goal]):
            if free(path):
                return np.stack([q for q in path if q is not None])
        return None

    def _backed_off(self, arm: int, q: Array) -> Array | None:
        """The configuration with the tool moved back along its axis by ``back_off_m``
        (inverse kinematics nearest ``q``), or None where there is none."""
        axis = self.cell.arms[arm].fk_world(q)[:3, 2]
        return self._moved(arm, q, -axis * self.settings.back_off_m)

    def _straight(self, call: SkillCall, kind: SegmentKind, start: Array, goal: Array,
                  start_name: str, goal_name: str, contacts: _Contacts,
                  event: Callable[[int, Array], list[SceneEvent]] | None) -> None:
        arm = call.arm
        began = time.perf_counter()
        self._scene(arm, contacts)
        world = self.world
        if not world.valid(arm, goal):
            raise self._blocked("invalid_goal", f"waypoint {goal_name} is in collision",
                                arm, goal)
        ok, fraction = world.valid_motion(arm, start, goal)
        if not ok:
            where = start + fraction * (goal - start)
            raise self._blocked("failed", f"the straight move {start_name} -> {goal_name} "
                                f"is blocked at {fraction:.0%}", arm, where)
        self.q[arm] = goal
        events = tuple(event(arm, goal)) if event is not None else ()
        if event is not None:
            self.fired.add((call.id, goal_name))
        if self.settings.probe:
            return
        timed = time_straight(start, goal, self.contact_limits[arm],
                              self.settings.sample_spacing_m)
        self._add(call, kind, "straight", self._from_timed(arm, timed), timed.duration,
                  contacts, events, 1, timed.timing, time.perf_counter() - began,
                  start_name, goal_name)

    def _time(self, arm: int, vertices: Array, smooth: bool = False) -> TimedPath:
        """Straight: closed form. Several pieces: toppra along a spline when ``smooth`` (a
        planned path) or when the params ask for toppra, else each piece rest-to-rest."""
        spacing = self.settings.sample_spacing_m
        limits = self.limits[arm]
        if len(vertices) == 2 and self.settings.timing != "toppra":
            return time_straight(vertices[0], vertices[1], limits, spacing)
        if smooth or self.settings.timing == "toppra":
            timed = time_toppra(vertices, limits, spacing)
            if timed is not None:
                return timed
        return time_pieces(vertices, limits, spacing)

    def _time_checked(self, arm: int, vertices: Array, smooth: bool) -> TimedPath:
        """Toppra's spline leaves the validated polyline: its samples are checked (every
        chord at the world's resolution, in one batch); if that fails, each straight piece
        of the polyline itself is timed rest-to-rest."""
        timed = self._time(arm, vertices, smooth)
        if timed.timing == "toppra" and not self._chords_valid(arm, timed.positions):
            return time_pieces(vertices, self.limits[arm], self.settings.sample_spacing_m)
        return timed

    def _chords_valid(self, arm: int, positions: Array) -> bool:
        levers = self.world.lever_arms(arm)
        dense = [positions[:1]]
        for a, b in itertools.pairwise(positions):
            count = samples_needed(float(displacement_bound(b - a, levers)),
                                   self.world.resolution_m)
            s = np.linspace(0.0, 1.0, count + 1)[1:, None]
            dense.append(a + s * (b - a))
        return bool(self.world.valid_many(arm, np.concatenate(dense)).all())

    def _from_timed(self, arm: int, timed: TimedPath) -> Trajectory:
        """A straight path timed on a fine grid (spaced with a bound that holds for every
        configuration) is thinned with the actual motion of the arm's body corners."""
        if timed.fine_m <= 0:
            return self._trajectory(arm, timed.times, timed.positions)
        points = self.world.body_points(arm, timed.positions)
        times, positions = thin_samples(timed.times, timed.positions, points, timed.fine_m,
                                        self.settings.sample_spacing_m)
        return self._trajectory(arm, times, positions)

    def _trajectory(self, arm: int, times: Array, positions: Array) -> Trajectory:
        return Trajectory(
            joint_names=self.world.joint_names(arm),
            times_s=tuple(float(t) for t in np.round(times, 6)),
            positions=tuple(tuple(float(v) for v in row) for row in positions),
        )

    def _add(self, call: SkillCall, kind: SegmentKind, status: MotionStatus,
             trajectory: Trajectory, duration: float, contacts: _Contacts,
             events: tuple[SceneEvent, ...], pieces: int, timing: Any, planning_s: float,
             start: str, goal: str, message: str = "") -> None:
        self.arm_time[call.arm] += duration
        self.restocked_at.update({e.key: self.arm_time[call.arm] for e in events
                                  if e.kind == "restock"})
        self.segments.append(MotionSegment(
            index=len(self.segments), skill=call.id, skill_name=call.skill, arm=call.arm,
            step=call.step, kind=kind, start=start, goal=goal, status=status,
            trajectory=trajectory, duration_s=float(round(duration, 6)),
            allowed=tuple(sorted(contacts.tool)), allowed_held=tuple(sorted(contacts.held)),
            events=events, pieces=pieces, timing=timing,
            planning_time_s=planning_s, message=message,
        ))



def _joined(*events: Callable[[int, Array], list[SceneEvent]] | None
            ) -> Callable[[int, Array], list[SceneEvent]] | None:
    """One event callback running the given ones in order (None when there are none)."""
    present = [e for e in events if e is not None]
    if not present:
        return None
    if len(present) == 1:
        return present[0]
    return lambda a, q: [event for e in present for event in e(a, q)]


def pose_to_matrix_from(position: tuple[float, float, float],
                        quaternion: tuple[float, float, float, float]) -> Array:
    return pose_to_matrix(Pose(position_m=position, quaternion_xyzw=quaternion))
