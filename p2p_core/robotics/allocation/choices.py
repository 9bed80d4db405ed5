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
    # a place-up or support-from-below whose approach comes near a brick on the plate
    approach_below: float = 0.0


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


def confirmed_blocks(problem: Problem, avoid: tuple[AvoidedChoice, ...]
                     ) -> set[tuple[str, int]]:
    """``(kind, step)`` of the holds from below that motion planning failed on where the
    allocation's approach test had flagged them (:meth:`Problem.approach_cost`): once it
    was right there, it is trusted for that step's other holds of the kind, so the
    re-allocation leaves them all out at once instead of one round each."""
    specs = {spec.step: spec for spec in problem.steps}
    found: set[tuple[str, int]] = set()
    for a in avoid:
        spec = specs.get(a.step)
        if spec is None or a.grasp is None or not spec.held_from_below(a.kind):
            continue
        key = ("support", a.step, a.grasp // 7) if a.kind == "support" else (
            "place", a.step, a.grasp)
        if problem.approach_cost(a.arm, key, a.step):
            found.add((a.kind, a.step))
    return found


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
    blocked = confirmed_blocks(problem, avoid)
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
                if ("place", spec.step) in blocked:
                    columns = [c for c in columns if not problem.approach_cost(
                        arm, ("place", spec.step, c.grasp), spec.step)]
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
    the giver ``(T,)``, its candidate pick grasps ``(T, C)`` and the cost of its part of the
    transfer with each ``(T, C)`` (inf if none). A relay has one candidate; a handover one
    per side of the brick, because the side the giver holds decides how the brick turns on
    its way to the receiver, and so where the receiver's wrist ends up."""

    giver: np.ndarray
    grasp: np.ndarray
    cost: np.ndarray


def _best_giver(problem: Problem, arrays: CostArrays, receiver: int, part: tuple[int, int],
                supply: np.ndarray, kind: Transfer) -> _Givers:
    n = len(supply)
    width = N_SIDES if kind == "handover" else 1
    best = _Givers(np.full(n, -1), np.full((n, width), -1), np.full((n, width), np.inf))
    for giver in range(problem.n_arms):
        if giver == receiver:
            continue
        pick = arrays.pick[giver][supply]  # (n, 28)
        if kind == "handover":
            total = pick + arrays.give[giver][receiver] + arrays.receive[receiver][giver]
            grasp, cost = _cheapest_per_side(total)
        else:
            total = pick + arrays.relay_put[giver][part][None, :]
            grasp = np.argmin(total, axis=1)[:, None]
            cost = np.take_along_axis(total, grasp, axis=1)
        better = cost.min(axis=1) < best.cost.min(axis=1)
        best.giver[better], best.grasp[better] = giver, grasp[better]
        best.cost[better] = cost[better]
    return best


