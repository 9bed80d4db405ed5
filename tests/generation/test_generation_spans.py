"""Legs under low spans: every cell of a low slab ends within reach of what it rests on."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from p2p_core.generation.spans import support_spans


def _bench(width: int, depth: int, seat: int) -> np.ndarray:
    grid = np.zeros((20, 12, 10), bool)
    for x in (0, width - 1):
        for y in (0, depth - 1):
            grid[x, y, :seat] = True
    grid[:width, :depth, seat:seat + 2] = True
    return grid


def _far(grid: np.ndarray, z: int, reach: int) -> list[tuple[int, int]]:
    rested = [(i, j) for i, j in zip(*np.nonzero(grid[:, :, z] & grid[:, :, z - 1]),
                                     strict=True)]
    return [(i, j) for i, j in zip(*np.nonzero(grid[:, :, z]), strict=True)
            if all(max(abs(i - a), abs(j - b)) > reach for a, b in rested)]


def test_a_long_low_bench_gets_legs_along_its_edges() -> None:
    bench = _bench(16, 4, 3)
    legged, added = support_spans(bench, below_layer=7, reach=2)
    assert added > 0 and (legged & bench).sum() == bench.sum()  # nothing taken away
    assert _far(legged, 3, 2) == []
    new = legged & ~bench
    assert not new[:, :, 3:].any()  # legs only under the seat
    assert set(np.nonzero(new)[1]) <= {0, 1, 2, 3}


def test_a_high_span_is_left_to_the_support_arm() -> None:
    table = _bench(16, 4, 8)
    legged, added = support_spans(table, below_layer=7, reach=2)
    assert added == 0 and (legged == table).all()


@settings(max_examples=40, deadline=None)
@given(st.integers(6, 20), st.integers(2, 10), st.integers(1, 6), st.integers(1, 3))
def test_no_cell_of_a_low_slab_is_out_of_reach(width: int, depth: int, seat: int,
                                               reach: int) -> None:
    bench = _bench(width, depth, seat)
    legged, added = support_spans(bench, below_layer=7, reach=reach)
    assert added == int(legged.sum() - bench.sum())
    assert (legged & bench).sum() == bench.sum()
    if seat < 7:
        assert _far(legged, seat, reach) == []  # a 2x2 leg fits under every part of a slab
