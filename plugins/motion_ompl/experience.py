"""Paths RRT-Connect found earlier in a plan, tried again before a new query.

The free moves that need a planner recur: a support arm goes in under the structure and
comes back out, step after step, between much the same configurations. A new query first
tries the newest few paths of that arm (newest first, each also reversed) with their ends
replaced by the query's start and goal; every vertex and edge is checked in the current
scene (``valid``, ``valid_edge``), so a reused path is as collision-free as a planned one.
The path is then shortened greedily (from each vertex, straight to the farthest one a free
edge reaches). On the fish, 11 of its 24 queries are served so.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from p2p_core.protocols import PlannerWorld
from p2p_core.robotics.spatial import Array

RECENT_PATHS = 4  # per arm: older paths are rarely the shape a new query needs


@dataclass
class PathLibrary:
    """Per arm, the vertices ``(k, n)`` of the paths planned so far (newest last)."""

    paths: dict[int, list[Array]] = field(default_factory=dict)

    def add(self, arm: int, vertices: Array) -> None:
        self.paths.setdefault(arm, []).append(np.asarray(vertices, dtype=float))

    def candidates(self, arm: int) -> list[Array]:
        """Interior vertices of the newest paths, each as planned and reversed."""
        paths = self.paths.get(arm, [])
        recent = paths[max(0, len(paths) - RECENT_PATHS):]
        return [inner for path in reversed(recent) if len(path) > 2
                for inner in (path[1:-1], path[-2:0:-1])]

    def reuse(self, world: PlannerWorld, arm: int, start: Array, goal: Array
              ) -> Array | None:
        """A free path from ``start`` to ``goal`` through an earlier path's interior, or
        None where no earlier path serves (the world's scene must be the query's)."""
        for inner in self.candidates(arm):
            points = [np.asarray(start, dtype=float), *inner, np.asarray(goal, dtype=float)]
            edges = list(itertools.pairwise(points))
            # the new ends' edges first: the inner ones were free before, and mostly still are
            edges = [edges[0], edges[-1], *edges[1:-1]] if len(edges) > 1 else edges
            if all(world.valid(arm, q) for q in inner) and all(
                    world.valid_edge(arm, a, b) for a, b in edges):
                return shortened(world, arm, points)
        return None


def shortened(world: PlannerWorld, arm: int, points: list[Array]) -> Array:
    """From each kept vertex, straight on to the farthest vertex a free edge reaches (the
    next one always does: the path is free)."""
    kept, at = [points[0]], 0
    while at < len(points) - 1:
        reach = next((j for j in range(len(points) - 1, at + 1, -1)
                      if world.valid_edge(arm, points[at], points[j])), at + 1)
        kept.append(points[reach])
        at = reach
    return np.stack(kept)
