"""The allocation problem: steps on the plate, the supply, and the cost tables of every choice.

Chain keys in the table (per arm):

- ``("place", step, grasp)`` place-down (top hold) or place-up (bottom hold) at the target;
- ``("support", step, side)`` support-top or support-bottom at the sequence's support cell;
- ``("pick", supply, grasp)`` pick from a supply brick;
- ``("relay_put", part, grasp)`` / ``("relay_pick", part, grasp)`` at the relay slot (only for
  the parts that can need it: :func:`relay_parts`; missing keys cost infinity);
- ``("give", receiver)`` / ``("receive", giver)`` at the handover point.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Hashable
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from p2p_core.artifacts.sequence import AssemblySequence, AssemblyStep, Support
from p2p_core.bricks import BrickDesign
from p2p_core.robotics.allocation.obstruction import (
    NEVER,
    PlacedBoxes,
    first_blocking_step,
    usable_at,
)
from p2p_core.robotics.allocation.tables import ChainTable
from p2p_core.robotics.cell import SupplyMode, Workcell
from p2p_core.robotics.placement import (
    N_GRASP_SLOTS,
    N_SIDES,
    BrickPose,
    Grasp,
    PlateFrame,
    cell_frame,
    grasp_frame,
    grasp_frames,
    grasp_point_part,
    part_contact,
    part_grasps,
    tool_frame,
)
from p2p_core.robotics.skills import skill_patterns, waypoint_chains, waypoint_poses
from p2p_core.robotics.spatial import Array, rot_z
from p2p_core.robotics.spatial import pose as make_pose
from p2p_core.robotics.supply import SupplyFull, layout_stations, layout_supply
from p2p_core.robotics.waypoints import OK

Part = tuple[int, int]


@dataclass(frozen=True)
class StepSpec:
    step: int
    brick: int
    pose: BrickPose
    skill: Literal["place_down", "place_up"]
    support: Support | None
    grasps: tuple[Grasp, ...]
    note: str = ""
    # a place-up's other held cells (the sequence's press options): (grasps, support) each;
    # ``grasps`` then holds every variant's grasps until one variant is chosen (``option``:
    # the index of the press option chosen, None for the sequence's press)
    variants: tuple[tuple[tuple[Grasp, ...], Support], ...] = ()
    option: int | None = None

    @property
    def support_cell(self) -> tuple[int, int, int] | None:
        return None if self.support is None else (self.support.x, self.support.y, self.support.z)

    def held_from_below(self, kind: str) -> bool:
        """Whether this step's ``kind`` of hold (``place`` or ``support``) comes up from
        under the structure: a place-up, a support-bottom."""
        if kind == "place":
            return self.skill == "place_up"
        return kind == "support" and self.support is not None and self.support.kind == "bottom"


@dataclass
class CostArrays:
    """The solved tables as arrays (inf where infeasible), per arm: ``place[arm] (J, 28)``,
    ``support[arm] (J, 4)``, ``pick[arm] (S, 28)``, ``relay_put/relay_pick[arm][part] (28,)``
    and ``give[arm][receiver]``, ``receive[arm][giver]``."""

    place: list[Array]
    support: list[Array]
    pick: list[Array]
    relay_put: list[dict[Part, Array]]
    relay_pick: list[dict[Part, Array]]
    give: list[dict[int, float]]
    receive: list[dict[int, float]]

    def can_pick(self, arm: int) -> Array:
        return np.asarray(np.isfinite(self.pick[arm]).any(axis=1))


@dataclass
class Problem:
    cell: Workcell
    offset: tuple[int, int]
    steps: list[StepSpec]
    table: ChainTable
    supply: list[tuple[int, BrickPose]] = field(default_factory=list)
    stations: frozenset[int] = frozenset()  # supply slots restocked after every pick
    relay_enabled: bool = False
    placed: PlacedBoxes | None = None  # the design's bricks, for chains posed off the design
    approach_penalty: float = 0.0  # rad, see :meth:`approach_cost`
    _arrays: CostArrays | None = None
    _blocking: dict[tuple[int, Hashable], int] = field(default_factory=dict)

    @property
    def n_arms(self) -> int:
        return len(self.cell.arms)

    def parts(self) -> list[Part]:
        return sorted({s.pose.part for s in self.steps})

    def place_cost(self, arm: int, step: int, grasp: int) -> float:
        return self.table.cost(arm, ("place", step, grasp))

    def support_cost(self, arm: int, step: int, side: int) -> float:
        return self.table.cost(arm, ("support", step, side))

    def pick_cost(self, arm: int, supply: int, grasp: int) -> float:
        return self.table.cost(arm, ("pick", supply, grasp))

    def usable_at(self, arm: int, key: Hashable, step: int) -> bool:
        """Whether a solved chain keeps clear of the bricks on the plate at ``step``
        (:mod:`.obstruction`; always true without :attr:`placed`)."""
        if self.placed is None:
            return True
        return usable_at(self._first_blocking(arm, key, approach_only=False), step)

    def approach_cost(self, arm: int, key: Hashable, step: int) -> float:
        """:attr:`approach_penalty` where the chain's approach (its first configuration)
        comes within the brick clearance of a brick already on the plate at ``step``, else 0
        (also for a chain not solved).

        Meant for the holds from below (place-up, support-bottom): their tool comes up
        under the structure, and an approach box that meets a brick there predicted every
        such motion failure on the shared designs. Link boxes are axis-aligned, so never
        smaller than the shapes: a cost, not a rule, and the motion planner still decides."""
        if self.approach_penalty <= 0 or self.placed is None \
                or self.table.cost(arm, key) == np.inf:
            return 0.0
        blocked = not usable_at(self._first_blocking(arm, key, approach_only=True), step)
        return self.approach_penalty if blocked else 0.0

    def _first_blocking(self, arm: int, key: Hashable, approach_only: bool) -> int:
        """The first step a brick blocks the chain at (all its configurations, or only its
        approach), worked out once."""
        assert self.placed is not None
        remembered = (arm, ("approach", key) if approach_only else key)
        if remembered not in self._blocking:
            result = self.table.get(arm, key)
            self._blocking[remembered] = first_blocking_step(
                self.cell.arms[arm], result.q[:1] if approach_only else result.q,
                self.placed, self.cell.spec.skills.brick_clearance_m) if result.ok else NEVER
        return self._blocking[remembered]

    def can_pick(self, arm: int, supply: int) -> bool:
        """Whether ``arm`` can pick that supply brick with a grasp some step places with."""
        return bool(self.arrays().can_pick(arm)[supply])

    def arrays(self) -> CostArrays:
        if self._arrays is None:
            self._arrays = self._build_arrays()
        return self._arrays

    def _below_cost(self, arm: int, key: Hashable, step: int, from_below: bool) -> float:
        cost = self.table.cost(arm, key)
        return cost + self.approach_cost(arm, key, step) if from_below else cost

    def _build_arrays(self) -> CostArrays:
        n_steps, n_supply = len(self.steps), len(self.supply)
        out = CostArrays([], [], [], [], [], [], [])
        for arm in range(self.n_arms):
            cost = self.table.cost
            place = np.full((n_steps, N_GRASP_SLOTS), np.inf)
            support = np.full((n_steps, N_SIDES), np.inf)
            for spec in self.steps:
                for g in spec.grasps:
                    place[spec.step, g.id] = self._below_cost(
                        arm, ("place", spec.step, g.id), spec.step,
                        spec.held_from_below("place"))
                if spec.support is not None:
                    support[spec.step] = [self._below_cost(
                        arm, ("support", spec.step, side), spec.step,
                        spec.held_from_below("support")) for side in range(N_SIDES)]
            pick = np.full((n_supply, N_GRASP_SLOTS), np.inf)
            for index, (_, pose) in enumerate(self.supply):
                for g in part_grasps(*pose.part):
                    pick[index, g.id] = cost(arm, ("pick", index, g.id))
            put, take = {}, {}
            for part in self.parts():
                put[part] = np.full(N_GRASP_SLOTS, np.inf)
                take[part] = np.full(N_GRASP_SLOTS, np.inf)
                for g in part_grasps(*part):
                    put[part][g.id] = cost(arm, ("relay_put", part, g.id))
                    take[part][g.id] = cost(arm, ("relay_pick", part, g.id))
            others = [o for o in range(self.n_arms) if o != arm]
            out.place.append(place)
            out.support.append(support)
            out.pick.append(pick)
            out.relay_put.append(put)
            out.relay_pick.append(take)
            out.give.append({o: cost(arm, ("give", o)) for o in others})
            out.receive.append({o: cost(arm, ("receive", o)) for o in others})
        return out


class Geometry:
    """Tool poses of every chain the problem needs, for one cell."""

    def __init__(self, cell: Workcell):
        self.cell = cell
        self.plate = PlateFrame(cell.spec.plate)
        self.patterns = skill_patterns(cell.spec.skills)
        self.twist = np.radians(cell.spec.skills.twist_deg)

    def chain(self, skill: str, contact: Array) -> Array:
        return waypoint_poses(self.patterns[skill], contact, self.twist)  # type: ignore[index]

    def on_brick(self, skill: str, pose: BrickPose, grasp: Grasp) -> Array:
        hold = self.patterns[skill].hold  # type: ignore[index]
        return self.chain(skill, grasp_frame(self.plate, pose, grasp, hold))

    def on_bricks(self, skill: str, bricks: list[BrickPose], grasps: list[Grasp]) -> Array:
        """:meth:`on_brick` for many (brick, grasp) pairs: ``(M, k, 4, 4)``."""
        pattern = self.patterns[skill]  # type: ignore[index]
        contacts = grasp_frames(self.plate, bricks, grasps, pattern.hold)
        return waypoint_chains(pattern, contacts, self.twist)

    def on_cell(self, skill: str, cell_xyz: tuple[int, int, int], side: int) -> Array:
        hold = self.patterns[skill].hold  # type: ignore[index]
        return self.chain(skill, cell_frame(self.plate, *cell_xyz, side, hold))

    def handover(self, giver: int, receiver: int) -> tuple[Array, Array]:
        give, receive = self._handover_contacts(giver, receiver)
        return self.chain("handover_give", give), self.chain("handover_receive", receive)

    def _handover_contacts(self, giver: int, receiver: int) -> tuple[Array, Array]:
        spec = self.cell.spec.handover
        assert spec is not None
        point = np.asarray(spec.point_m, dtype=float)
        direction = (self.cell.arms[receiver].base[:2, 3] - self.cell.arms[giver].base[:2, 3])
        height = self.cell.spec.plate.brick_height_m
        give = tool_frame(point + np.array([0.0, 0.0, height]), direction, "top")
        return give, tool_frame(point, -direction, "bottom")

    def handover_receive(self, giver: int, receiver: int, part: Part, pick_grasp: int,
                         place_grasp: int) -> Array:
        """The receiving chain for one brick: where the receiving tool must hold it so that
        the brick, as the giver's pick grasp carries it, sits in that tool as the place grasp
        expects. Each grasp presses the stud row next to its side, so for a brick two studs
        wide the giver's and the receiver's rows differ and the tools are not coaxial. Of
        the brick's two symmetric orientations, the one nearest the nominal pose."""
        give, nominal = self._handover_contacts(giver, receiver)
        plate = self.cell.spec.plate
        in_hand = part_contact(part, Grasp.from_id(pick_grasp), "top", plate)
        on_tool = part_contact(part, Grasp.from_id(place_grasp), "bottom", plate)
        brick = give @ np.linalg.inv(in_hand)
        options = [brick @ turn @ on_tool for turn in (np.eye(4), make_pose(rot_z(np.pi)))]
        best = min(options, key=lambda f: float(np.linalg.norm(f[:3, 3] - nominal[:3, 3])
                                                 + np.linalg.norm(f[:3, 2] - nominal[:3, 2])))
        return self.chain("handover_receive", best)

    def relay_pose(self, part: Part) -> BrickPose | None:
        relay = self.cell.spec.relay
        if relay is None:
            return None
        return BrickPose(part[0], part[1], relay.x_stud, relay.y_stud, 0, relay.long_axis == "x")


