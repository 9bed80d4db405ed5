"""The digital twin's scene: its own pybullet client with the cell's arms, plate, table and
one body per brick, and where every brick is (on the plate, in a tool, fallen).

The twin is the truth the perception skills look at: brick poses are read back from
pybullet. Arms are driven by setting their joint states; a held brick is attached
kinematically (its pose is the tool pose times a fixed tool-from-brick transform, set after
every change of the joints); a released brick stays where it is, fixed (clutch power and
brick physics are not simulated). Bricks have visual shapes only: collisions are checked in
the injected collision world (see :mod:`.monitor`), not by pybullet's solver.
"""

from __future__ import annotations

import contextlib
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pybullet

from p2p_core.artifacts.motion import MotionPlan, SceneEvent
from p2p_core.colors import design_colors
from p2p_core.motion.geometry import design_key
from p2p_core.motion.scene import Box, Held, box_from_artifact, restocked_box
from p2p_core.robotics.cell import Workcell
from p2p_core.robotics.spatial import (
    Array,
    invert,
    matrix_to_quaternion,
    pose,
    quaternion_to_matrix,
)

ARM_COLOURS = ((0.93, 0.55, 0.16, 1.0), (0.22, 0.48, 0.85, 1.0), (0.5, 0.7, 0.3, 1.0))
PLATE_COLOUR = (0.25, 0.62, 0.3, 1.0)
TABLE_COLOUR = (0.78, 0.76, 0.72, 1.0)
SUPPLY_COLOUR = (0.95, 0.85, 0.25, 1.0)
FIXED_COLOUR = (0.55, 0.55, 0.58, 1.0)
TABLE_THICKNESS_M = 0.02


@dataclass
class BrickBody:
    """One brick of the twin. ``holder``: the arm holding it, else None (lying still)."""

    key: str
    body: int
    size: tuple[float, float, float]
    holder: int | None = None
    tool_from_box: Array | None = None
    # the same grasp from the URDF's tip link, as pybullet's (position, quaternion)
    link_from_box: tuple[list[float], list[float]] | None = None


