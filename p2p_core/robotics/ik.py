"""Numerical inverse kinematics: batched Levenberg-Marquardt from several seeds.

A solution is only ever reported after forward kinematics confirms it within the tolerances
and inside the joint limits, so an unreachable pose comes back as ``reachable=False`` with
the best residual found, never as a wrong joint vector. Among the seeds that converge, the
solution nearest the reference configuration (the arm's current joints) is returned; joints
whose range exceeds a full turn are shifted by multiples of 2π towards the reference.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from p2p_core.robotics.chain import KinematicChain
from p2p_core.robotics.spatial import Array, pose_errors, rotation_log


@dataclass(frozen=True)
class IKOptions:
    position_tolerance_m: float = 1e-5
    rotation_tolerance_rad: float = 1e-4
    max_iterations: int = 80
    n_seeds: int = 8
    seed: int = 0
    rotation_weight_m: float = 0.2
    max_step_rad: float = 0.5
    initial_damping: float = 1e-3


@dataclass(frozen=True)
class IKResult:
    """One pose: ``q`` is set exactly when ``reachable``; errors are the best found."""

    reachable: bool
    q: tuple[float, ...] | None
    position_error_m: float
    rotation_error_rad: float
    reason: str = ""


@dataclass(frozen=True)
class IKBatch:
    """Many poses: ``q`` rows are NaN where ``reachable`` is False."""

    reachable: Array
    q: Array
    position_error_m: Array
    rotation_error_rad: Array

    def result(self, index: int, tolerance: tuple[float, float]) -> IKResult:
        ok = bool(self.reachable[index])
        pos, rot = float(self.position_error_m[index]), float(self.rotation_error_rad[index])
        if ok:
            return IKResult(True, tuple(float(v) for v in self.q[index]), pos, rot)
        reason = (
            f"no joint solution within the limits reaches the pose (best residual "
            f"{pos * 1000:.2f} mm, {np.degrees(rot):.2f} deg; tolerance "
            f"{tolerance[0] * 1000:.3f} mm, {np.degrees(tolerance[1]):.3f} deg)"
        )
        return IKResult(False, None, pos, rot, reason)


class IKSolver:
    """IK for one chain, targets in the chain's base frame."""

    def __init__(self, chain: KinematicChain, options: IKOptions | None = None):
        self.chain = chain
        self.options = options or IKOptions()
        finite_low = np.where(np.isfinite(chain.lower), chain.lower, -np.pi)
        finite_high = np.where(np.isfinite(chain.upper), chain.upper, np.pi)
        # Seeds span at most one turn per joint: wider ranges add only 2π copies.
        low = np.maximum(finite_low, -np.pi)
        high = np.minimum(finite_high, np.pi)
        rng = np.random.default_rng(self.options.seed)
        self.seeds = rng.uniform(low, high, size=(max(self.options.n_seeds - 1, 0), chain.dof))

    @property
    def tolerance(self) -> tuple[float, float]:
        return self.options.position_tolerance_m, self.options.rotation_tolerance_rad

    # -- public -------------------------------------------------------------------------------

    def solve(self, target: Array, q_ref: Array) -> IKResult:
        batch = self.solve_batch(target[None], np.asarray(q_ref, dtype=float)[None])
        return batch.result(0, self.tolerance)

    def solve_batch(self, targets: Array, q_ref: Array, *, exhaustive: bool = True,
                    reference_only: bool = False) -> IKBatch:
        """Solve ``targets (N, 4, 4)`` near ``q_ref (N, n)`` (or one ``(n,)`` for all).

        The reference itself is always the first seed. ``exhaustive`` then runs every other
        seed for every pose and keeps the nearest solution; otherwise the other seeds run
        only where the reference failed (faster; used for warm-started waypoint chains).
        ``reference_only`` runs no other seed: for a small move of the tool from the
        reference, where a solution only another seed finds lies on another branch of the
        arm, far from it in joint space. Poses beyond the chain's reach bound are rejected
        without iterating.
        """
        targets = np.asarray(targets, dtype=float)
        n = targets.shape[0]
        dof = self.chain.dof
        q_ref = np.broadcast_to(np.asarray(q_ref, dtype=float), (n, dof)).copy()
        q_ref = np.clip(q_ref, self.chain.lower, self.chain.upper)
        best = _Best(n, dof)
        in_reach = self._within_reach(targets)
        best.pos[~in_reach] = self.reach_gap(targets)[~in_reach]
        best.rot[~in_reach] = 0.0
        rows = np.flatnonzero(in_reach)
        if rows.size:
            self._try(targets, q_ref, rows, q_ref[rows][:, None, :], best)
        if len(self.seeds) and not reference_only:
            rows = rows if exhaustive else rows[~best.found[rows]]
            if rows.size:
                seeds = np.broadcast_to(self.seeds, (rows.size, *self.seeds.shape))
                self._try(targets, q_ref, rows, seeds, best)
        best.q[~best.found] = np.nan
        return IKBatch(best.found, best.q, best.pos, best.rot)

    def _within_reach(self, targets: Array) -> Array:
        result: Array = self.reach_gap(targets) <= 1e-9
        return result

    def reach_gap(self, targets: Array) -> Array:
        """How far (m) the last joint's origin would have to be beyond the reach bound."""
        chain = self.chain
        centre, bound = chain.reach_bound()
        offset = chain.tip_rot.T @ chain.tip_trans
        last_origin = targets[:, :3, 3] - np.matmul(targets[:, :3, :3], offset)
        gap: Array = np.maximum(np.linalg.norm(last_origin - centre, axis=1) - bound, 0.0)
        return gap

    def _try(self, targets: Array, q_ref: Array, rows: Array, seeds: Array, best: _Best) -> None:
        k = seeds.shape[1]
        flat_rows = np.repeat(rows, k)
        q, pos, rot = self._descend(targets[flat_rows], seeds.reshape(-1, self.chain.dof))
        q = self._wrap_towards(q, q_ref[flat_rows])
        ok = (pos <= self.options.position_tolerance_m) & (
            rot <= self.options.rotation_tolerance_rad
        ) & self.chain.within_limits(q)
        best.keep(rows, k, q, pos, rot, ok, q_ref[rows])

    # -- internals ----------------------------------------------------------------------------

    def _wrap_towards(self, q: Array, q_ref: Array) -> Array:
        turns = np.round((q_ref - q) / (2 * np.pi))
        shifted = q + turns * 2 * np.pi
        inside = (shifted >= self.chain.lower) & (shifted <= self.chain.upper)
        result: Array = np.where(inside, shifted, q)
        return result

    def _error(self, rotation: Array, position: Array, targets: Array) -> Array:
        linear = targets[:, :3, 3] - position
        relative = np.matmul(targets[:, :3, :3], np.swapaxes(rotation, 1, 2))
        angular = rotation_log(relative) * self.options.rotation_weight_m
        return np.concatenate([linear, angular], axis=1)

    def _jacobian(self, origins: Array, axes: Array, tip: Array) -> Array:
        weight = self.options.rotation_weight_m
        linear = np.cross(axes, tip[:, None, :] - origins)
        return np.concatenate([np.swapaxes(linear, 1, 2), np.swapaxes(axes, 1, 2) * weight],
                              axis=1)

    def _descend(self, targets: Array, q: Array) -> tuple[Array, Array, Array]:
        """Levenberg-Marquardt with per-row damping; rows leave once converged or stalled."""
        opts = self.options
        chain = self.chain
        q = q.copy()
        threshold = (min(opts.position_tolerance_m,
                         opts.rotation_tolerance_rad * opts.rotation_weight_m) * 0.05) ** 2
        origins, axes, rotation, position = chain.fast_frames(q)
        error = self._error(rotation, position, targets)
        cost = np.einsum("ni,ni->n", error, error)
        # Work on compact copies of the rows still iterating; write back when they leave.
        active = np.flatnonzero(cost > threshold)
        a_q, a_t = q[active], targets[active]
        a_o, a_x, a_r, a_p = origins[active], axes[active], rotation[active], position[active]
        a_e, a_c = error[active], cost[active]
        a_lam = np.full(active.size, opts.initial_damping)
        checkpoint = a_c.copy()
        eye = np.eye(6)
        for iteration in range(opts.max_iterations):
            if active.size == 0:
                break
            jac = self._jacobian(a_o, a_x, a_p)
            jac_t = np.swapaxes(jac, 1, 2)
            system = np.matmul(jac, jac_t) + a_lam[:, None, None] * eye
            step = np.matmul(jac_t, np.linalg.solve(system, a_e[..., None]))[..., 0]
            biggest = np.abs(step).max(axis=1, keepdims=True)
            step *= np.minimum(1.0, opts.max_step_rad / np.maximum(biggest, 1e-12))
            trial = np.clip(a_q + step, chain.lower, chain.upper)
            t_o, t_x, t_r, t_p = chain.fast_frames(trial)
            t_e = self._error(t_r, t_p, a_t)
            t_c = np.einsum("ni,ni->n", t_e, t_e)
            better = t_c < a_c
            b1, b2, b3 = better[:, None], better[:, None, None], better[:, None, None]
            a_q, a_p, a_e = np.where(b1, trial, a_q), np.where(b1, t_p, a_p), np.where(b1, t_e, a_e)
            a_o, a_x, a_r = np.where(b2, t_o, a_o), np.where(b2, t_x, a_x), np.where(b3, t_r, a_r)
            a_c = np.where(better, t_c, a_c)
            a_lam = np.where(better, np.maximum(a_lam * 0.3, 1e-9), a_lam * 10.0)
            keep = (a_c > threshold) & (a_lam < 1e3)
            if (iteration + 1) % 10 == 0:
                # A seed stuck in a local minimum stops here instead of using every iteration.
                keep &= a_c < 0.5 * checkpoint
                checkpoint = a_c.copy()
            if not keep.all():
                leaving = ~keep
                q[active[leaving]] = a_q[leaving]
                rotation[active[leaving]], position[active[leaving]] = a_r[leaving], a_p[leaving]
                active = active[keep]
                a_q, a_t, a_o, a_x = a_q[keep], a_t[keep], a_o[keep], a_x[keep]
                a_r, a_p, a_e, a_c = a_r[keep], a_p[keep], a_e[keep], a_c[keep]
                a_lam, checkpoint = a_lam[keep], checkpoint[keep]
        q[active], rotation[active], position[active] = a_q, a_r, a_p
        current = np.zeros((len(q), 4, 4))
        current[:, :3, :3], current[:, :3, 3], current[:, 3, 3] = rotation, position, 1.0
        pos, rot = pose_errors(current, targets)
        return q, pos, rot


