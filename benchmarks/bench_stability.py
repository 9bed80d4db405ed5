"""Stability analysis speed against brick count, and the batch API (medians, one thread).

Run: .venv/bin/python benchmarks/bench_stability.py [--repeats N] [--no-large]

Columns, per shared structure (10, 30, 60, 100, 137, 258 bricks):
- ``piqp`` / ``highs``: the plugins' whole ``check`` (vectorised model build + solve + report);
- ``baseline``: the same LP built one variable at a time by plain Python loops
  (``p2p_core.physics.reference``, the way the published code builds it), then solved by
  piqp — so ``baseline - piqp`` is what the vectorised assembly saves;
- ``build`` / ``loop build``: model assembly alone, vectorised and per-variable.

With ``--backends``, a table of the ``lp`` plugin's backends instead (qpsolvers), against the
``piqp`` plugin in the same run: piqp on its own native path (the ``lp`` default), piqp and
HiGHS through qpsolvers' generic ``solve_problem``, and the ``highs`` plugin (scipy).

Then the batch API (every one-brick removal of a 36-brick design) against one fresh ``check``
per removal, and a 2,000-brick design. Targets (issue 3): <= 15 ms at 30 bricks, <= 100 ms at
137, <= 250 ms at 258, all removals of 36 bricks <= 0.3 s. The machine is shared, so every
cell shows ``wall / cpu`` medians in ms: wall-clock time, and this process's CPU time (the
work is single-threaded, so on an idle machine the two agree; under load the CPU time is
what an idle machine would show). The load average is printed too.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

from p2p_core.artifacts.stability import StabilityVariant
from p2p_core.bricks import Brick, BrickDesign
from p2p_core.formats import load_design
from p2p_core.physics import StabilityAnalysis
from p2p_core.physics.reference import reference_lp
from p2p_plugins.stability_lp import (
    HighsStability,
    PiqpStability,
    QpsolversParams,
    QpsolversStability,
)

STRUCTURES = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "structures"
SIZES = [  # (target bricks, shared structure)
    (10, "nelegolizer_school"),
    (30, "bijs_pyramid4"),
    (60, "nelegolizer_cylinder8-7_unstable"),
    (100, "brickgpt_mesh2brick_car"),
    (137, "brickgpt_fewshot_table"),
    (258, "apexmr_big_chair"),
]
TARGETS_MS = {30: 15, 137: 100, 258: 250}


def medians(fn: Callable[[], object], repeats: int) -> tuple[float, float]:
    """(wall, cpu) medians in ms."""
    fn()  # warm caches and imports
    wall, cpu = [], []
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return statistics.median(wall) * 1e3, statistics.median(cpu) * 1e3


def cell(times: tuple[float, float], digits: int = 1) -> str:
    return f"{times[0]:.{digits}f} / {times[1]:.{digits}f}"


def block(n_bricks: int) -> BrickDesign:
    """A solid running-bond block of 2x4 bricks, 100 a layer, layers turned 90 degrees."""
    bricks = []
    for k in range(n_bricks):
        layer, slot = divmod(k, 100)
        if layer % 2 == 0:
            bricks.append(Brick(h=4, w=2, x=4 * (slot % 10), y=2 * (slot // 10), z=layer))
        else:
            bricks.append(Brick(h=2, w=4, x=2 * (slot % 20), y=4 * (slot // 20), z=layer))
    return BrickDesign(bricks=tuple(bricks))


def baseline(design: BrickDesign, piqp: PiqpStability) -> None:
    piqp.solve(reference_lp(design))


def build_only(design: BrickDesign) -> None:
    analysis = StabilityAnalysis(design, [StabilityVariant()])
    analysis.prepare(StabilityVariant())


def size_table(repeats: int) -> list[str]:
    piqp, highs = PiqpStability(), HighsStability()
    rows = ["| bricks | structure | variables | piqp | highs | baseline | build | "
            "loop build | target |", "|---|---|---|---|---|---|---|---|---|"]
    for target, name in SIZES:
        design = load_design(STRUCTURES / f"{name}.json").design
        report = piqp.check(design)
        reps = max(3, repeats // (1 + len(design) // 60))
        cells = [
            medians(lambda d=design: piqp.check(d), reps),
            medians(lambda d=design: highs.check(d), max(3, reps // 2)),
            medians(lambda d=design: baseline(d, piqp), max(3, reps // 2)),
            medians(lambda d=design: build_only(d), reps),
            medians(lambda d=design: reference_lp(d), max(3, reps // 2)),
        ]
        goal = TARGETS_MS.get(target)
        rows.append(f"| {len(design)} | {name} | {report.n_variables} | "
                    + " | ".join(cell(c) for c in cells) + f" | {goal or '-'} |")
        print(rows[-1], flush=True)
    return rows


def backend_table(repeats: int) -> list[str]:
    checkers = {
        "piqp plugin": PiqpStability(),
        "lp: piqp (direct)": QpsolversStability(),
        "lp: piqp via qpsolvers": QpsolversStability(QpsolversParams(piqp_direct=False)),
        "lp: highs via qpsolvers": QpsolversStability(QpsolversParams(solver="highs")),
        "highs plugin (scipy)": HighsStability(),
    }
    rows = ["| bricks | structure | " + " | ".join(checkers) + " |",
            "|---|---|" + "---|" * len(checkers)]
    for _, name in SIZES:
        design = load_design(STRUCTURES / f"{name}.json").design
        reps = max(3, repeats // (1 + len(design) // 60))
        cells = [medians(lambda d=design, c=c: c.check(d), reps) for c in checkers.values()]
        rows.append(f"| {len(design)} | {name} | " + " | ".join(cell(c) for c in cells) + " |")
        print(rows[-1], flush=True)
    return rows


def batch_table(repeats: int) -> list[str]:
    piqp, highs = PiqpStability(), HighsStability()
    lp_highs = QpsolversStability(QpsolversParams(solver="highs"))
    design = load_design(STRUCTURES / "apexmr_vessel.json").design
    n = len(design)
    variants = [StabilityVariant(bricks=tuple(i for i in range(n) if i != k)) for k in range(n)]

    def one_by_one(checker: PiqpStability | HighsStability) -> None:
        for v in variants:
            assert v.bricks is not None
            checker.check(design.with_bricks([design.bricks[i] for i in v.bricks]))

    skipped = sum(r.status == "skipped" for r in piqp.check_many(design, variants))
    rows = [f"all {n} one-brick removals of apexmr_vessel ({skipped} answered by the graph "
            "alone, target 300 ms):", "| method | wall / cpu ms |", "|---|---|"]
    for label, fn in [
        ("piqp check_many (one model build)", lambda: piqp.check_many(design, variants)),
        ("piqp check per removal (rebuild each)", lambda: one_by_one(piqp)),
        ("highs check_many", lambda: highs.check_many(design, variants)),
        ("lp: highs via qpsolvers check_many", lambda: lp_highs.check_many(design, variants)),
    ]:
        rows.append(f"| {label} | {cell(medians(fn, max(3, repeats // 3)), 0)} |")
        print(rows[-1], flush=True)
    return rows


def large_row() -> list[str]:
    design = block(2000)
    start, start_cpu = time.perf_counter(), time.process_time()
    report = PiqpStability().check(design)
    wall, cpu = time.perf_counter() - start, time.process_time() - start_cpu
    return [f"2,000-brick block (piqp, one run): {wall:.1f} s wall / {cpu:.1f} s cpu, "
            f"{report.n_variables} variables, status {report.status}, stable {report.stable}"]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--no-large", action="store_true", help="skip the 2,000-brick design")
    parser.add_argument("--backends", action="store_true",
                        help="the lp plugin's qpsolvers backends against the piqp plugin")
    args = parser.parse_args(argv)
    load_before = os.getloadavg()[0]
    print(f"load average before: {load_before:.2f} (2 cores; > 1 means shared)", flush=True)
    first = backend_table if args.backends else size_table
    lines = [*first(args.repeats), "", *batch_table(args.repeats)]
    if not args.no_large:
        lines += ["", *large_row()]
    lines.append(f"load average after: {os.getloadavg()[0]:.2f}")
    print("\n" + "\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
