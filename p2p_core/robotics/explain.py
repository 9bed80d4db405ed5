"""Why one arm cannot run one waypoint chain, in physical terms.

The chain solver (:mod:`p2p_core.robotics.waypoints`) keeps only a failure code. When a plan
is impossible the user needs the cause: which waypoint, and whether it lies beyond the arm's
reach, needs a joint beyond its limit (which joint, how far), would put a link (which one, how
deep) into the plate or table, or would swing a joint too far between two waypoints. This
module re-solves the few failing chains with that bookkeeping; it is only run on failures.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from p2p_core.robotics.cell import Arm, Workcell, half_extents
from p2p_core.robotics.ik import IKSolver
from p2p_core.robotics.spatial import Array
from p2p_core.robotics.waypoints import CLEARANCE, JOINT_JUMP, OK, UNREACHABLE


@dataclass(frozen=True)
class Explanation:
    """``failure``: a waypoints failure code; ``miss``: how far from feasible (metres, or
    radians for joints; for picking the nearest miss among alternatives); ``text``."""

    failure: int
    miss: float
    text: str


def explain_chains(cell: Workcell, arm: Arm, poses: Array, names: tuple[str, ...]
                   ) -> list[Explanation]:
    """The first reason each chain of ``poses (M, k, 4, 4)`` (world tool poses) fails for
    ``arm``, solved in batches like the chain solver (first waypoint from home with every
    seed, the rest warm-started from it)."""
    m, k = poses.shape[:2]
    out: list[Explanation | None] = [None] * m
    if m == 0:
        return []
    q = np.full((m, k, arm.chain.dof), np.nan)
    first = arm.ik_world(poses[:, 0], np.broadcast_to(arm.home_q, (m, arm.chain.dof)))
    missed: list[tuple[int, int]] = [(int(c), 0) for c in np.flatnonzero(~first.reachable)]
    alive = np.flatnonzero(first.reachable)
    q[alive, 0] = first.q[alive]
    if alive.size and k > 1:
        rest = arm.ik_world(poses[alive, 1:].reshape(-1, 4, 4),
                            np.repeat(q[alive, 0], k - 1, axis=0), exhaustive=False)
        reached = rest.reachable.reshape(-1, k - 1)
        q[alive, 1:] = rest.q.reshape(len(alive), k - 1, -1)
        for row, chain in enumerate(alive):
            if not reached[row].all():
                missed.append((int(chain), 1 + int(np.argmin(reached[row]))))
    missed_poses = np.array([poses[c, w] for c, w in missed]).reshape(-1, 4, 4)
    reasons = explain_poses(arm, missed_poses, [names[w] for _, w in missed])
    for (row, _), why in zip(missed, reasons, strict=True):
        out[row] = why
    for row in range(m):
        if out[row] is None:
            out[row] = (_clearance(cell, arm, q[row], names)
                        or _jump(cell, arm, q[row], names)
                        or Explanation(OK, 0.0, "feasible when solved with every IK seed"))
    return [e for e in out if e is not None]


def explain_poses(arm: Arm, poses: Array, names: list[str]) -> list[Explanation]:
    """Why no joint vector within the limits reaches each tool pose of ``poses (M, 4, 4)``:
    beyond the arm's reach, out of reach in that orientation, or which joints would have to
    leave their limits (the solution of the joint-limit-free IK nearest to the limits)."""
    m = len(poses)
    if m == 0:
        return []
    local = np.matmul(arm.base_inverse, poses)
    gaps = arm.solver.reach_gap(local)
    chain = arm.chain
    free = replace(chain, lower=np.full(chain.dof, -np.inf), upper=np.full(chain.dof, np.inf))
    solver = IKSolver(free, arm.solver.options)
    seeds = np.vstack([arm.home_q[None], arm.solver.seeds])
    n_seeds = len(seeds)
    batch = solver.solve_batch(np.repeat(local, n_seeds, axis=0), np.tile(seeds, (m, 1)),
                               exhaustive=False)
    reachable = batch.reachable.reshape(m, n_seeds)
    solutions = batch.q.reshape(m, n_seeds, chain.dof)
    residual = batch.position_error_m.reshape(m, n_seeds)
    out = []
    for index in range(m):
        name = names[index]
        if gaps[index] > 0:
            out.append(Explanation(UNREACHABLE, 10.0 + float(gaps[index]),
                                   f"'{name}' lies {gaps[index] * 1000:.0f} mm beyond the "
                                   "arm's reach"))
        elif not reachable[index].any():
            closest = float(np.min(residual[index])) * 1000
            out.append(Explanation(UNREACHABLE, 10.0, f"'{name}' is out of the arm's reach in "
                                   f"that orientation, even ignoring the joint limits "
                                   f"(closest {closest:.0f} mm off)"))
        else:
            out.append(_beyond_limits(arm, solutions[index][reachable[index]], name))
    return out


def _beyond_limits(arm: Arm, solutions: Array, name: str) -> Explanation:
    chain = arm.chain
    wrapped = np.array([_wrapped(chain.lower, chain.upper, q) for q in solutions])
    excess = np.maximum(chain.lower - wrapped, 0) + np.maximum(wrapped - chain.upper, 0)
    best = int(np.argmin(excess.sum(axis=1)))
    over = np.flatnonzero(excess[best] > 1e-9)
    if over.size == 0:
        return Explanation(UNREACHABLE, 0.0, f"'{name}' has a solution within the joint limits "
                           "that the IK's seeds missed")
    joints = ", ".join(
        f"{chain.joint_names[j]} at {np.degrees(wrapped[best, j]):.0f} deg (limits "
        f"{np.degrees(chain.lower[j]):.0f}..{np.degrees(chain.upper[j]):.0f})" for j in over)
    return Explanation(UNREACHABLE, float(excess[best].sum()), f"'{name}' needs {joints}")


def _wrapped(lower: Array, upper: Array, q: Array) -> Array:
    """Each joint shifted by whole turns to be as far inside its limits as it can get."""
    out = q.copy()
    for j in range(len(q)):
        candidates = q[j] + 2 * np.pi * np.arange(-3, 4)
        excess = np.maximum(lower[j] - candidates, 0) + np.maximum(candidates - upper[j], 0)
        out[j] = candidates[int(np.argmin(excess))]
    return out


def _clearance(cell: Workcell, arm: Arm, q: Array, names: tuple[str, ...]
               ) -> Explanation | None:
    centres, lowest = arm.shape_lowest_points(q)
    if lowest.shape[-1] == 0:
        return None
    surface = cell.surface_height(centres)
    margin = cell.spec.skills.clearance_m
    deficit = surface + margin - lowest
    if not (deficit > 0).any():
        return None
    waypoint, shape = np.unravel_index(int(np.argmax(deficit)), deficit.shape)
    link = arm.shape_links()[shape]
    plate_top = cell.spec.plate.center_m[2]
    where = "plate" if np.isclose(surface[waypoint, shape], plate_top) else "table"
    depth = surface[waypoint, shape] - lowest[waypoint, shape]
    if depth > 0:
        text = (f"link {link} would go {depth * 1000:.1f} mm below the {where} top at "
                f"'{names[waypoint]}'")
    else:
        text = (f"link {link} would pass {-depth * 1000:.1f} mm above the {where} top at "
                f"'{names[waypoint]}', under the {margin * 1000:.0f} mm clearance")
    return Explanation(CLEARANCE, float(deficit[waypoint, shape]), text)


def _jump(cell: Workcell, arm: Arm, q: Array, names: tuple[str, ...]) -> Explanation | None:
    if len(q) < 2:
        return None
    steps = np.abs(np.diff(q, axis=0))
    limit = cell.spec.skills.max_joint_jump_rad
    if steps.max() <= limit:
        return None
    k, j = np.unravel_index(int(np.argmax(steps)), steps.shape)
    return Explanation(JOINT_JUMP, float(steps[k, j] - limit),
                       f"{arm.chain.joint_names[j]} would turn {np.degrees(steps[k, j]):.0f} deg "
                       f"between '{names[k]}' and '{names[k + 1]}' (at most "
                       f"{np.degrees(limit):.0f})")


def bottom_hold_floor(cell: Workcell, arm: Arm) -> tuple[float, str]:
    """How far below the tool centre point the parts rigid with the tool reach when it is held
    level from below (the bottom hold: tool axis horizontal, its x up), and which link reaches
    lowest. A hold from below is only possible where the brick's bottom face is at least this
    far (plus the clearance) above the plate."""
    chain = arm.chain
    frames = chain.link_frames(arm.home_q)
    tcp = chain.fk(arm.home_q)
    rigid = _links_after_last_joint(arm)
    level = np.eye(4)
    # the tool's pose in a bottom hold, at the origin: its x up, its z (the axis) along world x
    level[:3, :3] = np.array([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])
    deepest, which = 0.0, ""
    inverse_tcp = np.linalg.inv(tcp)
    for link in rigid:
        for shape in chain.shapes.get(link, ()):
            world = level @ inverse_tcp @ frames[link] @ shape.origin
            low = world[2, 3] - float(half_extents(shape.kind, shape.size, world[:3, :3], axis=2))
            if -low > deepest:
                deepest, which = -low, link
    return deepest, which


def lowest_bottom_hold_layer(cell: Workcell, with_approach: bool = False) -> int:
    """The lowest layer whose bottom face some arm's tool can hold from below (a sequencer
    that asks for supports from below or place-ups lower than this asks the impossible).

    ``with_approach``: also leave room for the skills' approach from below, ``above_m``
    under the contact (the bound where the plate, not the lower table, is under the sensor).
    """
    margin = cell.spec.skills.clearance_m
    if with_approach:
        margin += cell.spec.skills.above_m
    depth = min(bottom_hold_floor(cell, arm)[0] for arm in cell.arms)
    return int(np.ceil((depth + margin) / cell.spec.plate.brick_height_m - 1e-9))


def _links_after_last_joint(arm: Arm) -> list[str]:
    segments = arm.chain.segments
    last = max((k for k, s in enumerate(segments) if s.axis is not None), default=-1)
    return [s.child_link for s in segments[last:]] if last >= 0 else []
