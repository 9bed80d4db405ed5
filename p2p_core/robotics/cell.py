"""The workcell as data: a YAML file validated by pydantic, with URDF paths beside it.

A cell names its robots (URDF, base and tip links, base pose, home joints, which plate edge
holds its supply), the plate (pose of its top surface, size, pitch), the table, the build
area, the handover point, the relay slot and the skill geometry. Another cell is another
YAML file (and URDF), not new code. :class:`Workcell` is the loaded, ready-to-use form.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from p2p_core.errors import ConfigError, P2PError
from p2p_core.pydantic_errors import describe
from p2p_core.robotics.cell_files import default_cell_path as default_cell_path
from p2p_core.robotics.cell_files import resolve_cell as resolve_cell
from p2p_core.robotics.chain import CollisionShape, KinematicChain, with_tool_length
from p2p_core.robotics.ik import IKBatch, IKOptions, IKSolver
from p2p_core.robotics.spatial import Array, invert, pose_xyz_yaw
from p2p_core.robotics.urdf import load_chain
from p2p_core.safe_yaml import read_yaml_file

Vec3 = tuple[float, float, float]
Edge = Literal["x_min", "x_max", "y_min", "y_max"]


class _Strict(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class PlateSpec(_Strict):
    """The baseplate: ``center_m`` is the centre of its top surface in the world frame."""

    size_studs: tuple[int, int] = (48, 48)
    center_m: Vec3
    yaw_rad: float = 0.0
    thickness_m: float = Field(default=0.0032, ge=0)
    stud_pitch_m: float = Field(default=0.008, gt=0)
    brick_height_m: float = Field(default=0.0096, gt=0)


class TableSpec(_Strict):
    """The table's top surface: centre (world) and extent along world x and y."""

    center_m: Vec3
    size_m: tuple[float, float]


class BuildArea(_Strict):
    """Plate studs where designs are built: ``[x0, x1) x [y0, y1)``, up to ``max_layers``."""

    x_studs: tuple[int, int]
    y_studs: tuple[int, int]
    max_layers: int = Field(default=20, ge=1)


class RobotSpec(_Strict):
    name: str
    urdf: str = Field(description="path, relative to the cell file")
    base_link: str
    tip_link: str = Field(description="the tool centre point link")
    base_xyz_m: Vec3 = (0.0, 0.0, 0.0)
    base_yaw_rad: float = 0.0
    home_q_deg: tuple[float, ...]
    supply_edge: Edge
    tcp_beyond_flange_m: float | None = Field(
        default=None, gt=0,
        description="tool centre point distance beyond the flange along the tool axis; moves "
        "the tip link and stretches the tool link's collision shapes to match (default: the "
        "URDF as written)",
    )
    flange_link: str = Field(default="flange", description="where the tool length starts")
    clearance_links: tuple[str, ...] | None = Field(
        default=None,
        description="links whose collision shapes must stay above the table and plate; "
        "default: every link after the second movable joint",
    )


class HandoverSpec(_Strict):
    """Tool-to-tool handover: the brick's bottom centre sits at ``point_m`` (world)."""

    point_m: Vec3


class RelaySpec(_Strict):
    """A free plate spot where one arm can set a brick down for the other (min-corner stud);
    the brick lies with its long side along ``long_axis``."""

    x_stud: int
    y_stud: int
    long_axis: Literal["x", "y"] = "x"


class SkillGeometry(_Strict):
    approach_m: float = Field(default=0.04, gt=0, description="approach offset from contact")
    above_m: float = Field(default=0.01, gt=0, description="last pose before contact")
    twist_deg: float = Field(default=16.0, description="insert-and-twist angle")
    twist_lift_m: float = Field(default=0.015, ge=0, description="retreat after the twist")
    clearance_m: float = Field(default=0.002, ge=0, description="links above table and plate")
    brick_clearance_m: float = Field(
        default=0.005, ge=0,
        description="the receiving arm at the handover: its links' boxes this far from every "
        "brick on the plate at that step (a coarse test that keeps the wrist out of the design)")
    max_joint_jump_rad: float = Field(
        default=1.0, gt=0,
        description="largest change of any joint between two consecutive fine waypoints",
    )


SupplyMode = Literal["auto", "single", "stations"]


