"""Turn an allocation into the sequential task plan: skill calls, waypoints, dependencies.

Per step, in order: the picking arm checks the knob offset (detect-error), picks, checks the
brick is in hand (detect-pick); a relay or handover passes the brick over; the supporting arm
takes its hold; the placing arm checks the knob offset, places, checks the brick is released
(detect-place) and the structure against its expected view (detect-anomaly); arms go home.
Only dependencies between different arms are listed: each arm runs its own calls in id order.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from p2p_core.artifacts.taskplan import SkillCall, SkillDependency, SkillName, TaskStep, Waypoint
from p2p_core.contract_types import HOME_GOAL
from p2p_core.robotics.allocation.choices import PlaceChoice, SupportChoice
from p2p_core.robotics.allocation.problem import Problem, StepSpec
from p2p_core.robotics.allocation.tables import ChainResult
from p2p_core.robotics.skills import skill_patterns
from p2p_core.robotics.spatial import matrix_to_quaternion


def waypoints_of(result: ChainResult, names: tuple[str, ...]) -> tuple[Waypoint, ...]:
    return tuple(
        Waypoint(
            name=name,
            position_m=tuple(float(v) for v in result.poses[k, :3, 3]),
            quaternion_xyzw=tuple(float(v) for v in matrix_to_quaternion(result.poses[k, :3, :3])),
            q_rad=tuple(float(v) for v in result.q[k]),
        )
        for k, name in enumerate(names)
    )


RESTOCKED = "the station is restocked after the previous pick"


@dataclass
class _Builder:
    problem: Problem
    calls: list[SkillCall] = field(default_factory=list)
    deps: list[SkillDependency] = field(default_factory=list)
    last_pick: dict[int, int] = field(default_factory=dict)  # supply slot -> pick call id

    def add(self, arm: int, skill: SkillName, step: int, **extra: object) -> int:
        call = SkillCall(id=len(self.calls), arm=arm, skill=skill, step=step, **extra)
        self.calls.append(call)
        return call.id

    def depend(self, before: int, after: int, reason: str) -> None:
        if self.calls[before].arm != self.calls[after].arm:
            self.deps.append(SkillDependency(before=before, after=after, reason=reason))

    def chain(self, arm: int, key: tuple[object, ...], pattern: str) -> tuple[Waypoint, ...]:
        names = skill_patterns(self.problem.cell.spec.skills)[pattern].names  # type: ignore[index]
        return waypoints_of(self.problem.table.get(arm, key), names)

    def receiving(self, arm: int, giver: int, part: tuple[int, int], pick_grasp: int,
                  grasp: int) -> tuple[Waypoint, ...]:
        """The receiving chain that puts the brick in this tool as its place grasp expects
        (:meth:`Geometry.handover_receive`), solved when the place columns were priced: a
        handover column exists only where it is reachable."""
        return self.chain(arm, ("receive", giver, part, pick_grasp, grasp), "handover_receive")

    def home(self, arm: int, step: int) -> int:
        robot = self.problem.cell.arms[arm]
        home = robot.fk_world(robot.home_q)
        waypoint = Waypoint(
            name=HOME_GOAL,  # the planner's transit here ends at this name: a home visit
            position_m=tuple(float(v) for v in home[:3, 3]),
            quaternion_xyzw=tuple(float(v) for v in matrix_to_quaternion(home[:3, :3])),
            q_rad=tuple(float(v) for v in robot.home_q),
        )
        return self.add(arm, "home", step, waypoints=(waypoint,))


def build_skills(problem: Problem, place: dict[int, PlaceChoice],
                 support: dict[int, SupportChoice]) -> tuple[list[TaskStep], list[SkillCall],
                                                              list[SkillDependency]]:
    builder = _Builder(problem)
    steps = []
    previous_check: int | None = None
    held: int | None = None  # a support skill still holding from the step before
    uses: dict[int, int] = {}
    for k, spec in enumerate(problem.steps):
        choice = place[spec.step]
        hold = support.get(spec.step)
        after = problem.steps[k + 1] if k + 1 < len(problem.steps) else None
        keep = after is not None and holds_on(spec, hold, after, support.get(after.step),
                                              place[after.step])
        previous_check, held = _step_skills(builder, spec, choice, hold, previous_check, held,
                                            keep)
        steps.append(_task_step(spec, choice, hold, uses.get(choice.supply, 0)))
        uses[choice.supply] = uses.get(choice.supply, 0) + 1
    return steps, builder.calls, builder.deps


def holds_on(spec: StepSpec, hold: SupportChoice | None, after: StepSpec,
             after_hold: SupportChoice | None, after_place: PlaceChoice) -> bool:
    """The support arm of ``spec`` stays for ``after``: the same arm holds the same cell from
    the same side, and it neither picks nor places ``after``'s brick (two supported steps
    in a row would otherwise release and take up the same hold again)."""
    if hold is None or after_hold is None or spec.support is None or after.support is None:
        return False
    same_cell = (spec.support.kind, spec.support.x, spec.support.y, spec.support.z) == (
        after.support.kind, after.support.x, after.support.y, after.support.z)
    return (same_cell and hold.arm == after_hold.arm and hold.side == after_hold.side
            and hold.arm not in (after_place.arm, after_place.pick_arm))


def _task_step(spec: StepSpec, choice: PlaceChoice, hold: SupportChoice | None,
               supply_use: int) -> TaskStep:
    return TaskStep(
        step=spec.step, brick=spec.brick, skill=spec.skill, place_arm=choice.arm,
        support_arm=None if hold is None else hold.arm, pick_arm=choice.pick_arm,
        grasp=choice.grasp, pick_grasp=choice.pick_grasp,
        support_grasp=None if hold is None else hold.side * 7, press_option=spec.option,
        supply=choice.supply,
        supply_use=supply_use, transfer=choice.transfer,
        cost=choice.cost + (0.0 if hold is None else hold.cost), note=spec.note,
    )


def _step_skills(b: _Builder, spec: StepSpec, c: PlaceChoice, hold: SupportChoice | None,
                 previous_check: int | None, held: int | None, keep: bool
                 ) -> tuple[int, int | None]:
    """The step's skills; the detect-anomaly call and the support call that keeps holding
    for the next step (``keep``), if any. ``held``: the support call already in place."""
    j, picker, placer = spec.step, c.pick_arm, c.arm
    part = spec.pose.part
    b.add(picker, "detect_error", j, supply=c.supply)
    pick = b.add(picker, "pick", j, brick=spec.brick, supply=c.supply, grasp=c.pick_grasp,
                 waypoints=b.chain(picker, ("pick", c.supply, c.pick_grasp), "pick"))
    if c.supply in b.last_pick:
        # a station: its brick is back only once the previous pick has taken it and the
        # operator has refilled it (same arm: its own order already says so)
        b.depend(b.last_pick[c.supply], pick, RESTOCKED)
    b.last_pick[c.supply] = pick
    b.add(picker, "detect_pick", j, supply=c.supply)
    if c.transfer == "relay":
        put = b.add(picker, "handover", j, brick=spec.brick, grasp=c.pick_grasp, role="relay_put",
                    waypoints=b.chain(picker, ("relay_put", part, c.pick_grasp), "place_down"))
        b.add(picker, "detect_place", j, brick=spec.brick)
        b.home(picker, j)
        b.add(placer, "detect_error", j, brick=spec.brick)
        take = b.add(placer, "pick", j, brick=spec.brick, grasp=c.grasp, role="relay_pick",
                     waypoints=b.chain(placer, ("relay_pick", part, c.grasp), "pick"))
        b.depend(put, take, "the brick waits on the relay slot")
        b.add(placer, "detect_pick", j, brick=spec.brick)
    elif c.transfer == "handover":
        receive = b.add(placer, "handover", j, brick=spec.brick, role="receive",
                        waypoints=b.receiving(placer, picker, part, c.pick_grasp, c.grasp))
        give = b.add(picker, "handover", j, brick=spec.brick, grasp=c.pick_grasp, role="give",
                     waypoints=b.chain(picker, ("give", placer), "handover_give"))
        b.depend(receive, give, "the receiving tool is in place")
        b.add(picker, "detect_place", j, brick=spec.brick)
        b.home(picker, j)
        received = b.add(placer, "detect_pick", j, brick=spec.brick)
        b.depend(give, received, "the brick is released onto the receiving tool")
    supported: int | None = held
    if hold is not None and held is None:
        on_top = spec.support is not None and spec.support.kind == "top"
        skill: SkillName = "support_top" if on_top else "support_bottom"
        supported = b.add(hold.arm, skill, j, grasp=hold.side * 7,
                          waypoints=b.chain(hold.arm, ("support", j, hold.side), skill))
        if previous_check is not None:
            b.depend(previous_check, supported, "the previous brick is placed and checked")
    b.add(placer, "detect_error", j, brick=spec.brick)
    placed = b.add(placer, spec.skill, j, brick=spec.brick, supply=c.supply, grasp=c.grasp,
                   waypoints=b.chain(placer, ("place", j, c.grasp), spec.skill))
    if previous_check is not None:
        b.depend(previous_check, placed, "the previous brick is placed and checked")
    if supported is not None:
        b.depend(supported, placed, "the support holds before the press")
    b.add(placer, "detect_place", j, brick=spec.brick)
    check = b.add(placer, "detect_anomaly", j, brick=spec.brick)
    if hold is not None and not keep:
        release = b.home(hold.arm, j)
        b.depend(placed, release, "the support holds until the press is done")
    b.home(placer, j)
    return check, supported if keep else None


def step_cost_total(steps: list[TaskStep]) -> float:
    return float(np.sum([s.cost for s in steps]))
