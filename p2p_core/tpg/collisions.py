"""Collision edges: order the node pairs of the two arms that may not run at the same time.

Segments are visited in the sequential plan's order. For segment ``S`` of arm ``j`` the
other arm ``i`` has passed through some nodes since the latest of its nodes that already
precede ``S`` (by task edges or earlier collision edges) and before the node it rests on
while ``S`` runs in the sequential plan (that rest node and ``S`` were checked together by
the motion planner). Those nodes are *unordered* with ``S``: each pair ``(u, v)`` is checked
with the world's arm-to-arm test (``valid_pairs`` at the graph's margin, held bricks and
contact sets of both nodes); for every ``v`` whose latest colliding ``u`` is not yet ordered
before it, the edge ``u + 1 -> v`` makes arm ``j`` wait until arm ``i`` has left ``u``. All
edges point forward in the sequential order, so the graph stays acyclic. Each arm's
segments fall into runs that see the same ordering whatever the earlier runs found
(:func:`independent_runs`); the runs are searched side by side, in this process and a
forked one (:mod:`p2p_core.side_by_side`).

Broad phase: per node, the world's bounding boxes of every collision body
(``link_boxes``); a pair is sent to the exact check only when some body of one arm comes
within the margin of some body of the other.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import partial

import numpy as np

from p2p_core.motion.scene import Held, Scene
from p2p_core.protocols import SchedulerWorld
from p2p_core.robotics.spatial import Array, boxes_overlap, near_body_pairs
from p2p_core.side_by_side import run_side_by_side
from p2p_core.tpg.graph import Edge, latest_predecessors
from p2p_core.tpg.nodes import NodeLoad, PlanNodes

WAVES = (1, 3, 12, 48, 1 << 30)  # candidates per node checked in each round
BOX_GROWTH_M = 1e-6  # float32 rounds coordinates near 1 m by 6e-8 m at most


@dataclass
class NodeBoxes:
    """Per arm: body boxes of every node ``(N, B, 6)`` (held box slot NaN-free, padded)."""

    boxes: list[Array]


@dataclass
class PairStats:
    candidate_pairs: int = 0
    exact_pairs: int = 0
    scenes: dict[tuple[object, object], int] = field(default_factory=dict)

    def add(self, other: PairStats) -> None:
        self.candidate_pairs += other.candidate_pairs
        self.exact_pairs += other.exact_pairs
        for key, count in other.scenes.items():
            self.scenes[key] = self.scenes.get(key, 0) + count


def node_boxes(world: SchedulerWorld, nodes: PlanNodes) -> NodeBoxes:
    """Body boxes of every node, the held box included where the node carries one (a node
    without one gets an empty box far below the world)."""
    out = []
    for chain in nodes.arms:
        groups: dict[tuple[object, ...], list[int]] = {}
        for index, load in enumerate(chain.load):
            groups.setdefault(load.key(), []).append(index)
        n_bodies = None
        parts: dict[int, Array] = {}
        for members in groups.values():
            load = chain.load[members[0]]
            _set_loads(world, nodes, {chain.arm: load})
            boxes = world.link_boxes(chain.arm, chain.q[members])
            parts.update(zip(members, boxes, strict=True))
            width = boxes.shape[1] if load.held is not None else boxes.shape[1] + 1
            n_bodies = width if n_bodies is None else max(n_bodies, width)
        assert n_bodies is not None
        stacked = np.full((len(chain), n_bodies, 6), 0.0)
        stacked[:, :, :3], stacked[:, :, 3:] = -1e3, -1e3 - 1.0  # empty: min > max
        for index, boxes in parts.items():
            stacked[index, :boxes.shape[0]] = boxes
        out.append(_single_precision(stacked))
    return NodeBoxes(out)


def _single_precision(boxes: Array) -> Array:
    """The boxes in float32, each grown by 1 um so that rounding never shrinks one: the
    broad phase moves half the memory, and it stays conservative (exact checks follow)."""
    out = boxes.astype(np.float32)
    out[..., :3] -= np.float32(BOX_GROWTH_M)
    out[..., 3:] += np.float32(BOX_GROWTH_M)
    return out


def _set_loads(world: SchedulerWorld, nodes: PlanNodes, loads: dict[int, NodeLoad]) -> None:
    """Give the world the held boxes and contact sets of these nodes (no bricks: the graph
    checks arm against arm only). Skipped when the world already has them."""
    key = tuple(sorted((arm, load.key()) for arm, load in loads.items()))
    if getattr(nodes, "_loaded", None) == (id(world), key):
        return
    nodes._loaded = (id(world), key)  # type: ignore[attr-defined]
    n_arms = len(nodes.arms)
    held: list[Held | None] = [None] * n_arms
    allowed: list[frozenset[str]] = [frozenset()] * n_arms
    allowed_held: list[frozenset[str]] = [frozenset()] * n_arms
    for arm, load in loads.items():
        held[arm] = load.held
        allowed[arm], allowed_held[arm] = load.allowed, load.allowed_held
    world.set_scene(Scene(boxes=(), held=tuple(held),
                          arm_q=tuple(tuple(float(v) for v in a.q[0]) for a in nodes.arms),
                          allowed=tuple(allowed), allowed_held=tuple(allowed_held)))


def _overlap(a: Array, b: Array, margin: float) -> Array:
    """Any body of ``a (..., Ba, 6)`` within ``margin`` of any body of ``b (..., Bb, 6)``."""
    shape = np.broadcast_shapes(a.shape[:-2], b.shape[:-2])
    a = np.broadcast_to(a, (*shape, *a.shape[-2:])).reshape(-1, *a.shape[-2:])
    b = np.broadcast_to(b, (*shape, *b.shape[-2:])).reshape(-1, *b.shape[-2:])
    p, _, _ = near_body_pairs(a, b, margin)
    result = np.zeros(len(a), dtype=bool)
    result[p] = True
    out: Array = result.reshape(shape)
    return out


def _whole(boxes: Array) -> Array:
    return np.concatenate([boxes[..., :3].min(axis=-2), boxes[..., 3:].max(axis=-2)], axis=-1)


def _arms_near(a: Array, b: Array, margin: float) -> Array:
    """``(U, V)``: node pairs whose boxes around the whole arm come within ``margin``."""
    return boxes_overlap(_whole(a)[:, None], _whole(b)[None], margin)


def _bodies_near(a: Array, b: Array, ia: Array, ib: Array, margin: float,
                 budget: int = 4_000_000) -> Array:
    """``(P,)``: whether some body of node ``a[ia[p]] (B, 6)`` comes within ``margin`` of
    some body of node ``b[ib[p]]``, gathered in chunks of at most ``budget`` body pairs."""
    out = np.zeros(len(ia), dtype=bool)
    step = max(1, budget // max(1, a.shape[1] * b.shape[1]))
    for start in range(0, len(ia), step):
        part = slice(start, start + step)
        out[part] = _overlap(a[ia[part]], b[ib[part]], margin)
    return out


def _pairs_near(a: Array, b: Array, margin: float) -> Array:
    """``(U, V)``: node pairs whose bodies come within ``margin``. The boxes around each
    node's whole arm go first; bodies are compared only for the node pairs that pass."""
    out = _arms_near(a, b, margin)
    us, vs = np.nonzero(out)
    out[us, vs] = _bodies_near(a, b, us, vs, margin)
    return out


