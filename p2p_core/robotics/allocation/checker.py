"""An independent check of a task plan against every allocation constraint.

It reads only the plan, the design, the sequence and the cell: nothing of the MILP and
nothing of the IK. Geometry is recomputed from the bricks, grasps and skill patterns, and each
waypoint's joints are run through forward kinematics, so a plan whose joints do not reach
its poses, or whose poses are not where the bricks are, fails here. Supply: a single brick is
picked once; a station (restocked after every pick) any number of times, never twice in one
step, and each pick of it ordered after the previous one by the arms' orders and the
dependencies.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass
from itertools import pairwise

import numpy as np

from p2p_core.artifacts.sequence import AssemblySequence
from p2p_core.artifacts.taskplan import SkillCall, SupplyBrick, TaskPlan, TaskStep
from p2p_core.bricks import BrickDesign
from p2p_core.robotics.allocation.problem import Geometry
from p2p_core.robotics.cell import Workcell
from p2p_core.robotics.placement import BrickPose, Grasp
from p2p_core.robotics.skill_sets import SUPPORT_SKILLS
from p2p_core.robotics.spatial import Array, pose_errors, quaternion_to_matrix

POSITION_TOLERANCE_M = 1e-4
ROTATION_TOLERANCE_RAD = np.radians(0.1)
PERCEPTION_BEFORE = {"pick": "detect_error", "place_down": "detect_error",
                     "place_up": "detect_error"}
PERCEPTION_AFTER = {"pick": ("detect_pick",), "place_down": ("detect_place", "detect_anomaly"),
                    "place_up": ("detect_place", "detect_anomaly")}


@dataclass(frozen=True)
class Violation:
    step: int | None
    check: str
    detail: str

    def __str__(self) -> str:
        where = f"step {self.step}: " if self.step is not None else ""
        return f"{where}{self.check}: {self.detail}"


def check_plan(plan: TaskPlan, design: BrickDesign, sequence: AssemblySequence, cell: Workcell,
               can_pick: Callable[[int, int], bool] | None = None) -> list[Violation]:
    """Every violated constraint of a feasible plan (an empty list when it is sound)."""
    found: list[Violation] = []
    found += _assignment(plan, design, sequence, cell, can_pick)
    found += _skills(plan, design, sequence, cell)
    found += _dependencies(plan)
    total = sum(s.cost for s in plan.steps)
    if not np.isclose(total, plan.cost, rtol=1e-9, atol=1e-6):
        found.append(Violation(None, "cost", f"steps sum to {total}, plan says {plan.cost}"))
    return found


def _assignment(plan: TaskPlan, design: BrickDesign, sequence: AssemblySequence,
                cell: Workcell, can_pick: Callable[[int, int], bool] | None) -> list[Violation]:
    found = []
    n_arms = len(cell.arms)
    if len(plan.steps) != len(sequence.steps):
        return [Violation(None, "steps", f"{len(plan.steps)} plan steps for "
                                         f"{len(sequence.steps)} sequence steps")]
    supply = {s.id: s for s in plan.supply}
    found += _supply_uses(plan, supply)
    for number, (step, wanted) in enumerate(zip(plan.steps, sequence.steps, strict=True)):
        def bad(check: str, detail: str, number: int = number,
                found: list[Violation] = found) -> None:
            found.append(Violation(number, check, detail))

        if step.step != number or step.brick != wanted.brick or step.skill != wanted.skill:
            bad("order", f"plan step {step.step} brick {step.brick} {step.skill} is not sequence "
                         f"step {number} brick {wanted.brick} {wanted.skill}")
        arms = [step.place_arm, step.pick_arm]
        arms += [] if step.support_arm is None else [step.support_arm]
        if any(not 0 <= a < n_arms for a in arms):
            bad("arms", f"arm index outside 0..{n_arms - 1}")
            continue
        if (wanted.support is None) != (step.support_arm is None):
            bad("support", "a support is required" if wanted.support else "support not asked for")
        if step.support_arm is not None and step.support_arm == step.place_arm:
            bad("place and support", f"arm {step.place_arm} both places and supports")
        item = supply.get(step.supply)
        brick = design.bricks[step.brick]
        if item is None:
            bad("supply", f"supply brick {step.supply} is not in the plan's supply")
        elif sorted((item.h, item.w)) != sorted((brick.h, brick.w)):
            bad("type", f"supply {item.h}x{item.w} for a {brick.h}x{brick.w} brick")
        found += [Violation(number, "transfer", d) for d in _transfer(step, can_pick)]
    return found


def _supply_uses(plan: TaskPlan, supply: dict[int, SupplyBrick]) -> list[Violation]:
    """A single brick is picked once; a station any number of times, each step counting
    the earlier uses of its slot in ``supply_use``."""
    found = []
    uses: Counter[int] = Counter()
    for step in plan.steps:
        item = supply.get(step.supply)
        if item is not None and not item.station and uses[step.supply] >= 1:
            found.append(Violation(step.step, "supply used once",
                                   f"single supply brick {step.supply} is picked again"))
        if step.supply_use != uses[step.supply]:
            found.append(Violation(step.step, "supply use", f"supply_use {step.supply_use}, but "
                                   f"{uses[step.supply]} earlier steps used slot {step.supply}"))
        uses[step.supply] += 1
    return found


def _transfer(step: TaskStep, can_pick: Callable[[int, int], bool] | None) -> list[str]:
    problems = []
    handed = step.transfer == "handover" and step.pick_arm != step.place_arm
    if step.skill == "place_up" and not handed:
        problems.append("place-up needs a tool-to-tool handover from another arm")
    if step.transfer == "none" and step.pick_arm != step.place_arm:
        problems.append("another arm picked the brick but nothing passes it over")
    if step.transfer != "none" and step.pick_arm == step.place_arm:
        problems.append(f"{step.transfer} from an arm to itself")
    if step.transfer == "relay" and can_pick is not None and can_pick(step.place_arm, step.supply):
        problems.append("relay although the placing arm can pick that supply brick itself")
    if step.transfer == "none" and step.pick_grasp not in (None, step.grasp):
        problems.append("picked with one grasp and placed with another")
    return problems


def _expected(plan: TaskPlan, design: BrickDesign, sequence: AssemblySequence, geometry: Geometry,
              call: SkillCall) -> Array | None:
    """The world tool poses this call must pass through, recomputed from the bricks."""
    offset = plan.plate_offset_studs
    step = plan.steps[call.step]
    seq_step = sequence.steps[call.step]
    target = BrickPose.of(design.bricks[step.brick], offset)
    supply = {s.id: s for s in plan.supply}
    relay = geometry.relay_pose(target.part)
    skill = call.skill
    if skill == "home":
        return None
    if skill == "pick" and call.role == "relay_pick" and relay is not None:
        return geometry.on_brick("pick", relay, Grasp.from_id(step.grasp))
    if skill == "pick":
        item = supply[step.supply]
        short, long = sorted((item.h, item.w))
        pose = BrickPose(short, long, item.x, item.y, 0, item.h > item.w)
        return geometry.on_brick("pick", pose, Grasp.from_id(call.grasp or 0))
    if skill == "handover" and call.role == "relay_put" and relay is not None:
        return geometry.on_brick("place_down", relay, Grasp.from_id(call.grasp or 0))
    if skill == "handover" and call.role == "give":
        return geometry.handover(step.pick_arm, step.place_arm)[0]
    if skill == "handover":
        pick_grasp = step.grasp if step.pick_grasp is None else step.pick_grasp
        return geometry.handover_receive(step.pick_arm, step.place_arm, target.part,
                                         pick_grasp, step.grasp)
    if skill in ("place_down", "place_up"):
        return geometry.on_brick(skill, target, Grasp.from_id(step.grasp))
    held = seq_step.support if step.press_option is None else (
        seq_step.press_options[step.press_option].support
        if 0 <= step.press_option < len(seq_step.press_options) else None)
    if skill in SUPPORT_SKILLS and held is not None:
        s = held
        cell_xyz = (s.x + offset[0], s.y + offset[1], s.z)
        return geometry.on_cell(skill, cell_xyz, (call.grasp or 0) // 7)
    return None


def _skills(plan: TaskPlan, design: BrickDesign, sequence: AssemblySequence, cell: Workcell
            ) -> list[Violation]:
    found = []
    geometry = Geometry(cell)
    by_arm: dict[int, list[SkillCall]] = {}
    moving = []
    for call in plan.skills:
        by_arm.setdefault(call.arm, []).append(call)
        if call.waypoints:
            moving.append(call)
        elif call.skill in ("pick", "place_down", "place_up", "handover", "support_top",
                            "support_bottom", "home"):
            found.append(Violation(call.step, "waypoints",
                                   f"skill {call.id} {call.skill} has none"))
    found += _reachability(moving, cell)
    for call in moving:
        found += _geometry(plan, design, sequence, geometry, call)
    for calls in by_arm.values():
        found += _perception(calls)
    steps_with_place = Counter(c.step for c in plan.skills if c.skill in ("place_down", "place_up"))
    for number in range(len(plan.steps)):
        if steps_with_place[number] != 1:
            found.append(Violation(number, "skills", f"{steps_with_place[number]} place skills"))
    return found


def _reachability(calls: list[SkillCall], cell: Workcell) -> list[Violation]:
    """Forward kinematics of every waypoint's joints (one batch per arm) against its pose."""
    found = []
    for arm in cell.arms:
        mine = [c for c in calls if c.arm == arm.index]
        rows = [(c, w) for c in mine for w in c.waypoints]
        if not rows:
            continue
        if any(len(w.q_rad) != arm.chain.dof for _, w in rows):
            return [Violation(None, "joints", f"arm {arm.name}: wrong number of joints")]
        q = np.array([w.q_rad for _, w in rows])
        stated = np.array([_pose(w.position_m, w.quaternion_xyzw) for _, w in rows])
        pos, rot = pose_errors(arm.fk_world(q), stated)
        inside = arm.chain.within_limits(q)
        bad = (pos > POSITION_TOLERANCE_M) | (rot > ROTATION_TOLERANCE_RAD)
        for index in np.flatnonzero(bad | ~inside):
            call = rows[index][0]
            detail = "outside the joint limits" if not inside[index] else (
                f"joints miss their pose by {pos[index] * 1000:.3f} mm, "
                f"{np.degrees(rot[index]):.3f} deg")
            found.append(Violation(call.step, "joint limits" if not inside[index]
                                   else "reachability",
                                   f"skill {call.id} {call.skill}: {detail}"))
    return found


