"""Cost tables: every (arm, target, grasp) chain the allocation may choose, solved in bulk.

Requests are collected first and then solved per arm and pattern length in one batch, so
each distinct tool-pose chain costs one vectorised IK run whatever the number of steps
that share it (supply bricks, the relay slot and the handover poses are shared by all steps).
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass, field

import numpy as np

from p2p_core.memo import BoundedMemo
from p2p_core.robotics.cell import Workcell
from p2p_core.robotics.spatial import Array
from p2p_core.robotics.waypoints import OK, solve_chains


@dataclass(frozen=True)
class ChainResult:
    ok: bool
    cost: float
    q: Array  # (k, n), NaN if not ok
    poses: Array  # (k, 4, 4) world tool poses
    failure: int
    failed_waypoint: int


class ChainMemo:
    """Chains solved before, by arm, joint weights and tool poses, for one cell (an allocator
    keeps one: a re-allocation after a motion failure asks for the same chains again).
    A chain's solution does not depend on the others solved in its batch."""

    KEPT = 20_000  # chains (a design asks for one or two thousand); all dropped when full

    def __init__(self) -> None:
        self._kept: BoundedMemo[tuple[object, ...], ChainResult] = BoundedMemo(self.KEPT)

    def key(self, arm: int, weights: Array | None, poses: Array) -> tuple[object, ...]:
        return (arm, None if weights is None else np.asarray(weights, dtype=float).tobytes(),
                np.round(np.asarray(poses, dtype=float), 9).tobytes())

    def get(self, key: tuple[object, ...]) -> ChainResult | None:
        return self._kept.get(key)

    def put(self, key: tuple[object, ...], result: ChainResult) -> None:
        self._kept[key] = result


@dataclass
class ChainTable:
    """Collects chain requests keyed by ``(arm, key)`` and solves them together (chains
    the ``memo`` already has are taken from it)."""

    cell: Workcell
    weights: Array | None = None
    memo: ChainMemo | None = None
    _requests: dict[tuple[int, Hashable], Array] = field(default_factory=dict)
    _results: dict[tuple[int, Hashable], ChainResult] = field(default_factory=dict)

    def request(self, arm: int, key: Hashable, poses: Array) -> None:
        if (arm, key) not in self._results:
            self._requests[(arm, key)] = poses

    def solve(self) -> None:
        groups: dict[tuple[int, int], list[tuple[int, Hashable]]] = {}
        memo_keys: dict[tuple[int, Hashable], tuple[object, ...]] = {}
        for arm_key, poses in self._requests.items():
            if self.memo is not None:
                memo_keys[arm_key] = self.memo.key(arm_key[0], self.weights, poses)
                found = self.memo.get(memo_keys[arm_key])
                if found is not None:
                    self._results[arm_key] = found
                    continue
            groups.setdefault((arm_key[0], len(poses)), []).append(arm_key)
        for (arm_index, _), keys in groups.items():
            arm = self.cell.arms[arm_index]
            stacked = np.stack([self._requests[k] for k in keys])
            solved = solve_chains(self.cell, arm, stacked, self.weights)
            for row, key in enumerate(keys):
                self._results[key] = ChainResult(
                    bool(solved.ok[row]), float(solved.cost[row]), solved.q[row],
                    stacked[row], int(solved.failure[row]), int(solved.failed_waypoint[row]),
                )
                if self.memo is not None:
                    self.memo.put(memo_keys[key], self._results[key])
        self._requests.clear()

    def alias(self, arm: int, new_key: Hashable, old_key: Hashable) -> None:
        """Make a solved chain available under a second key."""
        self._results[(arm, new_key)] = self._results[(arm, old_key)]

    def has(self, arm: int, key: Hashable) -> bool:
        return (arm, key) in self._results or (arm, key) in self._requests

    def get(self, arm: int, key: Hashable) -> ChainResult:
        return self._results[(arm, key)]

    def cost(self, arm: int, key: Hashable) -> float:
        result = self._results.get((arm, key))
        return result.cost if result is not None and result.failure == OK else float("inf")