# -- building ---------------------------------------------------------------------------------


def design_offset(design: BrickDesign, cell: Workcell) -> tuple[int, int]:
    """Plate offset that centres the design's footprint on the build area."""
    area = cell.spec.build_area
    xs = [b.x for b in design.bricks] + [b.x + b.h for b in design.bricks]
    ys = [b.y for b in design.bricks] + [b.y + b.w for b in design.bricks]
    cx = (area.x_studs[0] + area.x_studs[1]) / 2.0
    cy = (area.y_studs[0] + area.y_studs[1]) / 2.0
    return (int(np.floor(cx - (min(xs) + max(xs)) / 2.0)),
            int(np.floor(cy - (min(ys) + max(ys)) / 2.0)))


def fit_problem(design: BrickDesign, cell: Workcell, offset: tuple[int, int]) -> str:
    """Why the design does not fit the build area at that offset ('' when it does)."""
    area = cell.spec.build_area
    for index, brick in enumerate(design.bricks):
        x, y = brick.x + offset[0], brick.y + offset[1]
        inside = (area.x_studs[0] <= x and x + brick.h <= area.x_studs[1]
                  and area.y_studs[0] <= y and y + brick.w <= area.y_studs[1])
        if not inside or brick.z >= area.max_layers:
            return (f"brick {index} ({brick.to_text()}) lands at plate ({x},{y},{brick.z}), "
                    f"outside the build area x {area.x_studs}, y {area.y_studs}, "
                    f"layers < {area.max_layers} of cell {cell.name}")
    return ""