def _geometry(plan: TaskPlan, design: BrickDesign, sequence: AssemblySequence,
              geometry: Geometry, call: SkillCall) -> list[Violation]:
    expected = _expected(plan, design, sequence, geometry, call)
    if expected is None:
        return []
    stated = np.array([_pose(w.position_m, w.quaternion_xyzw) for w in call.waypoints])
    if expected.shape != stated.shape:
        return [Violation(call.step, "pattern", f"skill {call.id} {call.skill}: "
                          f"{len(stated)} waypoints, pattern has {len(expected)}")]
    pos, rot = pose_errors(stated, expected)
    if pos.max() > POSITION_TOLERANCE_M or rot.max() > ROTATION_TOLERANCE_RAD:
        return [Violation(call.step, "geometry",
                          f"skill {call.id} {call.skill} is {pos.max() * 1000:.3f} mm off "
                          "the pose its brick and grasp call for")]
    return []


def _pose(position: tuple[float, ...], quaternion: tuple[float, ...]) -> Array:
    out = np.eye(4)
    out[:3, :3] = quaternion_to_matrix(list(quaternion))
    out[:3, 3] = position
    return out


def _perception(calls: list[SkillCall]) -> list[Violation]:
    found = []
    for index, call in enumerate(calls):
        before = PERCEPTION_BEFORE.get(call.skill)
        if before and (index == 0 or calls[index - 1].skill != before):
            found.append(Violation(call.step, "perception", f"{call.skill} (skill {call.id}) "
                                                            f"without {before} before it"))
        after = PERCEPTION_AFTER.get(call.skill, ())
        following = tuple(c.skill for c in calls[index + 1:index + 1 + len(after)])
        if after and following != after:
            found.append(Violation(call.step, "perception", f"{call.skill} (skill {call.id}) "
                                                            f"not followed by {', '.join(after)}"))
    return found


