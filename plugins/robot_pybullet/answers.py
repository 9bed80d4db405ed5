"""Answers the world has given, kept per scene content, for queries asked again.

The motion planner's probe checks every skill's waypoints and contact moves, then the full
plan checks the same ones again in the same scenes; exits and clear poses recur within a
plan too. On the fish a third of the planner's single-configuration and edge checks were
repeats. A scene is identified by its content (every box's key, size and pose, the held
bricks, where the arms stand, the contact sets), never by object identity, so two scene
trackers that reach the same state share answers. The world's margins are fixed per world.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Hashable
from typing import TypeVar

import numpy as np

from p2p_core.memo import BoundedMemo
from p2p_core.motion.scene import Scene

T = TypeVar("T")
KEPT = 50_000  # answers; all are dropped when full (a plan asks for some thousands)


def scene_key(scene: Scene) -> Hashable:
    """The scene's content; its boxes and held bricks by a 128-bit digest (kept small:
    thousands of scenes may be kept)."""
    digest = hashlib.blake2b(digest_size=16)
    for box in scene.boxes:
        digest.update(box.content)
    for held in scene.held:
        digest.update(b"-" if held is None else held.content)
    return (digest.digest(), tuple(tuple(q) for q in scene.arm_q), scene.allowed,
            scene.allowed_held)


class Answers:
    def __init__(self) -> None:
        self._kept: BoundedMemo[Hashable, object] = BoundedMemo(KEPT)
        self._scene: Hashable | None = None

    def new_scene(self) -> None:
        self._scene = None

    def get(self, scene: Scene, query: tuple[Hashable, ...], compute: Callable[[], T]) -> T:
        if self._scene is None:
            self._scene = scene_key(scene)
        key = (self._scene, query)
        if key in self._kept:
            return self._kept[key]  # type: ignore[return-value]
        value = compute()
        self._kept[key] = value
        return value


def joints_key(*configurations: object) -> tuple[bytes, ...]:
    return tuple(np.asarray(q, dtype=float).tobytes() for q in configurations)
