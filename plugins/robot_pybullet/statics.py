"""What stands still in the world: the plate and the table, and one box body per brick of
the current scene, with their boxes and poses as arrays for the batched checks.

A scene change moves only the bricks that changed (a scene's boxes are the same objects
from one scene to the next); a brick that left parks its body for the next of its size.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from p2p_core.motion.geometry import PLATE, TABLE
from p2p_core.motion.scene import Box, Scene
from p2p_core.robotics.cell import Workcell
from p2p_core.robotics.spatial import Array, box_of_box, pose
from p2p_plugins.robot_pybullet.client import SimClient

TABLE_THICKNESS_M = 0.02
SizeKey = tuple[float, float, float]


@dataclass
class Static:
    key: str
    body: int
    size: tuple[float, float, float]
    box: Array
    source: Box | None = None  # the scene box it was last placed from
    pose: Array | None = None


class StaticObjects:
    def __init__(self, sim: SimClient, cell: Workcell):
        self.sim = sim
        self._fixed = self._surfaces(cell)
        self._bricks: dict[str, Static] = {}
        self._pool: dict[SizeKey, list[int]] = {}  # parked brick bodies by size
        self._arrange()

    def update(self, scene: Scene) -> bool:
        """Put the scene's boxes in place; whether any was added, moved or removed (then
        the arrays are those of the new content)."""
        moved = self._move_bricks(scene)
        if moved:
            self._arrange()
        return moved

    def _arrange(self) -> None:
        # in key order: the same scene content gives the same masks, however it came
        self.objects = [*self._fixed, *(self._bricks[k] for k in sorted(self._bricks))]
        self.boxes = np.array([s.box for s in self.objects]).reshape(-1, 6)
        self.poses = np.array([s.pose for s in self.objects]).reshape(-1, 4, 4)
        self.halves = np.array([s.size for s in self.objects]).reshape(-1, 3) / 2.0
        self.keys = tuple(s.key for s in self.objects)

    def _move_bricks(self, scene: Scene) -> bool:
        wanted = {box.key: box for box in scene.boxes}
        gone = [k for k in self._bricks if k not in wanted]
        for key in gone:
            self._remove(key)
        moved = bool(gone)
        for key, box in wanted.items():
            current = self._bricks.get(key)
            if current is not None and current.source is box:
                continue  # the same box as before: nothing moved
            moved = True
            if current is None or current.size != box.size:
                if current is not None:
                    self._remove(key)
                self._add(box)
            else:
                self.sim.place(current.body, box.pose)
                current.box = box_of_box(box.size, box.pose)
                current.source, current.pose = box, box.pose
        return moved

    def _add(self, box: Box) -> None:
        free = self._pool.get(size_key(box.size))
        body = free.pop() if free else self.sim.body("box", box.size)
        self.sim.place(body, box.pose)
        self._bricks[box.key] = Static(box.key, body, box.size, box_of_box(box.size, box.pose),
                                       box, box.pose)

    def _remove(self, key: str) -> None:
        gone = self._bricks.pop(key)
        self.sim.park(gone.body)
        self._pool.setdefault(size_key(gone.size), []).append(gone.body)

    def _surfaces(self, cell: Workcell) -> list[Static]:
        plate, table = cell.spec.plate, cell.spec.table
        side = np.asarray(plate.size_studs) * plate.stud_pitch_m
        plate_size = (float(side[0]), float(side[1]), plate.thickness_m)
        plate_pose = pose(None, [plate.center_m[0], plate.center_m[1],
                                 plate.center_m[2] - plate.thickness_m / 2.0])
        plate_pose[:3, :3] = np.array([[np.cos(plate.yaw_rad), -np.sin(plate.yaw_rad), 0.0],
                                       [np.sin(plate.yaw_rad), np.cos(plate.yaw_rad), 0.0],
                                       [0.0, 0.0, 1.0]])
        table_size = (table.size_m[0], table.size_m[1], TABLE_THICKNESS_M)
        table_pose = pose(None, [table.center_m[0], table.center_m[1],
                                 table.center_m[2] - TABLE_THICKNESS_M / 2.0])
        return [
            Static(PLATE, self.sim.body("box", plate_size, plate_pose), plate_size,
                   box_of_box(plate_size, plate_pose), None, plate_pose),
            Static(TABLE, self.sim.body("box", table_size, table_pose), table_size,
                   box_of_box(table_size, table_pose), None, table_pose),
        ]


def size_key(size: tuple[float, ...]) -> SizeKey:
    return (round(size[0], 9), round(size[1], 9), round(size[2], 9))
