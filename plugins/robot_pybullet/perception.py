"""The perception skills in simulation: what each one looks at in the twin, and what it finds.

- **detect-pick** (in-finger camera, after a pick): the arm's tool holds the brick it should,
  at the grasp the plan recorded (tool-from-brick pose within tolerance);
- **detect-place** (after a press): the brick the arm just placed lies at its target;
- **detect-anomaly** (third-view camera against the design): every brick placed so far lies at
  its target (pose tolerance);
- **detect-error** (knob offset, before a pick or a press): the offset between where the tool
  will take or put the brick and where it should: for a pick, the supply brick's pose against
  the planned one; for a press, the held brick's pose at the press configuration (the tool
  pose there times the actual grasp) against the target.

What each skill expects comes from the plan (:class:`PlanFacts`); what it sees comes from the
twin. A pose is *off* when its position differs by more than ``position_m`` or its
orientation by more than ``angle_rad`` (up to the half-turn symmetries of a box); off by more
than ``missing_m`` it is *missing*, else *displaced* (sideways) or *loose* (in place but
lifted or tilted: unseated).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from p2p_core.artifacts.execution import Detection, Expected, Problem
from p2p_core.artifacts.motion import MotionPlan, SceneEvent
from p2p_core.motion.scene import matrix_to_pose, pose_to_matrix
from p2p_core.robotics.skill_sets import PERCEPTION_SKILLS
from p2p_core.robotics.spatial import Array
from p2p_plugins.robot_pybullet.twin import TwinScene

Sizes = Sequence[float] | None

SIZE_MATCH_M = 0.0005


def _cube_rotations() -> list[Array]:
    """The 24 rotations that map a box's axes onto its axes (signed permutations)."""
    out = []
    for order in itertools.permutations(range(3)):
        for signs in itertools.product((1.0, -1.0), repeat=3):
            matrix = np.zeros((3, 3))
            matrix[range(3), order] = signs
            if np.linalg.det(matrix) > 0:
                out.append(matrix)
    return out


_RELABEL = _cube_rotations()
_RELABEL_STACK = np.stack(_RELABEL)
_RELABEL_ABS = np.abs(_RELABEL_STACK)


@dataclass(frozen=True)
class Tolerance:
    position_m: float = 0.001
    angle_rad: float = float(np.radians(1.0))
    missing_m: float = 0.016


@dataclass(frozen=True)
class Fix:
    """What a recovery that fixes a finding does: the brick ``key`` is put at ``pose``
    (world) or, for ``held``, into ``arm``'s tool at ``pose`` (tool from brick)."""

    expected: Expected
    key: str
    arm: int
    pose: Array


@dataclass(frozen=True)
class Finding:
    detection: Detection
    fix: Fix


def brick_index(key: str) -> int:
    kind, _, number = key.partition(":")
    return int(number) if kind in ("design", "fixed") and number.isdigit() else -1


def pose_difference(actual: Array, wanted: Array, actual_size: Sizes = None,
                    wanted_size: Sizes = None) -> tuple[float, float]:
    """Position (m) and rotation (rad) between two boxes, the same box whichever of its
    axes a pose calls x, y, z: a 1x2 brick lying along y in one and turned 90 degrees with
    its sizes swapped in the other are one box."""
    position = float(np.linalg.norm(actual[:3, 3] - wanted[:3, 3]))
    size_a = np.asarray(actual_size if actual_size is not None else (1.0, 2.0, 3.0))
    size_w = np.asarray(wanted_size if wanted_size is not None else size_a)
    # all 24 relabellings at once (the twin asks this tens of thousands of times a run):
    # trace(R_k A^T W) for each relabelling R_k whose sizes match
    fits = np.abs(_RELABEL_ABS @ size_a - size_w).max(axis=1) <= SIZE_MATCH_M
    if not fits.any():
        return position, float(np.pi)
    turn = actual[:3, :3].T @ wanted[:3, :3]
    traces = np.einsum("kij,ji->k", _RELABEL_STACK[fits], turn)
    angles = np.arccos(np.clip((traces - 1.0) / 2.0, -1.0, 1.0))
    return position, float(min(np.pi, angles.min()))