class SupplySpec(_Strict):
    """The supply on each arm's band of the plate.

    ``single``: one brick per step (plus spares), each picked once. ``stations``: one slot per
    part (and target orientation) and arm that an operator restocks after every pick, so a
    slot serves any number of steps. ``auto``: single bricks for designs of up to
    ``single_max_steps`` steps when they all fit in the bands, else stations.
    """

    mode: SupplyMode = "auto"
    single_max_steps: int = Field(
        default=40, ge=0,
        description="auto: stations for longer sequences (with single bricks each supply brick "
        "is a capacity row of the MILP, and HiGHS needs seconds from about 60 steps)")
    band_depth_studs: int = Field(default=10, ge=1, description="depth of each supply band")
    gap_studs: int = Field(default=1, ge=0, description="free studs between supply bricks")
    spares_per_type: int = Field(default=0, ge=0, description="extra bricks per type and arm")
    restock_s: float = Field(default=5.0, ge=0, description="operator time to refill a "
                             "station after a pick (a later pick of it waits that long)")
    restock_cost_rad: float = Field(default=0.0, ge=0, description="objective cost added to "
                                    "every pick from a station, in rad of joint motion")


class CellSpec(_Strict):
    name: str
    description: str = ""
    plate: PlateSpec
    table: TableSpec
    build_area: BuildArea
    robots: tuple[RobotSpec, ...] = Field(min_length=1)
    handover: HandoverSpec | None = None
    relay: RelaySpec | None = None
    skills: SkillGeometry = SkillGeometry()
    supply: SupplySpec = SupplySpec()

    @model_validator(mode="after")
    def _unique_names(self) -> CellSpec:
        names = [r.name for r in self.robots]
        if len(set(names)) != len(names):
            raise ValueError(f"robot names must be unique, got {names}")
        x0, x1 = self.build_area.x_studs
        y0, y1 = self.build_area.y_studs
        sx, sy = self.plate.size_studs
        if not (0 <= x0 < x1 <= sx and 0 <= y0 < y1 <= sy):
            raise ValueError(f"build area {self.build_area} is not inside the {sx}x{sy} plate")
        return self


def read_cell_spec(path: str | Path) -> CellSpec:
    path = Path(path)
    data = read_yaml_file(path, "cell file")
    try:
        return CellSpec.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(describe(exc, str(path))) from None


@dataclass(frozen=True, eq=False)
class Arm:
    """One robot of the cell: its chain, where it stands, its home joints and its IK."""

    index: int
    spec: RobotSpec
    chain: KinematicChain
    base: Array
    home_q: Array
    solver: IKSolver
    clearance_links: tuple[str, ...] = field(default=())

    @property
    def name(self) -> str:
        return self.spec.name

    @cached_property
    def base_inverse(self) -> Array:
        return invert(self.base)

    def fk_world(self, q: Array) -> Array:
        result: Array = np.matmul(self.base, self.chain.fk(q))
        return result

    def ik_world(self, targets: Array, q_ref: Array, *, exhaustive: bool = True,
                 reference_only: bool = False) -> IKBatch:
        local = np.matmul(self.base_inverse, targets)
        return self.solver.solve_batch(local, q_ref, exhaustive=exhaustive,
                                       reference_only=reference_only)

    def shape_links(self) -> tuple[str, ...]:
        """The link of each checked shape, in the order of :meth:`shape_lowest_points`."""
        return tuple(link for link in self.clearance_links
                     for _ in self.chain.shapes.get(link, ()))

    def shape_lowest_points(self, q: Array) -> tuple[Array, Array]:
        """World (x, y) of each checked shape's centre and its lowest z, shapes on the last
        axis: both ``(..., S)``."""
        centres, lowest = [], []
        for shape, world in self._checked_shapes(q):
            centre = world[..., :3, 3]
            lowest.append(centre[..., 2] - half_extents(shape.kind, shape.size,
                                                        world[..., :3, :3], axis=2))
            centres.append(centre[..., :2])
        if not lowest:
            batch = tuple(np.shape(q)[:-1])
            return np.zeros((*batch, 0, 2)), np.zeros((*batch, 0))
        return np.stack(centres, axis=-2), np.stack(lowest, axis=-1)

    def shape_boxes(self, q: Array) -> Array:
        """World axis-aligned box ``(min xyz, max xyz)`` of each checked shape: ``(..., S, 6)``."""
        boxes = []
        for shape, world in self._checked_shapes(q):
            centre = world[..., :3, 3]
            half = half_extents(shape.kind, shape.size, world[..., :3, :3])
            boxes.append(np.concatenate([centre - half, centre + half], axis=-1))
        if not boxes:
            return np.zeros((*np.shape(q)[:-1], 0, 6))
        return np.stack(boxes, axis=-2)

    def _checked_shapes(self, q: Array) -> Iterator[tuple[CollisionShape, Array]]:
        """Each checked shape with its world pose at ``q`` (batched like ``q``), in the
        order of :meth:`shape_links`."""
        frames = self.chain.link_frames(q)
        for link in self.clearance_links:
            for shape in self.chain.shapes.get(link, ()):
                yield shape, np.matmul(self.base, np.matmul(frames[link], shape.origin))


