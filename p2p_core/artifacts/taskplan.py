"""Who does what: per assembly step the placing arm, the supporting arm, grasp and supply.

A ``TaskPlan`` is the sequential task plan: skill calls in execution order (each arm runs its
own calls in ``id`` order), the cross-arm dependencies between them, and everything the
motion stage needs to move: the cell, where the design sits on the plate, the supply layout
and, for every manipulation skill, its waypoints as tool poses and joint vectors.
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from p2p_core.artifact import Artifact

SkillName = Literal[
    "pick", "place_down", "place_up", "support_bottom", "support_top", "handover",
    "detect_pick", "detect_place", "detect_anomaly", "detect_error", "move", "wait", "home",
]
Transfer = Literal["none", "handover", "relay"]
SolverStatus = Literal["optimal", "time_limit", "infeasible", "not_run", "error"]


class _Part(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class Waypoint(_Part):
    """One pose of a skill's pattern: the tool centre point in the world frame and the
    arm's joints there (radians, the URDF's joint order)."""

    name: str
    position_m: tuple[float, float, float]
    quaternion_xyzw: tuple[float, float, float, float]
    q_rad: tuple[float, ...]


class SkillCall(_Part):
    id: int
    arm: int = Field(description="index of the robot in the cell")
    skill: SkillName
    step: int
    brick: int | None = None
    grasp: int | None = None
    supply: int | None = None
    role: str = Field(default="", description="e.g. 'give'/'receive' for a handover")
    waypoints: tuple[Waypoint, ...] = ()


class SkillDependency(_Part):
    before: int = Field(description="SkillCall id that must finish first")
    after: int
    reason: str = ""


class SupplyBrick(_Part):
    """A supply slot on the plate (plate studs, layer 0): a single brick laid before the
    build, picked once, or a station that an operator restocks after every pick."""

    id: int
    h: int
    w: int
    x: int
    y: int
    arm: int = Field(description="the arm whose supply band it lies in")
    station: bool = Field(default=False, description="restocked after every pick: later steps "
                          "may pick it again")
    restock_s: float = Field(default=0.0, ge=0, description="operator time to refill the "
                             "station after a pick")


class TaskStep(_Part):
    step: int
    brick: int
    skill: Literal["place_down", "place_up"] = "place_down"
    place_arm: int
    support_arm: int | None = None
    pick_arm: int = Field(description="differs from place_arm on a handover or relay")
    grasp: int = Field(description="side * 7 + offset, in the part's own frame")
    pick_grasp: int | None = None
    support_grasp: int | None = None
    press_option: int | None = Field(default=None, description="for a place-up, the index of "
                                     "the sequence step's press option it is pressed at and "
                                     "held for (None: the step's own press and support)")
    supply: int = Field(description="the supply slot picked from (id in TaskPlan.supply)")
    supply_use: int = Field(default=0, ge=0, description="earlier steps that picked the same "
                            "slot (a station, restocked in between); 0 for a single brick")
    transfer: Transfer = "none"
    cost: float = 0.0
    note: str = ""


class StepIssue(_Part):
    """Why a step cannot be allocated."""

    step: int
    brick: int
    reason: str


AvoidKind = Literal["place", "support", "pick", "handover", "relay"]


class AvoidedChoice(_Part):
    """A choice the allocation must not make again: motion planning failed on it.

    ``place``: ``arm`` placing ``step`` with ``grasp``; ``support``: ``arm`` holding ``step``
    with ``grasp`` (side * 7); ``pick``: ``arm`` picking ``step``'s brick from ``supply``
    with ``grasp``; ``handover`` / ``relay``: ``arm`` giving or receiving ``step``'s brick
    that way.
    """

    step: int
    arm: int
    kind: AvoidKind
    grasp: int | None = None
    supply: int | None = None
    reason: str = Field(default="", description="the motion failure that excluded it")


class TaskPlan(Artifact):
    kind: Literal["TaskPlan"] = "TaskPlan"
    feasible: bool
    reason: str = ""
    issues: tuple[StepIssue, ...] = ()
    steps: tuple[TaskStep, ...] = ()
    skills: tuple[SkillCall, ...] = ()
    dependencies: tuple[SkillDependency, ...] = ()
    cost: float = Field(default=0.0, description="sum of the steps' joint-space costs")
    objective: float = Field(default=0.0, description="cost plus load-balance penalties")
    allocator: str = ""
    time_s: float = Field(default=0.0, ge=0)
    cell: str = Field(default="", description="the cell's name")
    cell_file: str = ""
    arms: tuple[str, ...] = ()
    home_q_rad: tuple[tuple[float, ...], ...] = ()
    plate_offset_studs: tuple[int, int] = Field(
        default=(0, 0), description="design stud (x, y) sits on plate stud (x + dx, y + dy)"
    )
    placement: str = Field(default="", description="how the offset was chosen: 'given', "
                           "'centred', or 'searched' (and what the search found)")
    supply: tuple[SupplyBrick, ...] = ()
    solver_status: SolverStatus = "not_run"
    n_variables: int = 0
    n_constraints: int = 0
    ik_time_s: float = Field(default=0.0, ge=0, description="cost tables (IK) time")
    solve_time_s: float = Field(default=0.0, ge=0, description="MILP build and solve time")
    checked: bool = Field(default=False, description="passed the independent checker")
    avoided: tuple[AvoidedChoice, ...] = Field(
        default=(), description="choices left out because motion planning failed on them in "
        "an earlier allocation of the same sequence")