def _cheapest_per_side(total: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per row of ``total (n, 28)``, the cheapest grasp of each side and its cost ``(n, 4)``."""
    by_side = total.reshape(len(total), N_SIDES, -1)
    offset = np.argmin(by_side, axis=2)
    cost = np.take_along_axis(by_side, offset[:, :, None], axis=2)[:, :, 0]
    return np.arange(N_SIDES)[None, :] * by_side.shape[2] + offset, cost


def _step_table(problem: Problem, arrays: CostArrays, penalties: Penalties, spec: StepSpec,
                arm: int, supply: np.ndarray, grasps: np.ndarray, place: np.ndarray,
                handover: _Givers, relay: _Givers) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                            np.ndarray]:
    """(cost (T, G), transfer code (T,), picking arm (T, G), pick grasp (T, G)) for one
    step and placing arm; transfer codes 0 none, 1 handover, 2 relay."""
    t, g = len(supply), len(grasps)
    if spec.skill == "place_up":
        return _handover_table(problem, arrays, penalties, spec, arm, grasps, place, handover)
    own = arrays.pick[arm][supply][:, grasps] + place[None, :]
    able = arrays.can_pick(arm)[supply]
    cost = np.where(able[:, None], own, np.inf)
    transfer = np.zeros(t, dtype=int)
    giver = np.full((t, g), arm)
    pick_grasp = np.broadcast_to(grasps[None, :], (t, g)).copy()
    if problem.relay_enabled:
        take = arrays.relay_pick[arm][spec.pose.part][grasps]
        relayed = relay.cost[:, :1] + take[None, :] + place[None, :] + penalties.relay
        use = ~able
        cost[use] = relayed[use]
        transfer[use] = 2
        giver[use] = relay.giver[use][:, None]
        pick_grasp[use] = relay.grasp[use][:, :1]
    return cost, transfer, giver, pick_grasp


def _handover_table(problem: Problem, arrays: CostArrays, penalties: Penalties,
                    spec: StepSpec, arm: int, grasps: np.ndarray, place: np.ndarray,
                    handover: _Givers) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_step_table` of a place-up: the receiving tool must hold the brick where the
    place grasp needs it, so the exact receiving chain of each (pick grasp, place grasp)
    replaces the nominal one priced in the giver's cost, and the cheapest pick grasp is kept
    per place grasp."""
    t, g = len(handover.giver), len(grasps)
    nominal = np.array([arrays.receive[arm].get(int(k), np.inf) if k >= 0 else np.inf
                        for k in handover.giver])
    exact = _exact_receives(problem, arm, spec, handover, grasps)  # (T, C, G)
    given = np.full(handover.cost.shape, np.inf)
    np.subtract(handover.cost, nominal[:, None], out=given, where=np.isfinite(handover.cost))
    total = given[:, :, None] + exact
    best = np.argmin(total, axis=1)  # (T, G)
    cost = np.take_along_axis(total, best[:, None, :], axis=1)[:, 0] + place[None, :] \
        + penalties.handover
    giver = np.broadcast_to(handover.giver[:, None], (t, g))
    pick_grasp = np.take_along_axis(handover.grasp, best, axis=1)
    return cost, np.ones(t, dtype=int), giver, pick_grasp


def _exact_receives(problem: Problem, arm: int, spec: StepSpec, givers: _Givers,
                    grasps: np.ndarray) -> np.ndarray:
    """``(T, C, G)``: the cost of ``arm`` receiving each supply row's brick from its giver
    with each candidate pick grasp, where each place grasp needs it: inf where it cannot, or
    where its links would meet a brick already on the plate at this step. The chains are
    solved in one batch (:meth:`Geometry.handover_receive`)."""
    table, part = problem.table, spec.pose.part
    rows, width = givers.grasp.shape
    keys: dict[tuple[int, int], list[tuple[str, int, tuple[int, int], int, int]]] = {}
    for r in range(rows):
        for c in range(width):
            if givers.giver[r] >= 0 and np.isfinite(givers.cost[r, c]):
                keys[(r, c)] = [("receive", int(givers.giver[r]), part, int(givers.grasp[r, c]),
                                 int(grasp)) for grasp in grasps]
    missing = {key for row in keys.values() for key in row if not table.has(arm, key)}
    if missing:
        geometry = Geometry(problem.cell)
        for key in missing:
            _, giver, _, pick, grasp = key
            table.request(arm, key, geometry.handover_receive(giver, arm, part, pick, grasp))
        table.solve()
    out = np.full((rows, width, len(grasps)), np.inf)
    for (r, c), row in keys.items():
        for column, key in enumerate(row):
            cost = table.cost(arm, key)
            if np.isfinite(cost) and problem.usable_at(arm, key, spec.step):
                out[r, c, column] = cost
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
    blocked = confirmed_blocks(problem, avoid)
    for spec in problem.steps:
        if spec.support is None:
            continue
        for arm in range(problem.n_arms):
            costs = arrays.support[arm][spec.step]
            found = [SupportChoice(arm, spec.step, side, float(costs[side]))
                     for side in range(N_SIDES) if np.isfinite(costs[side])]
            found = [c for c in found if not any(avoids_support(a, c) for a in avoid)]
            if ("support", spec.step) in blocked:
                found = [c for c in found if not problem.approach_cost(
                    arm, ("support", spec.step, c.side), spec.step)]
            if prune and found:
                found = [min(found, key=lambda c: c.cost)]
            choices += found
    return choices