def _dependencies(plan: TaskPlan) -> list[Violation]:
    n = len(plan.skills)
    found = []
    edges: dict[int, list[int]] = {i: [] for i in range(n)}
    last: dict[int, int] = {}
    if [c.id for c in plan.skills] != list(range(n)):
        return [Violation(None, "ids", "skill ids are not 0..n-1 in order")]
    for call in plan.skills:
        if call.arm in last:
            edges[last[call.arm]].append(call.id)
        last[call.arm] = call.id
    for dep in plan.dependencies:
        if not (0 <= dep.before < n and 0 <= dep.after < n) or dep.before == dep.after:
            found.append(Violation(None, "dependency", f"{dep.before} -> {dep.after} is invalid"))
            continue
        edges[dep.before].append(dep.after)
    if _has_cycle(edges):
        return [*found, Violation(None, "dependency",
                                  "the arms' orders and dependencies form a cycle")]
    return found + _restocking(plan, edges)


def _restocking(plan: TaskPlan, edges: dict[int, list[int]]) -> list[Violation]:
    """Picks of one supply slot: at most one per step, and each pick of a station strictly
    after the previous one (whichever arms), so the operator refills it in between."""
    found = []
    stations = {s.id for s in plan.supply if s.station}
    picks: dict[int, list[SkillCall]] = {}
    per_step: Counter[tuple[int, int]] = Counter()
    for call in plan.skills:
        if call.skill == "pick" and call.role != "relay_pick" and call.supply is not None:
            picks.setdefault(call.supply, []).append(call)
            per_step[(call.supply, call.step)] += 1
    for (slot, step), count in sorted(per_step.items()):
        if count > 1:
            found.append(Violation(step, "restock", f"supply slot {slot} is picked {count} "
                                   "times in one step"))
    for slot in sorted(stations & set(picks)):
        ordered = sorted(picks[slot], key=lambda c: (c.step, c.id))
        for before, after in pairwise(ordered):
            same_arm_in_order = before.arm == after.arm and before.id < after.id
            if before.step != after.step and not (
                    same_arm_in_order or _reaches(edges, before.id, after.id)):
                found.append(Violation(after.step, "restock", f"the pick of station {slot} "
                                       f"(skill {after.id}) may run before its previous pick "
                                       f"(skill {before.id}) has taken the brick"))
    return found


def _reaches(edges: dict[int, list[int]], start: int, goal: int) -> bool:
    seen, frontier = {start}, [start]
    while frontier:
        node = frontier.pop()
        for nxt in edges[node]:
            if nxt == goal:
                return True
            if nxt not in seen:
                seen.add(nxt)
                frontier.append(nxt)
    return False


def _has_cycle(edges: dict[int, list[int]]) -> bool:
    indegree = Counter(v for targets in edges.values() for v in targets)
    ready = [v for v in edges if indegree[v] == 0]
    seen = 0
    while ready:
        node = ready.pop()
        seen += 1
        for nxt in edges[node]:
            indegree[nxt] -= 1
            if indegree[nxt] == 0:
                ready.append(nxt)
    return seen != len(edges)