def rest_node(nodes: PlanNodes, arm: int, seq_time: float) -> int:
    """The node ``arm`` rests on at ``seq_time`` of the sequential plan (the latest reached)."""
    times = nodes.arms[arm].seq_time
    return int(np.searchsorted(times, seq_time + 1e-9, side="right") - 1)


def seen_side_by_side(nodes: PlanNodes, i: int, j: int, u_nodes: Array, v_nodes: Array
                      ) -> Array:
    """``(U, V)``: pairs the motion planner already checked together, so no edge is needed.

    While arm ``i`` moved from ``u - 1`` through ``u`` to ``u + 1`` in the sequential plan,
    arm ``j`` stood still at one node ``r``, and the planner checked that whole motion
    against it (at its own margin). A node ``v`` where arm ``j`` stands still at ``r``'s
    configuration, holding the same brick (``v - 1`` is at the same configuration: a
    dwell, or a wait at the end of a move), is that same pair of bodies whichever contact
    sets its segment has: the resting arm's were not used by the planner either."""
    chain_i, chain_j = nodes.arms[i], nodes.arms[j]
    out = np.zeros((len(u_nodes), len(v_nodes)), dtype=bool)
    q_j = chain_j.q
    still_v = (v_nodes >= 1) & np.all(q_j[v_nodes] == q_j[np.maximum(v_nodes - 1, 0)], axis=1)
    if not still_v.any():
        return out

    def rest(nodes_i: Array) -> Array:  # arm j's node while arm i reached these
        found: Array = np.searchsorted(chain_j.seq_time, chain_i.seq_time[nodes_i] + 1e-9,
                                       side="right") - 1
        return found

    at = rest(u_nodes)
    still_rest = (rest(np.maximum(u_nodes - 1, 0)) == at) & (at >= 0) & (
        rest(np.minimum(u_nodes + 1, len(chain_i) - 1)) == at)
    for r in np.unique(at[still_rest]):
        held = chain_j.load[r].held
        same = still_v & np.all(q_j[v_nodes] == q_j[r], axis=1) & np.array(
            [chain_j.load[v].held is held for v in v_nodes])
        out[np.ix_(still_rest & (at == r), same)] = True
    return out