def press_grasps(step: AssemblyStep, pose: BrickPose, offset: tuple[int, int],
                 match: bool) -> tuple[tuple[Grasp, ...], str]:
    """The grasps whose two-stud tool window is the sequence's press footprint or one of its
    press options (presses the stability check covered); all grasps when none matches or
    matching is off."""
    every = part_grasps(*pose.part)
    if not match:
        return every, ""
    footprints = [(step.press_x, step.press_y, step.press_h, step.press_w),
                  *((o.x, o.y, o.h, o.w) for o in step.press_options)]
    covered = [{(i + offset[0], j + offset[1]) for i in range(x, x + h) for j in range(y, y + w)}
               for x, y, h, w in footprints]
    matching = tuple(g for g in every if grasp_window(pose, g) in covered)
    if matching:
        return matching, ""
    press = covered[0]
    touching = tuple(g for g in every if grasp_window(pose, g) & press)
    if touching:
        return touching, "no grasp window equals the press footprint; using grasps over it"
    return every, "the press footprint is under no grasp window; using every grasp"


def grasp_window(pose: BrickPose, grasp: Grasp) -> set[tuple[int, int]]:
    """Plate stud cells under the tool for a grasp (the row next to the side, 1-2 studs)."""
    point, normal = grasp_point_part(pose.short, pose.long, grasp)
    along = np.array([-normal[1], normal[0]])
    length = pose.long if grasp.side % 2 == 0 else pose.short
    span = [0.0] if length == 1 else [-0.5, 0.5]
    cells = set()
    for s in span:
        p = pose.centre_studs + pose.part_to_plate(point + along * s)
        cells.add((int(np.floor(p[0])), int(np.floor(p[1]))))
    return cells