def as_box(wanted: Array, wanted_size: Sequence[float], size: Sequence[float]) -> Array:
    """The pose ``wanted`` (of a box with sizes ``wanted_size``) for the same box described
    with sizes ``size``: its axes relabelled (a supply brick lying along y that becomes a
    design brick along x keeps its own axes)."""
    size_a, size_w = np.asarray(size), np.asarray(wanted_size)
    best, chosen = np.inf, np.eye(3)
    for relabel in _RELABEL:
        if np.max(np.abs(np.abs(relabel) @ size_a - size_w)) > SIZE_MATCH_M:
            continue
        angle = float(np.arccos(np.clip((np.trace(relabel) - 1.0) / 2.0, -1.0, 1.0)))
        if angle < best:
            best, chosen = angle, relabel
    out = wanted.copy()
    out[:3, :3] = wanted[:3, :3] @ chosen
    return out


def classify(actual: Array, wanted: Array, tolerance: Tolerance, actual_size: Sizes = None,
             wanted_size: Sizes = None) -> tuple[Problem | None, float, float]:
    position, angle = pose_difference(actual, wanted, actual_size, wanted_size)
    if position <= tolerance.position_m and angle <= tolerance.angle_rad:
        return None, position, angle
    if position > tolerance.missing_m:
        return "missing", position, angle
    sideways = float(np.linalg.norm(actual[:2, 3] - wanted[:2, 3]))
    return ("displaced" if sideways > tolerance.position_m else "loose"), position, angle


@dataclass
class PlanFacts:
    """Per segment of the plan: what its arm holds at its start (key, tool-from-brick), the
    brick it released last, and its next segment that picks, places or hands over."""

    held: dict[int, tuple[str, Array] | None] = field(default_factory=dict)
    released: dict[int, str | None] = field(default_factory=dict)
    next_event: dict[int, tuple[int, SceneEvent] | None] = field(default_factory=dict)

    @classmethod
    def of(cls, plan: MotionPlan) -> PlanFacts:
        facts = cls()
        n_arms = len(plan.arms)
        holding: list[tuple[str, Array] | None] = [None] * n_arms
        released: list[str | None] = [None] * n_arms
        for segment in plan.segments:
            arm = segment.arm
            facts.held[segment.index] = holding[arm]
            facts.released[segment.index] = released[arm]
            for event in segment.events:
                _replay(event, holding, released)
            if segment.events:  # a dwell right after sees the state after the events
                facts.released[segment.index] = released[arm]
        for arm in range(n_arms):
            upcoming: tuple[int, SceneEvent] | None = None
            for segment in reversed([s for s in plan.segments if s.arm == arm]):
                facts.next_event[segment.index] = upcoming
                mine = [e for e in segment.events if e.arm == arm and e.kind != "restock"]
                if mine:
                    upcoming = (segment.index, mine[0])
        return facts


def _replay(event: SceneEvent, holding: list[tuple[str, Array] | None],
            released: list[str | None]) -> None:
    if event.kind == "attach":
        assert event.tool_from_object is not None
        holding[event.arm] = (event.key, pose_to_matrix(event.tool_from_object))
    elif event.kind == "detach":
        holding[event.arm] = None
        released[event.arm] = event.key
    elif event.kind == "handover":
        assert event.to_arm is not None and event.tool_from_object is not None
        holding[event.arm] = None
        holding[event.to_arm] = (event.key, pose_to_matrix(event.tool_from_object))


ToolPose = Callable[[int, Array], Array]