def collision_edges(world: SchedulerWorld, nodes: PlanNodes, task_edges: list[Edge],
                    margin: float, boxes: NodeBoxes, stats: PairStats,
                    workers: int = 1) -> list[Edge]:
    """The collision edges, found run by run (:func:`independent_runs`), the largest runs
    first, by ``workers`` processes at once; the edges come out in the segments' order and
    are the same whatever the number of workers."""
    if len(nodes.arms) != 2:
        return []
    ordered = {(i, j): latest_predecessors(len(nodes.arms[j]), list(task_edges), i, j)
               for i, j in ((1, 0), (0, 1))}
    runs = sorted(independent_runs(nodes, ordered), key=lambda run: -run.pairs)
    found = run_side_by_side(
        [partial(_run_edges, world, nodes, boxes, margin, ordered[(1 - run.arm, run.arm)], run)
         for run in runs], workers)
    for _, run_stats in found:
        stats.add(run_stats)
    return [edge for _, edge in sorted((pair for edges, _ in found for pair in edges),
                                       key=lambda pair: pair[0])]


@dataclass(frozen=True)
class SegmentRun:
    """Consecutive segments of one arm whose collision edges can be found on their own."""

    arm: int
    segments: tuple[int, ...]
    pairs: int  # node pairs not ordered by the task edges: a measure of the work


def independent_runs(nodes: PlanNodes, ordered: dict[tuple[int, int], Array]
                     ) -> list[SegmentRun]:
    """Each arm's segments cut where the edges found so far cannot matter any more.

    An edge found for a segment of arm ``j`` has its source at most at the segment's
    ``upper`` node of the other arm ``i``. Where the task edges alone (``ordered``: the
    latest node of ``i`` before each node of ``j``) already order a segment's first node
    after every such source of the earlier segments, they order every later node so too:
    from there on the search sees the same ordering whatever was found before."""
    runs = []
    for j in (0, 1):
        i = 1 - j
        tasks = ordered[(i, j)]
        reach, pairs = -1, 0
        current: list[int] = []
        for index, segment in enumerate(nodes.segments):
            first, last = int(nodes.seg_first[index]), int(nodes.seg_last[index])
            if segment.arm != j:
                continue
            if last >= first and current and tasks[first] >= reach:
                runs.append(SegmentRun(j, tuple(current), pairs))
                current, pairs = [], 0
            upper = rest_node(nodes, i, float(nodes.seq_start[index]))
            reach = max(reach, upper)
            current.append(index)
            if last >= first:
                pairs += max(0, upper - int(tasks[first]) - 1) * (last - first + 1)
        if current:
            runs.append(SegmentRun(j, tuple(current), pairs))
    return runs


