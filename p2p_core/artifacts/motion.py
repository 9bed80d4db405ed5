"""Joint-space motions for every skill of the task plan: the sequential motion plan.

The plan is a list of *segments* in execution order, one arm moving at a time. A segment is
one straight or planned motion of one arm, or a dwell (a perception skill) where it stands:

- ``transit``: a free move between two skills' waypoints (planned, collision-checked);
- ``contact``: a move between two waypoints of one skill (approach, above, down, twist, ...),
  straight in joint space, with the skill's allowed contacts;
- ``retreat``: back out of a contact along the skill's own waypoints (after a support);
- ``dwell``: the arm stands still for the skill's duration.

A trajectory's positions are linear in time between its samples (consumers interpolate them
so); consecutive samples are at most ``sample_spacing_m`` apart in the displacement of any
point of the arm. Scene changes (a brick picked, placed, handed over) are *events* at the end
of the segment that causes them; :mod:`p2p_core.motion.scene` replays them.
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from p2p_core.artifact import Artifact
from p2p_core.bricks import BrickDesign

MotionStatus = Literal[
    "exact", "straight", "approximate", "timeout", "invalid_goal", "invalid_start", "failed",
    "dwell",
]
SegmentKind = Literal["transit", "contact", "retreat", "dwell"]
EventKind = Literal["attach", "detach", "handover", "restock"]


class _Part(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class Pose(_Part):
    position_m: tuple[float, float, float]
    quaternion_xyzw: tuple[float, float, float, float]


class SceneBox(_Part):
    """A brick's collision box (see :mod:`p2p_core.motion.geometry` for the keys)."""

    key: str
    size_m: tuple[float, float, float]
    pose: Pose = Field(description="the box centre in the world frame")


class SceneEvent(_Part):
    """A change of the scene when a segment ends.

    ``attach``: box ``object`` leaves the scene and moves with the arm's tool from now on,
    renamed ``key`` (a supply brick becomes the design brick it is used for). ``detach``: the
    held box stays where it is, as ``key``. ``handover``: the held box moves to ``to_arm``'s
    tool. ``restock``: an operator puts a fresh brick ``key`` (``size_m``) back in a station's
    slot once the arm that picked there has left it. ``tool_from_object`` is the box pose in
    the (new) holder's tool frame, ``world_pose`` the box pose in the world at that instant.
    """

    kind: EventKind
    object: str
    key: str
    arm: int
    to_arm: int | None = None
    tool_from_object: Pose | None = None
    world_pose: Pose
    size_m: tuple[float, float, float] | None = Field(default=None,
                                                       description="the box of a restock")


class Trajectory(_Part):
    joint_names: tuple[str, ...]
    times_s: tuple[float, ...] = Field(description="from the segment's start, increasing")
    positions: tuple[tuple[float, ...], ...]


class MotionSegment(_Part):
    index: int
    skill: int = Field(description="SkillCall id of the task plan")
    skill_name: str = ""
    arm: int
    step: int
    kind: SegmentKind
    start: str = Field(default="", description="waypoint the segment starts at")
    goal: str = Field(default="", description="waypoint the segment ends at")
    status: MotionStatus
    trajectory: Trajectory | None = None
    duration_s: float = Field(default=0.0, ge=0)
    allowed: tuple[str, ...] = Field(
        default=(), description="boxes (and other arms' parts) this arm's tool may touch "
        "during the segment: the skill's tool contact set")
    allowed_held: tuple[str, ...] = Field(
        default=(), description="what the brick in this arm's tool may touch")
    events: tuple[SceneEvent, ...] = ()
    pieces: int = Field(default=1, description="straight pieces of the path (1 = straight)")
    timing: Literal["closed_form", "toppra", "none"] = "none"
    planning_time_s: float = Field(default=0.0, ge=0)
    message: str = ""


class SkillFailure(_Part):
    """A skill motion planning failed on (the probe goes on past it, as if it had worked)."""

    step: int
    skill: int = Field(description="SkillCall id of the task plan")
    status: MotionStatus
    message: str
    blocked_by: int | None = Field(
        default=None, description="the other arm (index), where it alone was in the way")


class MotionPlan(Artifact):
    kind: Literal["MotionPlan"] = "MotionPlan"
    found: bool
    segments: tuple[MotionSegment, ...] = ()
    failure: str = Field(default="", description="why no plan: names the step and skill")
    failed_step: int | None = None
    failed_skill: int | None = None
    failed_status: MotionStatus | None = None
    failures: tuple[SkillFailure, ...] = Field(
        default=(), description="every skill a probe found failing, the first as failure")
    planner: str = ""
    seed: int = 0
    time_s: float = Field(default=0.0, ge=0)
    design: BrickDesign | None = None
    cell: str = ""
    arms: tuple[str, ...] = ()
    joint_names: tuple[tuple[str, ...], ...] = ()
    home_q_rad: tuple[tuple[float, ...], ...] = ()
    scene: tuple[SceneBox, ...] = Field(
        default=(), description="boxes on the plate before the first segment")
    targets: tuple[SceneBox, ...] = Field(
        default=(), description="where every placed design brick must end up")
    sequential_makespan_s: float = Field(default=0.0, ge=0,
                                         description="one arm moving at a time")
    sample_spacing_m: float = Field(default=0.0, ge=0)
    scene_margin_m: float = 0.0
    arm_margin_m: float = 0.0
    resolution_m: float = 0.0
    velocity_limits_rad_s: tuple[tuple[float, ...], ...] = ()
    acceleration_limits_rad_s2: tuple[tuple[float, ...], ...] = ()
    n_planned: int = Field(default=0, description="transits that needed RRT-Connect")
    n_straight: int = Field(default=0, description="transits that were straight")
    collision_checks: int = Field(
        default=0, description="configurations the world checked to plan this plan's parts "
        "(the probe, each part's walk to its start and repeated queries answered from "
        "memory are not counted)")