class Perception:
    """Runs the perception skills on the twin; counts the checks, keeps the largest
    detect-error offset seen."""

    def __init__(self, twin: TwinScene, plan: MotionPlan, tool_pose_at: ToolPose,
                 tolerance: Tolerance | None = None):
        self.twin = twin
        self.facts = PlanFacts.of(plan)
        self.targets = {t.key: pose_to_matrix(t.pose) for t in plan.targets}
        self.sizes = {t.key: t.size_m for t in plan.targets}
        self.tool_pose_at = tool_pose_at
        self.tolerance = tolerance or Tolerance()
        self.counts: dict[str, int] = dict.fromkeys(PERCEPTION_SKILLS, 0)
        self.max_error_m = 0.0

    def run(self, skill: str, segment: int, arm: int, t: float, placed: Iterable[str],
            skip: set[str], press_q: Callable[[int], Array]) -> list[Finding]:
        """The findings of one perception skill (``skill`` as in the task plan) run by
        ``arm`` at the end of dwell ``segment``. ``placed``: bricks released so far;
        ``skip``: bricks a recovery is already working on; ``press_q``: the final joints of
        a segment (where the next pick or press happens)."""
        if skill not in self.counts:
            return []
        self.counts[skill] += 1
        if skill == "detect_pick":
            found = self._pick(segment, arm, t)
        elif skill == "detect_place":
            key = self.facts.released[segment]
            found = [] if key is None else self._placed([key], arm, t, skill)
        elif skill == "detect_anomaly":
            found = self._placed(sorted(placed), arm, t, skill)
        else:
            found = self._error(segment, arm, t, press_q)
        return [f for f in found if f.detection.key not in skip]

    def body_target(self, key: str) -> Array:
        """Brick ``key``'s target as a pose of its twin body (see :func:`as_box`)."""
        size = self.twin.bricks[key].size
        return as_box(self.targets[key], self.sizes[key], size)

    def compare(self, key: str, wanted: Array) -> tuple[Problem | None, float, float]:
        """Brick ``key`` of the twin against a pose of its design box."""
        size = self.twin.bricks[key].size
        return classify(self.twin.brick_pose(key), wanted, self.tolerance, size,
                        self.sizes.get(key, size))

    def _detection(self, skill: str, arm: int, t: float, key: str, problem: Problem,
                   expected: Expected, position: float, angle: float,
                   target: Array | None) -> Detection:
        return Detection(skill=skill, arm=arm, time_s=round(t, 6), brick=brick_index(key),
                         key=key, problem=problem, expected=expected,
                         position_error_m=round(position, 6), angle_error_rad=round(angle, 6),
                         target=None if target is None else matrix_to_pose(target))

    def _pick(self, segment: int, arm: int, t: float) -> list[Finding]:
        expected = self.facts.held[segment]
        if expected is None:
            return []
        key, grasp = expected
        if self.twin.held[arm] != key:
            detection = self._detection("detect_pick", arm, t, key, "not_held", "held",
                                        0.0, 0.0, None)
            return [Finding(detection, Fix("held", key, arm, grasp))]
        actual = self.twin.bricks[key].tool_from_box
        assert actual is not None
        problem, position, angle = classify(actual, grasp, self.tolerance)
        if problem is None:
            return []
        detection = self._detection("detect_pick", arm, t, key, "slipped", "held", position,
                                    angle, None)
        return [Finding(detection, Fix("held", key, arm, grasp))]

    def _placed(self, keys: list[str], arm: int, t: float, skill: str) -> list[Finding]:
        found = []
        for key in keys:
            target = self.targets.get(key)
            if target is None or key not in self.twin.bricks:
                continue
            problem, position, angle = self.compare(key, target)
            if problem is not None:
                detection = self._detection(skill, arm, t, key, problem, "placed", position,
                                            angle, target)
                found.append(Finding(detection, Fix("placed", key, arm,
                                                    self.body_target(key))))
        return found

    def _error(self, segment: int, arm: int, t: float,
               press_q: Callable[[int], Array]) -> list[Finding]:
        upcoming = self.facts.next_event[segment]
        if upcoming is None or upcoming[1].kind == "handover":
            return []
        index, event = upcoming
        if event.kind == "attach":
            planned = pose_to_matrix(event.world_pose)
            if event.object not in self.twin.bricks:
                return []
            actual, key = self.twin.brick_pose(event.object), event.object
            expected: Expected = "supply"
            fix = Fix("supply", key, arm, planned)
        else:
            key = event.key
            planned = self.targets.get(key, pose_to_matrix(event.world_pose))
            holding = self.facts.held[index]
            if self.twin.held[arm] != key:
                if holding is None:
                    return []
                detection = self._detection("detect_error", arm, t, key, "not_held", "held",
                                            0.0, 0.0, None)
                return [Finding(detection, Fix("held", key, arm, holding[1]))]
            grasp = self.twin.bricks[key].tool_from_box
            assert grasp is not None
            actual = self.tool_pose_at(arm, press_q(index)) @ grasp
            expected = "held"
            fix = Fix("held", key, arm, holding[1] if holding is not None else grasp)
        size = self.twin.bricks[key].size
        problem, position, angle = classify(actual, planned, self.tolerance, size,
                                            self.sizes.get(key, size))
        self.max_error_m = max(self.max_error_m, position)
        if problem is None:
            return []
        if expected == "held":
            problem = "slipped"
        detection = self._detection("detect_error", arm, t, key, problem, expected,
                                    position, angle, planned if expected != "held" else None)
        return [Finding(detection, fix)]