def _run_edges(world: SchedulerWorld, nodes: PlanNodes, boxes: NodeBoxes, margin: float,
               ordered: Array, run: SegmentRun) -> tuple[list[tuple[int, Edge]], PairStats]:
    """The collision edges into a run's segments, each with its segment's index."""
    j = run.arm
    i = 1 - j
    stats = PairStats()
    before = ordered.copy()
    found: list[tuple[int, Edge]] = []
    for index in run.segments:
        first, last = int(nodes.seg_first[index]), int(nodes.seg_last[index])
        if last < first:
            continue
        lower = int(before[first]) + 1
        upper = rest_node(nodes, i, float(nodes.seq_start[index]))  # exclusive
        if upper <= lower:
            continue
        new = _segment_edges(world, nodes, boxes, i, j, lower, upper, first, last, before,
                             margin, stats)
        for edge in new:
            found.append((index, edge))
            before[edge.dst:] = np.maximum(before[edge.dst:], edge.src)
    return found, stats


def _segment_edges(world: SchedulerWorld, nodes: PlanNodes, boxes: NodeBoxes, i: int, j: int,
                   lower: int, upper: int, first: int, last: int, before: Array,
                   margin: float, stats: PairStats) -> list[Edge]:
    box_i = boxes.boxes[i][lower:upper]
    box_j = boxes.boxes[j][first:last + 1]
    union_j = np.concatenate([box_j[..., :3].min(axis=0), box_j[..., 3:].max(axis=0)], axis=-1)
    near_i = _overlap(box_i, union_j[None], margin)
    if not near_i.any():
        return []
    u_idx = np.flatnonzero(near_i) + lower
    near_j = _overlap(box_j, np.concatenate([boxes.boxes[i][u_idx][..., :3].min(axis=0),
                                             boxes.boxes[i][u_idx][..., 3:].max(axis=0)],
                                            axis=-1)[None], margin)
    v_idx = np.flatnonzero(near_j)
    if v_idx.size == 0:
        return []
    near = _arms_near(boxes.boxes[i][u_idx], box_j[v_idx], margin)  # (U, V)
    near &= ~seen_side_by_side(nodes, i, j, u_idx, v_idx + first)
    stats.candidate_pairs += int(near.sum())
    if not near.any():
        return []
    # For each v only the latest colliding u matters, and only if it beats the edges so far:
    # every v's candidates are searched from the latest down, in waves of growing size.
    v_nodes_all = v_idx + first
    columns = _Candidates([np.asarray(u_idx[np.flatnonzero(near[:, c])][::-1])
                           for c in range(len(v_idx))],
                          boxes.boxes[i], boxes.boxes[j], v_nodes_all, margin)
    latest = np.full(len(v_idx), -1, dtype=int)
    done = np.zeros(len(v_idx), dtype=bool)
    position = np.zeros(len(v_idx), dtype=int)
    for width in WAVES:
        floor = _floors(latest, done, before[v_nodes_all])
        open_columns = np.flatnonzero(~done)
        columns.refine({int(c): int(position[c]) + width for c in open_columns}, floor)
        batch_u, batch_c = [], []
        for c in open_columns:
            candidates = columns.fine[c][position[c]:position[c] + width]
            candidates = candidates[candidates >= floor[c]]
            if candidates.size == 0:
                done[c] = True
                continue
            batch_u.append(candidates)
            batch_c.append(np.full(candidates.size, c))
        if not batch_u:
            break
        us, cs = np.concatenate(batch_u), np.concatenate(batch_c)
        hit = _exact(world, nodes, i, j, us, v_nodes_all[cs], margin, stats)
        for c in np.unique(cs):
            rows = np.flatnonzero(cs == c)
            collided = rows[hit[rows]]
            if collided.size:
                latest[c] = int(us[collided].max())
                done[c] = True
            else:
                position[c] += width
                if position[c] >= len(columns.fine[c]) and columns.exhausted(c):
                    done[c] = True
    edges: list[Edge] = []
    running = -1
    for column in range(len(v_idx)):
        if latest[column] < 0:
            continue
        source, v = int(latest[column]) + 1, int(v_nodes_all[column])
        if source > max(running, int(before[v])):
            edges.append(Edge(i, source, j, v, "collision"))
            running = source
    return edges