def make_steps(design: BrickDesign, sequence: AssemblySequence, offset: tuple[int, int],
               match_press: bool, only: set[int] | None = None) -> list[StepSpec]:
    """The sequence's steps on the plate (``only`` those step numbers, if given)."""
    steps = []
    file_order = sequence.sequencer == "file_order"
    for number, step in enumerate(sequence.steps):
        if only is not None and number not in only:
            continue
        brick = design.bricks[step.brick]
        pose = BrickPose.of(brick, offset)
        grasps, note = press_grasps(step, pose, offset, match_press and not file_order)
        support = _on_plate(step.support, offset)
        variants: tuple[tuple[tuple[Grasp, ...], Support], ...] = ()
        if step.skill == "place_up" and support is not None and step.press_options:
            variants = ((grasps, support), *(
                (press_grasps(step.model_copy(update={"press_x": o.x, "press_y": o.y,
                                                      "press_options": ()}),
                              pose, offset, match_press)[0], _shifted(o.support, offset))
                for o in step.press_options if o.support is not None))
            grasps = tuple(dict.fromkeys(g for v, _ in variants for g in v))
        steps.append(StepSpec(number, step.brick, pose, step.skill, support, grasps, note,
                              variants))
    return steps


def _on_plate(support: Support | None, offset: tuple[int, int]) -> Support | None:
    return None if support is None else _shifted(support, offset)