class TwinScene:
    """Arms, surfaces and bricks of one cell in a DIRECT pybullet client (no module state)."""

    def __init__(self, cell: Workcell, plan: MotionPlan):
        self.cell = cell
        self.n_arms = len(cell.arms)
        self.client = pybullet.connect(pybullet.DIRECT)
        self.robots = [self._load_robot(a) for a in range(self.n_arms)]
        self._joints = [self._joint_indices(a) for a in range(self.n_arms)]
        self._tip = [self._link_index(a, cell.arms[a].chain.segments[-1].child_link)
                     for a in range(self.n_arms)]
        self.q = [np.asarray(arm.home_q, dtype=float) for arm in cell.arms]
        for a in range(self.n_arms):
            self.set_arm(a, self.q[a])
        # The chain's tool frame may lie beyond the URDF's tip link (a tool length set in
        # the cell file): one fixed correction, measured at home, maps one onto the other.
        self._tip_to_tool = [invert(self._link_pose(a)) @ cell.arms[a].fk_world(self.q[a])
                             for a in range(self.n_arms)]
        self._surfaces()
        self._shapes: dict[tuple[tuple[float, ...], tuple[float, ...]], int] = {}
        self.bricks: dict[str, BrickBody] = {}
        colours = _design_colours(plan)
        for box in plan.scene:
            self._add_brick(box_from_artifact(box), colours.get(box.key, SUPPLY_COLOUR))
        self._colours = colours
        self.held: list[str | None] = [None] * self.n_arms

    # -- set-up ---------------------------------------------------------------------------------

    def _urdf(self, arm: int) -> str:
        path = self.cell.spec.robots[arm].urdf
        return str(self.cell.path.parent / path) if self.cell.path is not None else path

    def _load_robot(self, arm: int) -> int:
        base = self.cell.arms[arm].base
        body = int(pybullet.loadURDF(self._urdf(arm), base[:3, 3].tolist(),
                                     matrix_to_quaternion(base[:3, :3]).tolist(),
                                     useFixedBase=True, physicsClientId=self.client))
        colour = ARM_COLOURS[arm % len(ARM_COLOURS)]
        for link in range(-1, pybullet.getNumJoints(body, physicsClientId=self.client)):
            pybullet.changeVisualShape(body, link, rgbaColor=colour, physicsClientId=self.client)
        return body

    def _joint_indices(self, arm: int) -> list[int]:
        body, c = self.robots[arm], self.client
        names = [pybullet.getJointInfo(body, j, physicsClientId=c)[1].decode()
                 for j in range(pybullet.getNumJoints(body, physicsClientId=c))]
        return [names.index(name) for name in self.cell.arms[arm].chain.joint_names]

    def _link_index(self, arm: int, link: str) -> int:
        body, c = self.robots[arm], self.client
        links = [pybullet.getJointInfo(body, j, physicsClientId=c)[12].decode()
                 for j in range(pybullet.getNumJoints(body, physicsClientId=c))]
        return links.index(link)

    def _visual_body(self, size: Sequence[float], where: Array,
                     colour: Sequence[float]) -> int:
        key = (tuple(round(v, 9) for v in size), tuple(colour))
        if key not in self._shapes:
            self._shapes[key] = int(pybullet.createVisualShape(
                pybullet.GEOM_BOX, halfExtents=[v / 2.0 for v in size], rgbaColor=list(colour),
                physicsClientId=self.client))
        body = int(pybullet.createMultiBody(0, -1, self._shapes[key],
                                            physicsClientId=self.client))
        self._place(body, where)
        return body

    def _surfaces(self) -> None:
        self._shapes = {}
        plate, table = self.cell.spec.plate, self.cell.spec.table
        side = np.asarray(plate.size_studs) * plate.stud_pitch_m
        plate_pose = pose(None, [plate.center_m[0], plate.center_m[1],
                                 plate.center_m[2] - plate.thickness_m / 2.0])
        c, s = np.cos(plate.yaw_rad), np.sin(plate.yaw_rad)
        plate_pose[:3, :3] = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
        self._visual_body((side[0], side[1], plate.thickness_m), plate_pose, PLATE_COLOUR)
        table_pose = pose(None, [table.center_m[0], table.center_m[1],
                                 table.center_m[2] - TABLE_THICKNESS_M / 2.0])
        self._visual_body((*table.size_m, TABLE_THICKNESS_M), table_pose, TABLE_COLOUR)

    def _add_brick(self, box: Box, colour: Sequence[float]) -> None:
        body = self._visual_body(box.size, box.pose, colour)
        self.bricks[box.key] = BrickBody(box.key, body, box.size)

    def close(self) -> None:
        if self.client >= 0:
            pybullet.disconnect(physicsClientId=self.client)
            self.client = -1

    def __enter__(self) -> TwinScene:
        return self

    def __exit__(self, *_: object) -> None:
        self.close()

    def __del__(self) -> None:  # the client is a process resource: free it with the object
        with contextlib.suppress(Exception):
            self.close()

    # -- arms -----------------------------------------------------------------------------------

    def set_arm(self, arm: int, q: Array) -> None:
        self.q[arm] = q
        pybullet.resetJointStatesMultiDof(self.robots[arm], self._joints[arm],
                                          targetValues=[[float(v)] for v in q],
                                          physicsClientId=self.client)

    def set_arms(self, qs: Sequence[Array]) -> None:
        """Move every arm whose joints changed, and the brick it holds (composed in
        pybullet: this runs at every simulation step)."""
        c = self.client
        for arm, q in enumerate(qs):
            if q is self.q[arm] or np.array_equal(q, self.q[arm]):
                continue
            self.set_arm(arm, q)
            key = self.held[arm]
            if key is None:
                continue
            grasp = self.bricks[key].link_from_box
            assert grasp is not None
            state = pybullet.getLinkState(self.robots[arm], self._tip[arm],
                                          computeForwardKinematics=True, physicsClientId=c)
            position, quat = pybullet.multiplyTransforms(state[4], state[5], *grasp)
            pybullet.resetBasePositionAndOrientation(self.bricks[key].body, position, quat,
                                                     physicsClientId=c)

    def _link_pose(self, arm: int) -> Array:
        state = pybullet.getLinkState(self.robots[arm], self._tip[arm],
                                      computeForwardKinematics=True, physicsClientId=self.client)
        return pose(quaternion_to_matrix(state[5]), state[4])

    def tool_pose(self, arm: int) -> Array:
        """The arm's tool frame now (the cell's tool centre point), world frame."""
        result: Array = self._link_pose(arm) @ self._tip_to_tool[arm]
        return result

    # -- bricks ---------------------------------------------------------------------------------

    def _place(self, body: int, where: Array) -> None:
        pybullet.resetBasePositionAndOrientation(
            body, where[:3, 3].tolist(), matrix_to_quaternion(where[:3, :3]).tolist(),
            physicsClientId=self.client)

    def brick_pose(self, key: str) -> Array:
        position, quat = pybullet.getBasePositionAndOrientation(self.bricks[key].body,
                                                                physicsClientId=self.client)
        return pose(quaternion_to_matrix(quat), position)

    def move_brick(self, key: str, where: Array) -> None:
        """Put a brick somewhere and leave it there (it leaves any tool that held it)."""
        brick = self.bricks[key]
        if brick.holder is not None:
            self.held[brick.holder] = None
            brick.holder, brick.tool_from_box, brick.link_from_box = None, None, None
        self._place(brick.body, where)

    def attach(self, arm: int, key: str, new_key: str | None = None) -> None:
        """The arm's tool takes the brick as it lies now (``new_key``: its name from now on,
        e.g. a supply brick becoming the design brick it is used for)."""
        brick = self.bricks.pop(key)
        if new_key is not None and new_key != key:
            brick.key = new_key
            colour = self._colours.get(new_key)
            if colour is not None:
                pybullet.changeVisualShape(brick.body, -1, rgbaColor=list(colour),
                                           physicsClientId=self.client)
        self.bricks[brick.key] = brick
        self._grip(arm, brick, invert(self.tool_pose(arm)) @ self.brick_pose(brick.key))

    def restock(self, event: SceneEvent) -> None:
        """An operator puts a fresh brick in a station's slot (a ``restock`` event)."""
        self._add_brick(restocked_box(event), SUPPLY_COLOUR)

    def hold(self, arm: int, key: str, tool_from_box: Array) -> None:
        """Put a brick into the arm's tool at a given grasp (a recovery does this)."""
        self.move_brick(key, self.tool_pose(arm) @ tool_from_box)
        self._grip(arm, self.bricks[key], tool_from_box)

    def _grip(self, arm: int, brick: BrickBody, tool_from_box: Array) -> None:
        link = self._tip_to_tool[arm] @ tool_from_box
        brick.holder, brick.tool_from_box = arm, tool_from_box
        brick.link_from_box = (link[:3, 3].tolist(),
                               matrix_to_quaternion(link[:3, :3]).tolist())
        self.held[arm] = brick.key

    def release(self, arm: int) -> str | None:
        """The arm lets go of its brick, which stays where it is; None if it held nothing."""
        key = self.held[arm]
        if key is not None:
            brick = self.bricks[key]
            brick.holder, brick.tool_from_box, brick.link_from_box = None, None, None
            self.held[arm] = None
        return key

    def hand_over(self, arm: int, to_arm: int) -> str | None:
        """The brick in ``arm``'s tool goes to ``to_arm``'s tool, where it is now."""
        key = self.release(arm)
        if key is not None:
            self.attach(to_arm, key)
        return key

    def scene_boxes(self) -> list[Box]:
        """Every brick not in a tool, as a collision box where it lies now."""
        return [Box(b.key, b.size, self.brick_pose(b.key)) for b in self.bricks.values()
                if b.holder is None]

    def held_boxes(self) -> list[Held | None]:
        out: list[Held | None] = []
        for key in self.held:
            if key is None:
                out.append(None)
                continue
            brick = self.bricks[key]
            assert brick.tool_from_box is not None
            out.append(Held(key, brick.size, brick.tool_from_box))
        return out

    # -- pictures -------------------------------------------------------------------------------

    def render(self, view: Array, projection: Array, width: int, height: int
               ) -> tuple[Array, Array, Array]:
        """RGB ``(H, W, 3)`` uint8, depth buffer ``(H, W)`` and segmentation ``(H, W)``,
        rendered offscreen on the CPU (TinyRenderer)."""
        _, _, rgba, depth, seg = pybullet.getCameraImage(
            width, height, view.ravel(order="F").tolist(), projection.ravel(order="F").tolist(),
            renderer=pybullet.ER_TINY_RENDERER, physicsClientId=self.client)
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[..., :3]
        return (rgb, np.asarray(depth, dtype=float).reshape(height, width),
                np.asarray(seg).reshape(height, width))


def _design_colours(plan: MotionPlan) -> dict[str, tuple[float, ...]]:
    """Design bricks in their LDraw colour (else the design palette), fixed ones grey."""
    design = plan.design
    if design is None:
        return {}
    rgb = design_colors(design)
    return {design_key(i, b): FIXED_COLOUR if b.fixed else (*map(float, rgb[i]), 1.0)
            for i, b in enumerate(design.bricks)}