def half_extents(kind: str, size: tuple[float, ...], rotation: Array,
                 axis: int | None = None) -> Array:
    """How far a shape reaches from its centre along world x, y and z ``(..., 3)``, or along
    one world ``axis`` only ``(...)`` (2: how far below its centre), for a batch of
    orientations."""
    rows = slice(None) if axis is None else axis
    if kind == "sphere":
        shape = rotation.shape[:-2] if axis is not None else (*rotation.shape[:-2], 3)
        return np.full(shape, size[0])
    if kind == "box":
        result: Array = np.abs(rotation[..., rows, :]) @ (np.asarray(size) / 2.0)
        return result
    radius, length = size
    along = np.abs(rotation[..., rows, 2])
    reach: Array = along * length / 2.0 + radius * np.sqrt(np.clip(1.0 - along**2, 0.0, 1.0))
    return reach


def _default_clearance_links(chain: KinematicChain) -> tuple[str, ...]:
    movable = 0
    links = []
    for segment in chain.segments:
        if segment.axis is not None:
            movable += 1
        if movable >= 2:
            links.append(segment.child_link)
    return tuple(links)


@dataclass(frozen=True, eq=False)
class Workcell:
    spec: CellSpec
    arms: tuple[Arm, ...]
    path: Path | None = None

    @classmethod
    def load(cls, path: str | Path, ik: IKOptions | None = None) -> Workcell:
        path = Path(path)
        return cls.from_spec(read_cell_spec(path), root=path.parent, ik=ik, path=path)

    @classmethod
    def from_spec(cls, spec: CellSpec, *, root: Path, ik: IKOptions | None = None,
                  path: Path | None = None) -> Workcell:
        where = str(path) if path is not None else f"cell {spec.name}"
        arms = tuple(_arm(index, robot, root, ik, where)
                     for index, robot in enumerate(spec.robots))
        return cls(spec, arms, path)

    @property
    def ik_options(self) -> IKOptions:
        return self.arms[0].solver.options

    def with_ik(self, ik: IKOptions) -> Workcell:
        """This cell with other IK options (the chains are kept, the solvers are new)."""
        if ik == self.ik_options:
            return self
        arms = tuple(replace(arm, solver=IKSolver(arm.chain, ik)) for arm in self.arms)
        return Workcell(self.spec, arms, self.path)

    @property
    def name(self) -> str:
        return self.spec.name

    def surface_height(self, xy: Array) -> Array:
        """Height of the highest fixed surface (plate top, else table top) under each point;
        -inf where there is neither."""
        plate, table = self.spec.plate, self.spec.table
        local = _to_plate_frame(xy, plate)
        half = np.asarray(plate.size_studs) * plate.stud_pitch_m / 2.0
        on_plate = np.all(np.abs(local) <= half, axis=-1)
        table_half = np.asarray(table.size_m) / 2.0
        on_table = np.all(np.abs(xy - np.asarray(table.center_m[:2])) <= table_half, axis=-1)
        result: Array = np.where(on_plate, plate.center_m[2],
                                 np.where(on_table, table.center_m[2], -np.inf))
        return result

    def clearance_ok(self, arm: Arm, q: Array) -> Array:
        centres, lowest = arm.shape_lowest_points(q)
        floor = self.surface_height(centres) + self.spec.skills.clearance_m
        result: Array = np.all(lowest >= floor, axis=-1)
        return result


def _arm(index: int, robot: RobotSpec, root: Path, ik: IKOptions | None, where: str) -> Arm:
    """One robot of a cell file (``where``); a problem names the file and the robot's key."""
    key = f"{where}: robots.{index}"
    try:
        chain = load_chain(root / robot.urdf, robot.base_link, robot.tip_link)
    except P2PError as exc:
        raise ConfigError(f"{key}.urdf: {exc}") from None
    if robot.tcp_beyond_flange_m is not None:
        chain = with_tool_length(chain, robot.flange_link, robot.tcp_beyond_flange_m,
                                 f"{key} ({robot.name})")
    if len(robot.home_q_deg) != chain.dof:
        raise ConfigError(f"{key}.home_q_deg: robot {robot.name} has {chain.dof} joints but "
                          f"home_q_deg lists {len(robot.home_q_deg)}")
    home = np.radians(np.asarray(robot.home_q_deg, dtype=float))
    if not chain.within_limits(home):
        raise ConfigError(f"{key}.home_q_deg: robot {robot.name} home is outside its joint "
                          "limits")
    links = robot.clearance_links or _default_clearance_links(chain)
    base = pose_xyz_yaw(list(robot.base_xyz_m), robot.base_yaw_rad)
    return Arm(index, robot, chain, base, home, IKSolver(chain, ik), tuple(links))


def _to_plate_frame(xy: Array, plate: PlateSpec) -> Array:
    c, s = np.cos(plate.yaw_rad), np.sin(plate.yaw_rad)
    d = xy - np.asarray(plate.center_m[:2])
    return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], axis=-1)