def _shifted(support: Support, offset: tuple[int, int]) -> Support:
    return support.model_copy(update={"x": support.x + offset[0], "y": support.y + offset[1]})


def _request_many(table: ChainTable, arm: int, keys: list[tuple[object, ...]],
                  chains: Array) -> None:
    for key, chain in zip(keys, chains, strict=True):
        table.request(arm, key, chain)


def request_steps(table: ChainTable, geometry: Geometry, steps: list[StepSpec],
                  prefix: tuple[object, ...]) -> None:
    """The place and support chains of some steps, for every arm, under keys with a prefix."""
    by_skill: dict[str, tuple[list[tuple[object, ...]], list[BrickPose], list[Grasp]]] = {}
    for spec in steps:
        keys, poses, grasps = by_skill.setdefault(spec.skill, ([], [], []))
        for grasp in spec.grasps:
            keys.append((*prefix, "place", spec.step, grasp.id))
            poses.append(spec.pose)
            grasps.append(grasp)
    for skill, (keys, poses, grasps) in by_skill.items():
        chains = geometry.on_bricks(skill, poses, grasps)
        for arm in range(len(geometry.cell.arms)):
            for key, chain in zip(keys, chains, strict=True):
                table.request(arm, key, chain)
    for spec in steps:
        holds = [spec.support] + [support for _, support in spec.variants[1:]]
        for variant, support in enumerate(holds):
            if support is None:
                continue
            skill = "support_top" if support.kind == "top" else "support_bottom"
            for side in range(N_SIDES):
                chain = geometry.on_cell(skill, (support.x, support.y, support.z), side)
                suffix = (variant,) if variant else ()
                for arm in range(len(geometry.cell.arms)):
                    table.request(arm, (*prefix, "support", spec.step, side, *suffix), chain)


def request_targets(problem: Problem, geometry: Geometry) -> None:
    """Place, support and handover chains for every arm (relays: :func:`request_relays`)."""
    table = problem.table
    request_steps(table, geometry, problem.steps, ())
    if problem.cell.spec.handover is not None:
        for arm in range(problem.n_arms):
            for other in range(problem.n_arms):
                if other != arm:
                    give, _ = geometry.handover(arm, other)
                    _, receive = geometry.handover(other, arm)
                    table.request(arm, ("give", other), give)
                    table.request(arm, ("receive", other), receive)
    table.solve()


