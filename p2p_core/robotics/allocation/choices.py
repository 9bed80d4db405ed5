"""The columns of the allocation model: every feasible way to place and to support a step.

A place choice is (placing arm, step, supply brick, grasp) plus how the brick reaches the
placing arm, which follows from the skill and from who can pick that supply brick:

- ``none``: place-down, the placing arm picks it itself with the same grasp;
- ``relay``: place-down, but only another arm can pick that supply brick: it sets the brick
  on the relay slot (a handover through the plate) and the placing arm picks it there;
- ``handover``: place-up needs the brick held from below, which only a tool-to-tool handover
  gives: another arm picks it and places it onto the placing arm's tool.

A pick from a station (restocked after every pick) costs the cell's ``restock_cost_rad`` more.
Unreachable or colliding chains have infinite cost and never become columns. With
``prune_grasps`` only the cheapest grasp of each (arm, step, supply brick) is kept, and the
cheapest side of each (arm, step) support: exact, because no constraint mentions grasps.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from p2p_core.artifacts.taskplan import AvoidedChoice
from p2p_core.robotics.allocation.problem import CostArrays, Geometry, Problem, StepSpec
from p2p_core.robotics.placement import N_SIDES

Transfer = Literal["none", "handover", "relay"]


@dataclass(frozen=True)
class PlaceChoice:
    arm: int
    step: int
    supply: int
    grasp: int
    transfer: Transfer
    pick_arm: int
    pick_grasp: int
    cost: float


@dataclass(frozen=True)
class SupportChoice:
    arm: int
    step: int
    side: int
    cost: float


@dataclass(frozen=True)
class Penalties:
    handover: float = 2.0
    relay: float = 4.0


def avoids_place(a: AvoidedChoice, c: PlaceChoice) -> bool:
    """Whether avoided choice ``a`` (see :mod:`.avoid`) rules out column ``c``."""
    if a.step != c.step:
        return False
    if a.kind == "place":
        return c.arm == a.arm and (a.grasp is None or c.grasp == a.grasp)
    if a.kind == "pick":
        return (c.pick_arm == a.arm and (a.supply is None or c.supply == a.supply)
                and (a.grasp is None or c.pick_grasp == a.grasp))
    if a.kind in ("handover", "relay"):
        return c.transfer == a.kind and a.arm in (c.arm, c.pick_arm)
    return False


def avoids_support(a: AvoidedChoice, s: SupportChoice) -> bool:
    return (a.kind == "support" and a.step == s.step and a.arm == s.arm
            and (a.grasp is None or s.side * 7 == a.grasp))


def place_choices(problem: Problem, penalties: Penalties, prune: bool,
                  avoid: tuple[AvoidedChoice, ...] = ()) -> list[PlaceChoice]:
    """The MILP's place columns; with ``prune`` only the cheapest grasp per (arm, step,
    supply brick), chosen among the columns ``avoid`` leaves."""
    arrays = problem.arrays()
    by_part: dict[tuple[int, int], list[int]] = {}
    for index, (_, pose) in enumerate(problem.supply):
        by_part.setdefault(pose.part, []).append(index)
    parts = {part: np.asarray(t, dtype=int) for part, t in by_part.items()}
    # an operator refills a station after each pick: its cost, per pick from a station
    refill = problem.cell.spec.supply.restock_cost_rad
    restock = {part: np.array([refill if i in problem.stations else 0.0 for i in t])
               for part, t in parts.items()}
    handovers = {(arm, part): _best_giver(problem, arrays, arm, part, t, "handover")
                 for arm in range(problem.n_arms) for part, t in parts.items()}
    relays = {(arm, part): _best_giver(problem, arrays, arm, part, t, "relay")
              for arm in range(problem.n_arms) for part, t in parts.items()}
    choices: list[PlaceChoice] = []
    for spec in problem.steps:
        supply = parts.get(spec.pose.part)
        if supply is None:
            continue
        grasps = np.array([g.id for g in spec.grasps])
        for arm in range(problem.n_arms):
            place = arrays.place[arm][spec.step, grasps]
            if not np.isfinite(place).any():
                continue
            table = _step_table(problem, arrays, penalties, spec, arm, supply, grasps, place,
                                handovers[(arm, spec.pose.part)], relays[(arm, spec.pose.part)])
            table = (table[0] + restock[spec.pose.part][:, None], *table[1:])
            mine = [a for a in avoid if a.step == spec.step]
            columns = _columns(spec, arm, supply, grasps, table, prune and not mine)
            if mine:
                columns = [c for c in columns if not any(avoids_place(a, c) for a in mine)]
                columns = _cheapest_per_supply(columns) if prune else columns
            choices += columns
    return choices


def _cheapest_per_supply(columns: list[PlaceChoice]) -> list[PlaceChoice]:
    best: dict[int, PlaceChoice] = {}
    for c in columns:
        if c.supply not in best or c.cost < best[c.supply].cost:
            best[c.supply] = c
    return [best[k] for k in sorted(best)]


@dataclass(frozen=True)
class _Givers:
    """Per supply brick of one part, the cheapest other arm to hand it over or relay it:
    the giver, its pick grasp and the cost of its part of the transfer (inf if none)."""

    giver: np.ndarray
    grasp: np.ndarray
    cost: np.ndarray


def _best_giver(problem: Problem, arrays: CostArrays, receiver: int, part: tuple[int, int],
                supply: np.ndarray, kind: Transfer) -> _Givers:
    n = len(supply)
    best = _Givers(np.full(n, -1), np.full(n, -1), np.full(n, np.inf))
    for giver in range(problem.n_arms):
        if giver == receiver:
            continue
        pick = arrays.pick[giver][supply]  # (n, 28)
        if kind == "handover":
            extra = arrays.give[giver][receiver] + arrays.receive[receiver][giver]
            total = pick + extra
        else:
            total = pick + arrays.relay_put[giver][part][None, :]
        grasp = np.argmin(total, axis=1)
        cost = total[np.arange(n), grasp]
        better = cost < best.cost
        best.giver[better], best.grasp[better] = giver, grasp[better]
        best.cost[better] = cost[better]
    return best


def _step_table(problem: Problem, arrays: CostArrays, penalties: Penalties, spec: StepSpec,
                arm: int, supply: np.ndarray, grasps: np.ndarray, place: np.ndarray,
                handover: _Givers, relay: _Givers) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                            np.ndarray]:
    """(cost (T, G), transfer code (T,), picking arm (T, G), pick grasp (T, G)) for one
    step and placing arm; transfer codes 0 none, 1 handover, 2 relay."""
    t, g = len(supply), len(grasps)
    if spec.skill == "place_up":
        # the receiving tool must hold the brick where the place grasp needs it: the exact
        # receiving chain replaces the nominal one priced in the giver's cost
        nominal = np.array([arrays.receive[arm].get(int(k), np.inf) if k >= 0 else np.inf
                            for k in handover.giver])
        exact = _exact_receives(problem, arm, spec.pose.part, handover, grasps)
        given = np.full(t, np.inf)
        np.subtract(handover.cost, nominal, out=given, where=np.isfinite(handover.cost))
        cost = given[:, None] + exact + place[None, :] + penalties.handover
        giver = np.broadcast_to(handover.giver[:, None], (t, g))
        pick_grasp = np.broadcast_to(handover.grasp[:, None], (t, g))
        return cost, np.ones(t, dtype=int), giver, pick_grasp
    own = arrays.pick[arm][supply][:, grasps] + place[None, :]
    able = arrays.can_pick(arm)[supply]
    cost = np.where(able[:, None], own, np.inf)
    transfer = np.zeros(t, dtype=int)
    giver = np.full((t, g), arm)
    pick_grasp = np.broadcast_to(grasps[None, :], (t, g)).copy()
    if problem.relay_enabled:
        take = arrays.relay_pick[arm][spec.pose.part][grasps]
        relayed = relay.cost[:, None] + take[None, :] + place[None, :] + penalties.relay
        use = ~able
        cost[use] = relayed[use]
        transfer[use] = 2
        giver[use] = relay.giver[use][:, None]
        pick_grasp[use] = relay.grasp[use][:, None]
    return cost, transfer, giver, pick_grasp


def _exact_receives(problem: Problem, arm: int, part: tuple[int, int], givers: _Givers,
                    grasps: np.ndarray) -> np.ndarray:
    """``(T, G)``: the cost of ``arm`` receiving each supply row's brick from its giver
    (with the giver's pick grasp) where each place grasp needs it (inf where it cannot);
    the chains are solved in one batch (:meth:`Geometry.handover_receive`)."""
    table = problem.table
    geometry: Geometry | None = None
    keys = [[("receive", int(giver), part, int(pick), int(grasp)) for grasp in grasps]
            if giver >= 0 and np.isfinite(cost) else []
            for giver, pick, cost in zip(givers.giver, givers.grasp, givers.cost, strict=True)]
    missing = {key for row in keys for key in row if not table.has(arm, key)}
    for key in missing:
        geometry = geometry or Geometry(problem.cell)
        _, giver, _, pick, grasp = key
        table.request(arm, key, geometry.handover_receive(int(giver), arm, part, int(pick),
                                                          int(grasp)))
    if missing:
        table.solve()
    out = np.full((len(keys), len(grasps)), np.inf)
    for r, row in enumerate(keys):
        for c, key in enumerate(row):
            out[r, c] = table.cost(arm, key)
    return out


_TRANSFERS: tuple[Transfer, ...] = ("none", "handover", "relay")


def _columns(spec: StepSpec, arm: int, supply: np.ndarray, grasps: np.ndarray,
             table: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
             prune: bool) -> list[PlaceChoice]:
    cost, transfer, giver, pick_grasp = table
    if prune:
        best = np.argmin(cost, axis=1)
        rows = np.arange(len(supply))
        keep = np.isfinite(cost[rows, best])
        pairs = [(r, best[r]) for r in rows[keep]]
    else:
        pairs = list(zip(*np.nonzero(np.isfinite(cost)), strict=True))
    return [PlaceChoice(arm, spec.step, int(supply[r]), int(grasps[c]),
                        _TRANSFERS[int(transfer[r])], int(giver[r, c]), int(pick_grasp[r, c]),
                        float(cost[r, c]))
            for r, c in pairs]


def support_choices(problem: Problem, prune: bool, avoid: tuple[AvoidedChoice, ...] = ()
                    ) -> list[SupportChoice]:
    arrays = problem.arrays()
    choices = []
    for spec in problem.steps:
        if spec.support is None:
            continue
        for arm in range(problem.n_arms):
            costs = arrays.support[arm][spec.step]
            found = [SupportChoice(arm, spec.step, side, float(costs[side]))
                     for side in range(N_SIDES) if np.isfinite(costs[side])]
            found = [c for c in found if not any(avoids_support(a, c) for a in avoid)]
            if prune and found:
                found = [min(found, key=lambda c: c.cost)]
            choices += found
    return choices
