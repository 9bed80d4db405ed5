"""Assembly-sequence search speed on the APEX-MR tasks, against the published figures.

Run: .venv/bin/python benchmarks/bench_sequence.py [--repeats N] [--no-baseline] [--no-large]

For each design: the search with every shortcut (``p2p_core.sequencing``: tool room and
stud chains from bit masks, the column argument, LPs only on the core, cached per
sub-structure, supports tried a few at a time) and, as the baseline measured in the same
run, the same search with the column argument off (every structure and every press goes
to the force model whole). Cells are medians over the repeats: ``wall / cpu`` seconds (this
process's CPU time: the work is single-threaded, so on an idle machine the two agree; the
machine is shared, and under load the CPU time is what an idle one would show), stability
evaluations (LP variants solved) and plugin calls, supported steps and place-up steps, and
the seconds spent after the search checking press options (``opts s``, not in the search
time, which the target measures; evaluations count both). The published times are the
sequence search of the APEX-MR system on a laptop CPU.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import statistics
import time
from pathlib import Path

from p2p_core.artifacts.sequence import AssemblySequence
from p2p_core.formats import load_design
from p2p_core.sequencing import SearchSettings, sequence_design
from p2p_plugins.stability_lp import PiqpStability

STRUCTURES = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "structures"

# name, published sequence-search seconds (APEX-MR), target seconds (issue 6)
CASES = [
    ("apexmr_faucet_pedestal", 1.5, 0.5),
    ("apexmr_fish_high_pedestal", 9.9, 0.5),
    ("apexmr_vessel", 6.5, 0.5),
    ("apexmr_guitar", 3.7, 0.5),
    ("apexmr_cliff", None, None),
    ("apexmr_stairs_rotated", None, None),
    ("apexmr_bridge", None, None),
    ("apexmr_big_chair", None, 30.0),
]


def run_once(name: str, column_argument: bool, budget: float, options: str = "checked"
             ) -> tuple[float, float, AssemblySequence]:
    design = load_design(STRUCTURES / f"{name}.json").design
    checker = PiqpStability()
    settings = SearchSettings(time_budget_s=budget, column_argument=column_argument,
                              press_options=options)  # type: ignore[arg-type]
    wall, cpu = time.perf_counter(), time.process_time()
    sequence = sequence_design(design, checker, seed=0, settings=settings)
    return time.perf_counter() - wall, time.process_time() - cpu, sequence


def measure(name: str, column_argument: bool, repeats: int, budget: float,
            options: str = "checked") -> str:
    runs = [run_once(name, column_argument, budget, options) for _ in range(repeats)]
    # the search alone (the target's measure); press options after it in their own column
    wall = statistics.median(r[0] - r[2].press_options_time_s for r in runs)
    cpu = statistics.median(r[1] - r[2].press_options_time_s for r in runs)
    extra = statistics.median(r[2].press_options_time_s for r in runs)
    seq = runs[0][2]
    if not seq.found:
        return f"{'not found' if not seq.timed_out else 'timeout':>11} {wall:6.2f}/{cpu:5.2f}"
    supported = sum(s.support is not None for s in seq.steps)
    up = sum(s.skill == "place_up" for s in seq.steps)
    return (f"{wall:6.2f}/{cpu:5.2f} {seq.stability_evaluations:5d} {seq.stability_batches:5d}"
            f" {supported:4d} {up:3d} {extra:6.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--no-baseline", action="store_true")
    parser.add_argument("--no-large", action="store_true", help="skip the 258-brick chair")
    parser.add_argument("--press-options", choices=("solid", "checked"), default="checked",
                        help="press options after the search (their time: 'opts s')")
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f}; piqp, one thread; medians of "
          f"{args.repeats}")
    head = f"{'wall/cpu s':>12} {'evals':>5} {'calls':>5} {'sup':>4} {'up':>3} {'opts s':>6}"
    print(f"{'design':28} {'n':>4} {'published':>9} {'target':>6} | {head} | baseline "
          f"(column argument off): {head}")
    for name, published, target in CASES:
        if args.no_large and name == "apexmr_big_chair":
            continue
        design = load_design(STRUCTURES / f"{name}.json").design
        ours = measure(name, True, args.repeats, 120.0, args.press_options)
        if args.no_baseline or name == "apexmr_big_chair":
            base = "(skipped: minutes)" if name == "apexmr_big_chair" else "-"
        else:
            base = measure(name, False, 1, 120.0)
        pub = f"{published:.1f}" if published else "-"
        tgt = f"{target:.1f}" if target else "-"
        print(f"{name:28} {len(design.bricks):4d} {pub:>9} {tgt:>6} | {ours} | {base}",
              flush=True)


if __name__ == "__main__":
    main()
