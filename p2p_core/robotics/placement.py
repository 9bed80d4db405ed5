"""Where bricks are: plate coordinates, brick poses, grasps and the tool frame at contact.

Plate studs: stud ``(i, j)`` has its centre at plate corner + pitch * (i + 0.5, j + 0.5) along
the plate's x and y axes; layer ``k`` spans plate top + H * [k, k + 1].

A brick is a *part* (short side ``a``, long side ``b``) at a yaw of 0 (long side along plate
y, i.e. ``h = a``, ``w = b``) or 90 degrees (``h = b``, ``w = a``). Grasps are defined in the
part's own frame, so the same grasp index means the same physical side of the brick at the
supply and at the target whatever its yaw. Grasp ``(side, offset)`` has index
``side * 7 + offset`` (APEX-MR's numbering): side 0 is the part's -x face, 1 its -y face, 2
its +x face, 3 its +y face; the tool spans two studs along the side, so a side of ``L`` studs
has ``min(7, L - 1)`` offsets (one if ``L <= 2``).

Tool frame at contact (z = tool axis, pointing out of the flange):

- ``top`` hold (pick, place-down, support-top, handover giver): z points down, x along the
  inward normal of the grasped side; the tool centre point is on the brick's top face above
  the first stud row of that side, centred on the two-stud window of the offset.
- ``bottom`` hold (place-up, support-bottom, handover receiver): the tool comes in level,
  z along the inward normal, x up; the tool centre point is on the brick's bottom face.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from p2p_core.bricks import Brick
from p2p_core.robotics.cell import PlateSpec
from p2p_core.robotics.spatial import Array

Hold = Literal["top", "bottom"]
MAX_OFFSETS = 7
N_SIDES = 4
N_GRASP_SLOTS = N_SIDES * MAX_OFFSETS
_NORMALS = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])


@dataclass(frozen=True)
class Grasp:
    side: int
    offset: int

    @property
    def id(self) -> int:
        return self.side * MAX_OFFSETS + self.offset

    @classmethod
    def from_id(cls, grasp_id: int) -> Grasp:
        return cls(*divmod(grasp_id, MAX_OFFSETS))


def offsets_along(length: int) -> int:
    return 1 if length <= 2 else min(MAX_OFFSETS, length - 1)


def part_grasps(short: int, long: int) -> tuple[Grasp, ...]:
    """Every grasp of a part: sides 0 and 2 run along the long side, 1 and 3 the short."""
    grasps = []
    for side in range(N_SIDES):
        length = long if side % 2 == 0 else short
        grasps += [Grasp(side, k) for k in range(offsets_along(length))]
    return tuple(grasps)


def _window_centre(length: int, offset: int) -> float:
    return 0.5 * length if length <= 2 else offset + 1.0


def grasp_point_part(short: int, long: int, grasp: Grasp) -> tuple[Array, Array]:
    """Contact point (studs, from the part's centre) and inward normal, in the part frame."""
    a, b = short, long
    side, k = grasp.side, grasp.offset
    if side in (0, 2):
        v = -b / 2 + _window_centre(b, k)
        u = -a / 2 + 0.5 if side == 0 else a / 2 - 0.5
    else:
        u = -a / 2 + _window_centre(a, k)
        v = -b / 2 + 0.5 if side == 1 else b / 2 - 0.5
    return np.array([u, v]), _NORMALS[side].copy()


@dataclass(frozen=True)
class BrickPose:
    """A brick on the plate (plate studs and layers); ``turned`` = long side along plate x."""

    short: int
    long: int
    x: int
    y: int
    z: int
    turned: bool

    @classmethod
    def of(cls, brick: Brick, offset: tuple[int, int] = (0, 0)) -> BrickPose:
        short, long = min(brick.h, brick.w), max(brick.h, brick.w)
        return cls(short, long, brick.x + offset[0], brick.y + offset[1], brick.z,
                   turned=brick.h > brick.w)

    @property
    def h(self) -> int:
        return self.long if self.turned else self.short

    @property
    def w(self) -> int:
        return self.short if self.turned else self.long

    @property
    def part(self) -> tuple[int, int]:
        return (self.short, self.long)

    @property
    def centre_studs(self) -> Array:
        return np.array([self.x + self.h / 2.0, self.y + self.w / 2.0])

    def part_to_plate(self, vector: Array) -> Array:
        """Rotate a part-frame 2-vector into plate axes (90 degrees when turned)."""
        if not self.turned:
            return vector
        return np.array([-vector[1], vector[0]])


class PlateFrame:
    """Plate studs and layers to world coordinates."""

    def __init__(self, spec: PlateSpec):
        self.spec = spec
        c, s = np.cos(spec.yaw_rad), np.sin(spec.yaw_rad)
        self.rotation2 = np.array([[c, -s], [s, c]])
        half = np.asarray(spec.size_studs, dtype=float) * spec.stud_pitch_m / 2.0
        self.corner = np.asarray(spec.center_m[:2]) - self.rotation2 @ half
        self.top_z = spec.center_m[2]

    def studs_to_world_xy(self, studs: Array) -> Array:
        """Plate coordinates in studs (stud i's centre is i + 0.5) to world x, y."""
        scaled = np.asarray(studs) * self.spec.stud_pitch_m
        result: Array = self.corner + scaled @ self.rotation2.T
        return result

    def direction_to_world(self, vector: Array) -> Array:
        result: Array = np.asarray(vector) @ self.rotation2.T
        return result

    def layer_bottom_z(self, layer: int) -> float:
        return self.top_z + layer * self.spec.brick_height_m

    def layer_top_z(self, layer: int) -> float:
        return self.top_z + (layer + 1) * self.spec.brick_height_m


def tool_frame(point: Array, inward_xy: Array, hold: Hold) -> Array:
    """The tool pose at contact: tool centre point at ``point``; see the module docstring."""
    normal = np.array([inward_xy[0], inward_xy[1], 0.0])
    normal /= np.linalg.norm(normal)
    up = np.array([0.0, 0.0, 1.0])
    if hold == "top":
        z_axis, x_axis = -up, normal
    else:
        z_axis, x_axis = normal, up
    y_axis = np.cross(z_axis, x_axis)
    frame = np.eye(4)
    frame[:3, 0], frame[:3, 1], frame[:3, 2], frame[:3, 3] = x_axis, y_axis, z_axis, point
    return frame


def part_contact(part: tuple[int, int], grasp: Grasp, hold: Hold, plate: PlateSpec) -> Array:
    """The tool pose at contact in the brick's own frame (origin at its bottom centre, x
    along the short side, z up): where a grasp holds a brick wherever the brick is."""
    point, normal = grasp_point_part(part[0], part[1], grasp)
    z = plate.brick_height_m if hold == "top" else 0.0
    xy = point * plate.stud_pitch_m
    return tool_frame(np.array([xy[0], xy[1], z]), normal, hold)


def grasp_frame(plate: PlateFrame, brick: BrickPose, grasp: Grasp, hold: Hold) -> Array:
    """Tool pose at contact for ``grasp`` on ``brick``: top face (top hold) or bottom face."""
    point_part, normal_part = grasp_point_part(brick.short, brick.long, grasp)
    studs = brick.centre_studs + brick.part_to_plate(point_part)
    xy = plate.studs_to_world_xy(studs)
    z = plate.layer_top_z(brick.z) if hold == "top" else plate.layer_bottom_z(brick.z)
    normal = plate.direction_to_world(brick.part_to_plate(normal_part))
    return tool_frame(np.array([xy[0], xy[1], z]), normal, hold)


def grasp_frames(plate: PlateFrame, bricks: list[BrickPose], grasps: list[Grasp], hold: Hold
                 ) -> Array:
    """:func:`grasp_frame` for many (brick, grasp) pairs at once: ``(M, 4, 4)``."""
    m = len(bricks)
    centre = np.array([b.centre_studs for b in bricks]).reshape(m, 2)
    turned = np.array([b.turned for b in bricks], dtype=bool)
    layers = np.array([b.z for b in bricks], dtype=float)
    points = np.empty((m, 2))
    normals = np.empty((m, 2))
    for index, (brick, grasp) in enumerate(zip(bricks, grasps, strict=True)):
        points[index], normals[index] = grasp_point_part(brick.short, brick.long, grasp)
    # part frame -> plate axes: a quarter turn where the brick is turned
    points = np.where(turned[:, None], np.stack([-points[:, 1], points[:, 0]], 1), points)
    normals = np.where(turned[:, None], np.stack([-normals[:, 1], normals[:, 0]], 1), normals)
    xy = plate.studs_to_world_xy(centre + points)
    height = plate.spec.brick_height_m
    z = plate.top_z + (layers + (1.0 if hold == "top" else 0.0)) * height
    return tool_frames(np.column_stack([xy, z]), plate.direction_to_world(normals), hold)


def tool_frames(points: Array, inward_xy: Array, hold: Hold) -> Array:
    """:func:`tool_frame` for ``points (M, 3)`` and ``inward_xy (M, 2)``."""
    m = len(points)
    n = inward_xy / np.linalg.norm(inward_xy, axis=1, keepdims=True)
    frames = np.zeros((m, 4, 4))
    frames[:, 3, 3] = 1.0
    frames[:, :3, 3] = points
    # y = z x x is (ny, -nx, 0) for both holds
    frames[:, 0, 1], frames[:, 1, 1] = n[:, 1], -n[:, 0]
    if hold == "top":
        frames[:, 0, 0], frames[:, 1, 0] = n[:, 0], n[:, 1]
        frames[:, 2, 2] = -1.0
    else:
        frames[:, 2, 0] = 1.0
        frames[:, 0, 2], frames[:, 1, 2] = n[:, 0], n[:, 1]
    return frames


def cell_frame(plate: PlateFrame, x: int, y: int, z: int, side: int, hold: Hold) -> Array:
    """Tool pose on one stud cell (supports): its top face (top) or bottom face (bottom),
    the tool coming from ``side`` (0: from -x, 1: from -y, 2: from +x, 3: from +y)."""
    xy = plate.studs_to_world_xy(np.array([x + 0.5, y + 0.5]))
    height = plate.layer_top_z(z) if hold == "top" else plate.layer_bottom_z(z)
    normal = plate.direction_to_world(_NORMALS[side])
    return tool_frame(np.array([xy[0], xy[1], height]), normal, hold)