class _Candidates:
    """Each v's candidate u's, latest first: pairs whose whole-arm boxes come near, refined
    to pairs whose bodies do (``fine``) only as far down as the search asks. Many v's are
    decided by one of their first few candidates, so their other body comparisons are never
    made (on the fish a quarter of them); the search sees the same body-near candidates in
    the same order either way."""

    FIRST = 16  # whole-arm candidates refined at a time, at least

    def __init__(self, coarse: list[Array], box_u: Array, box_v: Array, v_nodes: Array,
                 margin: float):
        self.coarse, self.box_u, self.box_v = coarse, box_u, box_v
        self.v_nodes, self.margin = v_nodes, margin
        self.fine = [np.zeros(0, dtype=int) for _ in coarse]
        self.refined = np.zeros(len(coarse), dtype=int)  # coarse candidates looked at

    def exhausted(self, c: int) -> bool:
        return bool(self.refined[c] >= len(self.coarse[c]))

    def refine(self, wanted: dict[int, int], floor: Array) -> None:
        """Refine until column ``c`` has ``wanted[c]`` body-near candidates, or no more
        at or above its ``floor`` (lower ones can no longer matter)."""
        chunk = dict.fromkeys(wanted, self.FIRST)
        while True:
            us, cs = [], []
            for c, count in wanted.items():
                if len(self.fine[c]) >= count or self.exhausted(c):
                    continue
                start = int(self.refined[c])
                part = self.coarse[c][start:start + max(chunk[c], 2 * (count - len(self.fine[c])))]
                self.refined[c] = start + len(part)
                part = part[part >= floor[c]]
                if part.size < self.refined[c] - start:  # the rest lies below the floor
                    self.refined[c] = len(self.coarse[c])
                chunk[c] *= 2
                us.append(part)
                cs.append(np.full(part.size, c))
            if not us:
                return
            u, c_of = np.concatenate(us), np.concatenate(cs)
            close = _bodies_near(self.box_u, self.box_v, u, self.v_nodes[c_of], self.margin)
            for c in np.unique(c_of):
                rows = c_of == c
                self.fine[c] = np.concatenate([self.fine[c], u[rows & close]])


def _floors(latest: Array, done: Array, before: Array) -> Array:
    """Lowest candidate that can still matter for each v: the sources of the edges already
    found for earlier v's, and the edges that already order v."""
    sources = np.where(done & (latest >= 0), latest + 1, -1)
    running = np.maximum.accumulate(np.concatenate([[-1], sources[:-1]]))
    result: Array = np.maximum(running, before)
    return result


def _exact(world: SchedulerWorld, nodes: PlanNodes, i: int, j: int, u_nodes: Array,
           v_nodes: Array, margin: float, stats: PairStats) -> Array:
    """Which pairs collide (fail the world's arm-to-arm test), scene by scene."""
    chain_i, chain_j = nodes.arms[i], nodes.arms[j]
    colliding = np.zeros(len(u_nodes), dtype=bool)
    groups: dict[tuple[object, object], list[int]] = {}
    for k, (u, v) in enumerate(zip(u_nodes, v_nodes, strict=True)):
        groups.setdefault((chain_i.load[u].key(), chain_j.load[v].key()), []).append(k)
    for key, members in groups.items():
        first = members[0]
        _set_loads(world, nodes, {i: chain_i.load[u_nodes[first]],
                                  j: chain_j.load[v_nodes[first]]})
        qa = chain_i.q[u_nodes[members]] if i == 0 else chain_j.q[v_nodes[members]]
        qb = chain_j.q[v_nodes[members]] if i == 0 else chain_i.q[u_nodes[members]]
        ok = world.valid_pairs(qa, qb, margin)
        colliding[members] = ~ok
        stats.exact_pairs += len(members)
        stats.scenes[key] = stats.scenes.get(key, 0) + 1
    return colliding