def relay_parts(problem: Problem) -> set[Part]:
    """Parts some arm could place down but cannot pick from any supply slot with a grasp it
    places with: only these can need the relay slot."""
    slots: dict[Part, list[int]] = {}
    for index, (_, pose) in enumerate(problem.supply):
        slots.setdefault(pose.part, []).append(index)
    needed = set()
    for spec in problem.steps:
        part = spec.pose.part
        if spec.skill != "place_down" or part in needed:
            continue
        for arm in range(problem.n_arms):
            usable = [g.id for g in spec.grasps
                      if np.isfinite(problem.place_cost(arm, spec.step, g.id))]
            direct = any(np.isfinite(problem.pick_cost(arm, t, g))
                         for t in slots.get(part, ()) for g in usable)
            if usable and not direct:
                needed.add(part)
    return needed


def request_relays(problem: Problem, geometry: Geometry) -> None:
    """The relay slot's put and pick chains, for the parts that can need them (requested
    after the supply is laid out: a third of all chains otherwise, rarely used)."""
    if not problem.relay_enabled:
        return
    keys: list[tuple[Part, int]] = []
    poses: list[BrickPose] = []
    grasps: list[Grasp] = []
    for part in sorted(relay_parts(problem)):
        relay = geometry.relay_pose(part)
        if relay is not None:
            for grasp in part_grasps(*part):
                keys.append((part, grasp.id))
                poses.append(relay)
                grasps.append(grasp)
    if not keys:
        return
    put = geometry.on_bricks("place_down", poses, grasps)
    take = geometry.on_bricks("pick", poses, grasps)
    for arm in range(problem.n_arms):
        _request_many(problem.table, arm, [("relay_put", *k) for k in keys], put)
        _request_many(problem.table, arm, [("relay_pick", *k) for k in keys], take)
    problem.table.solve()
    problem._arrays = None


def pick_grasps(problem: Problem) -> dict[Part, tuple[Grasp, ...]]:
    """The grasps worth solving picks for: those some step of the part places with (a
    place-down picks with its place grasp; a relay's giver picks with one of them too), and
    every grasp of a part that some step places up (the handover's giver picks with any)."""
    needed: dict[Part, set[Grasp]] = {}
    for spec in problem.steps:
        grasps = needed.setdefault(spec.pose.part, set())
        grasps |= set(part_grasps(*spec.pose.part) if spec.skill == "place_up" else spec.grasps)
    return {part: tuple(sorted(g, key=lambda x: x.id)) for part, g in needed.items()}


