"""Skills as waypoint patterns: fixed sequences of tool poses relative to the contact pose.

Each manipulation skill is a short list of waypoints, each an offset from the tool pose at
contact (see :mod:`p2p_core.robotics.placement`): ``back`` along the tool axis away from the
contact, ``lift`` along world z, and the insert-and-twist rotation about the tool's y axis
(the grasped side), by ``twist`` times the cell's twist angle. From below, the tool is level
and twists the other way (its tip down, its back up) so that the wide force sensor behind it
rises instead of swinging into the plate, and it retreats downwards by the short ``above``
offset only. Perception skills have no waypoints: they run where the arm is.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from p2p_core.robotics.cell import SkillGeometry
from p2p_core.robotics.placement import Hold
from p2p_core.robotics.skill_sets import PERCEPTION_SKILLS as PERCEPTION_SKILLS  # kept here too
from p2p_core.robotics.spatial import Array, pose, rot_y

ManipulationSkill = Literal[
    "pick", "place_down", "place_up", "support_top", "support_bottom",
    "handover_give", "handover_receive",
]


@dataclass(frozen=True)
class WaypointSpec:
    name: str
    back_m: float = 0.0
    lift_m: float = 0.0
    twist: int = 0  # -1, 0 or +1 times the cell's twist angle


@dataclass(frozen=True)
class SkillPattern:
    skill: ManipulationSkill
    hold: Hold
    waypoints: tuple[WaypointSpec, ...]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(w.name for w in self.waypoints)


def skill_patterns(geometry: SkillGeometry) -> dict[ManipulationSkill, SkillPattern]:
    """The waypoint pattern of every manipulation skill for one cell's skill geometry."""
    approach, above, lift = geometry.approach_m, geometry.above_m, geometry.twist_lift_m
    from_above = (
        WaypointSpec("approach", lift_m=approach),
        WaypointSpec("above", lift_m=above),
        WaypointSpec("down"),
        WaypointSpec("twist", twist=1),
        WaypointSpec("twist_up", lift_m=lift, twist=1),
    )
    from_below = (
        WaypointSpec("approach", back_m=approach, lift_m=-above),
        WaypointSpec("below", lift_m=-above),
        WaypointSpec("up"),
        WaypointSpec("twist", twist=-1),
        WaypointSpec("twist_down", lift_m=-above, twist=-1),
    )
    patterns: dict[ManipulationSkill, SkillPattern] = {
        "pick": SkillPattern("pick", "top", from_above),
        "place_down": SkillPattern("place_down", "top", from_above),
        # A handover is a place-down onto the other arm's tool (same axis and twist).
        "handover_give": SkillPattern("handover_give", "top", from_above),
        "place_up": SkillPattern("place_up", "bottom", from_below),
        "support_top": SkillPattern("support_top", "top", from_above[:3]),
        "support_bottom": SkillPattern("support_bottom", "bottom", from_below[:3]),
        "handover_receive": SkillPattern("handover_receive", "bottom", (
            WaypointSpec("approach", lift_m=-approach), WaypointSpec("hold"))),
    }
    return patterns


def waypoint_chains(pattern: SkillPattern, contacts: Array, twist_rad: float) -> Array:
    """:func:`waypoint_poses` for many contact poses ``(M, 4, 4)``: ``(M, k, 4, 4)``."""
    result = np.empty((len(contacts), len(pattern.waypoints), 4, 4))
    tool_axis = contacts[:, :3, 2]
    for index, spec in enumerate(pattern.waypoints):
        moved = contacts @ pose(rot_y(spec.twist * twist_rad)) if spec.twist else contacts.copy()
        moved[:, :3, 3] += -tool_axis * spec.back_m
        moved[:, 2, 3] += spec.lift_m
        result[:, index] = moved
    return result


def waypoint_poses(pattern: SkillPattern, contact: Array, twist_rad: float) -> Array:
    """World tool poses ``(k, 4, 4)`` of a pattern around a contact pose ``(4, 4)``."""
    result = np.empty((len(pattern.waypoints), 4, 4))
    tool_axis = contact[:3, 2]
    for index, spec in enumerate(pattern.waypoints):
        moved = contact @ pose(rot_y(spec.twist * twist_rad)) if spec.twist else contact.copy()
        moved[:3, 3] += -tool_axis * spec.back_m + np.array([0.0, 0.0, spec.lift_m])
        result[index] = moved
    return result