class _Best:
    """Per target: the nearest converged solution so far, else the smallest residual."""

    def __init__(self, n: int, dof: int):
        self.q = np.full((n, dof), np.nan)
        self.pos = np.full(n, np.inf)
        self.rot = np.full(n, np.inf)
        self.dist = np.full(n, np.inf)
        self.found = np.zeros(n, dtype=bool)

    def keep(self, rows: Array, k: int, q: Array, pos: Array, rot: Array, ok: Array,
             q_ref: Array) -> None:
        """Rows' k seed results are contiguous in ``q``, ``pos``, ``rot``, ``ok``."""
        q, pos, rot, ok = (a.reshape(len(rows), k, *a.shape[1:]) for a in (q, pos, rot, ok))
        take = np.arange(len(rows))
        dist = np.where(ok, np.abs(q - q_ref[:, None, :]).sum(axis=2), np.inf)
        pick = np.argmin(dist, axis=1)
        nearer = ok[take, pick] & (dist[take, pick] < self.dist[rows])
        target = rows[nearer]
        self.q[target] = q[take, pick][nearer]
        self.pos[target] = pos[take, pick][nearer]
        self.rot[target] = rot[take, pick][nearer]
        self.dist[target] = dist[take, pick][nearer]
        self.found[target] = True
        residual = pos + 0.1 * rot
        least = np.argmin(residual, axis=1)
        better = ~self.found[rows] & (
            residual[take, least] < self.pos[rows] + 0.1 * self.rot[rows])
        target = rows[better]
        self.pos[target] = pos[take, least][better]
        self.rot[target] = rot[take, least][better]