def supply_demand(problem: Problem, spares: int) -> dict[int, Counter[Part]]:
    """Per arm and part, how many supply bricks to lay in its band.

    The steps of each part are shared out evenly between the arms (load balance will ask for
    that), each step going to the arm it suits best relative to the others; a step only one
    arm can place goes to that arm. Every arm also gets ``spares`` of every part.
    """
    n = problem.n_arms
    demand: dict[int, Counter[Part]] = {a: Counter() for a in range(n)}
    by_part: dict[Part, list[StepSpec]] = {}
    for spec in problem.steps:
        by_part.setdefault(spec.pose.part, []).append(spec)
    for part, specs in by_part.items():
        cap = -(-len(specs) // n)
        costs = np.array([[min((problem.place_cost(a, s.step, g.id) for g in s.grasps),
                               default=np.inf) for a in range(n)] for s in specs])
        order = np.argsort(np.isfinite(costs).sum(axis=1), kind="stable")
        for row in order:
            finite = np.isfinite(costs[row])
            if not finite.any():
                demand[_nearest_arm(problem, specs[row])][part] += 1
                continue
            cheapest = np.min(costs[row][finite])
            relative = np.where(finite, costs[row] - cheapest, np.inf)
            for arm in np.argsort(relative, kind="stable"):
                if finite[arm] and (demand[int(arm)][part] < cap or finite.sum() == 1):
                    demand[int(arm)][part] += 1
                    break
            else:
                demand[int(np.argmin(relative))][part] += 1
    for arm in demand:
        for part in problem.parts():
            demand[arm][part] += spares
    return demand


def _nearest_arm(problem: Problem, spec: StepSpec) -> int:
    plate = PlateFrame(problem.cell.spec.plate)
    xy = plate.studs_to_world_xy(spec.pose.centre_studs)
    distances = [np.linalg.norm(arm.base[:2, 3] - xy) for arm in problem.cell.arms]
    return int(np.argmin(distances))


def station_wants(problem: Problem) -> dict[int, list[list[tuple[int, int, bool]]]]:
    """Per arm, per part: the orientations (turned or not) its steps have on the plate, the
    most common first. Every arm gets every part, so either can place any step."""
    counts: dict[Part, Counter[bool]] = {}
    for spec in problem.steps:
        counts.setdefault(spec.pose.part, Counter())[spec.pose.turned] += 1
    per_part = [[(part[0], part[1], turned) for turned, _ in counter.most_common()]
                for part, counter in sorted(counts.items())]
    return {arm: per_part for arm in range(problem.n_arms)}


def lay_out_supply(problem: Problem, geometry: Geometry, spares: int,
                   mode: SupplyMode = "auto", rounds: int = 3) -> str:
    """Lay the supply, solve its pick chains, move slots their own arm cannot pick.

    ``single`` bricks, ``stations``, or ``auto``: single bricks when the sequence has at most
    the cell's ``single_max_steps`` steps and they fit, else stations.
    Returns '' or why the supply could not be laid out.
    """
    spec = problem.cell.spec
    if mode == "auto" and len(problem.steps) > spec.supply.single_max_steps:
        mode = "stations"
    if mode != "stations":
        demand = supply_demand(problem, spares)
        reason = _lay_out(problem, geometry, rounds,
                          lambda blocked: layout_supply(spec, demand, blocked))
        if not reason or mode == "single":
            return reason
    wanted = station_wants(problem)
    reason = _lay_out(problem, geometry, rounds,
                      lambda blocked: layout_stations(spec, wanted, blocked))
    problem.stations = frozenset(range(len(problem.supply)))
    return reason


Layout = Callable[[set[tuple[int, int, int, int]]], list[tuple[int, BrickPose]]]


def _lay_out(problem: Problem, geometry: Geometry, rounds: int, layout: Layout) -> str:
    blocked: set[tuple[int, int, int, int]] = set()
    for _ in range(rounds):
        try:
            laid = layout(blocked)
        except SupplyFull as exc:
            return str(exc)
        problem.supply = laid
        wanted = pick_grasps(problem)
        items = [(pose, g) for _, pose in laid for g in wanted.get(pose.part, ())]
        fresh = [(pose, g) for pose, g in items
                 if not problem.table.has(0, ("pick_at", pose, g.id))]
        if fresh:
            chains = geometry.on_bricks("pick", [p for p, _ in fresh], [g for _, g in fresh])
            for arm in range(problem.n_arms):
                _request_many(problem.table, arm,
                              [("pick_at", p, g.id) for p, g in fresh], chains)
        problem.table.solve()
        unreachable = [(arm, pose) for arm, pose in laid if not _pickable(problem, arm, pose)]
        if not unreachable:
            break
        blocked |= {(arm, pose.x, pose.y, int(pose.turned)) for arm, pose in unreachable}
    _alias_pick_keys(problem)
    return ""


def _pickable(problem: Problem, arm: int, pose: BrickPose) -> bool:
    return any(problem.table.has(arm, key := ("pick_at", pose, g.id))
               and problem.table.get(arm, key).failure == OK
               for g in part_grasps(*pose.part))


def _alias_pick_keys(problem: Problem) -> None:
    """Expose the pick chains under ``("pick", supply index, grasp)``."""
    for index, (_, pose) in enumerate(problem.supply):
        for arm in range(problem.n_arms):
            for grasp in part_grasps(*pose.part):
                if problem.table.has(arm, ("pick_at", pose, grasp.id)):
                    problem.table.alias(arm, ("pick", index, grasp.id),
                                        ("pick_at", pose, grasp.id))
