"""Buildability: how many prompts end in a product the twin builds, and how many outside
designs can be planned, with the buildability loop (generator check, repair) and without it.

Run: .venv/bin/python benchmarks/bench_buildable.py [--seeds 2] [--prompts N] [--every K]
     [--start I] [--designs N] [--skip-prompts] [--skip-designs] [--baseline-checkout DIR]

The baseline, in the same run, is the same code with the loop off: the generator does not
check build orders (``generator.params.buildable=false``) and there is no repairer
(``repairer=null``); that is what the project did before. With ``--baseline-checkout DIR``
the prompts' baseline is instead the default config of another checkout (its own
``.venv``), e.g. the previous release made with ``git worktree add``: how the code changed,
not what the loop does. Each prompt runs as a fresh
``p2p run --json`` process with its own cache; each design goes through the whole chain
(stability, sequence, [repair], allocation, motion, TPG, twin) in process.

Targets (2-core machine): >= 95 % of prompts buildable, median wall per prompt <= 60 s;
>= 90 % of the stable shared structures planned (as given or repaired) with a median share
of changed bricks <= 10 %.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
STRUCTURES = Path(os.environ.get("P2P_STRUCTURES", REPO.parent / "shared" / "data" /
                                 "structures"))
CATEGORY_PROMPTS = (
    "a wicker basket", "a double bed", "a park bench", "a birdhouse", "a tall bookshelf",
    "a wine bottle", "a salad bowl", "a school bus", "a camera", "a red sports car",
    "an armchair", "an acoustic guitar", "a cookie jar", "a coffee mug", "an upright piano",
    "a flower pot", "a sofa", "a small table", "a tower", "a steam train", "a vessel",
)
OPEN_PROMPTS = (
    "a lighthouse by the sea", "a blue rocket ship", "a castle gate", "a garden stool",
    "a desk with drawers", "a green dragon", "a little house with a chimney",
    "a yellow submarine", "a red chair and a small table", "a windmill",
)
BASELINE = ("generator.params.buildable=false", "repairer=null")


@dataclass(frozen=True)
class Code:
    """What a prompt runs on: a checkout, its interpreter, and config overrides."""

    repo: Path = REPO
    python: str = sys.executable
    overrides: tuple[str, ...] = ()


def run_prompt(prompt: str, seed: int, out: Path, code: Code) -> dict:
    sets = [arg for item in (f"run.seed={seed}", *code.overrides) for arg in ("--set", item)]
    start = time.perf_counter()
    proc = subprocess.run(
        [code.python, "-P", "-m", "p2p_flows.cli.main", "run", prompt, "--out", str(out),
         "--json", *sets], capture_output=True, text=True, cwd=code.repo,
        env={**os.environ, "PREFECT_API_URL": "",
             "PREFECT_RESULTS_LOCAL_STORAGE_PATH": str(out / ".p2p-cache")})
    wall = time.perf_counter() - start
    try:
        data = json.loads(proc.stdout)
    except json.JSONDecodeError:
        data = {"buildable": False, "simulated": False, "fallbacks": [],
                "error": proc.stderr.strip().splitlines()[-1:] or ["no output"]}
    built = bool(data.get("buildable")) and bool(data.get("simulated"))
    tried = len(data.get("fallbacks") or []) + (1 if data.get("buildable") else 0)
    return {"wall": wall, "built": built, "tried": tried,
            "first": len(data.get("fallbacks") or []) == 0 and built,
            "why": "" if built else _why(data)}


def _why(data: dict) -> str:
    fallbacks = data.get("fallbacks") or []
    if fallbacks:
        last = fallbacks[-1]
        return f"{last.get('stage')}: {str(last.get('reason'))[:70]}"
    return str(data.get("error") or "twin failed")[:80]


def prompt_table(prompts: list[str], seeds: int, tmp: Path, baseline: Code) -> None:
    what = (" ".join(baseline.overrides) if baseline.repo == REPO
            else f"the default config of {baseline.repo}")
    print(f"\n## prompts ({len(prompts)} x {seeds} seeds), default config; base: {what}")
    print(f"{'prompt':<34}{'seed':>5}{'base':>6}{'new':>5}{'tried':>6}{'new s':>8}"
          f"{'base s':>8}  why not (new)")
    rows = {"base": [], "new": []}
    for prompt in prompts:
        for seed in range(seeds):
            tag = f"{len(rows['new'])}"
            base = run_prompt(prompt, seed, tmp / f"b{tag}", baseline)
            new = run_prompt(prompt, seed, tmp / f"n{tag}", Code())
            rows["base"].append(base)
            rows["new"].append(new)
            print(f"{prompt[:33]:<34}{seed:>5}{_yes(base['built']):>6}{_yes(new['built']):>5}"
                  f"{new['tried']:>6}{new['wall']:>8.1f}{base['wall']:>8.1f}  {new['why']}",
                  flush=True)
    for name, results in rows.items():
        share = sum(r["built"] for r in results) / len(results)
        first = sum(r["first"] for r in results) / len(results)
        wall = statistics.median(r["wall"] for r in results)
        print(f"{name}: built {share:.0%}, built by the first candidate tried {first:.0%}, "
              f"median wall {wall:.1f} s")


def _yes(flag: bool) -> str:
    return "yes" if flag else "no"


def design_table(limit: int | None, tmp: Path) -> None:
    from p2p_core.config import load_config
    from p2p_core.errors import P2PError
    from p2p_core.formats import load_design
    from p2p_flows.design_flow import run_design
    from p2p_flows.environment import prefect_defaults
    from p2p_plugins.stability_lp import PiqpStability

    prefect_defaults(results_dir=tmp / "cache")
    os.environ["PREFECT_RESULTS_PERSIST_BY_DEFAULT"] = "false"
    checker = PiqpStability()
    paths, invalid = [], []
    for path in sorted(STRUCTURES.glob("*.json")):
        try:
            design = load_design(path).design
        except P2PError:  # an invalid structure (overlapping bricks) is no design to plan
            invalid.append(path.stem)
            continue
        if checker.check(design).stable:
            paths.append(path)
    paths = paths[:limit]
    print(f"\n## designs: the {len(paths)} stable structures of {STRUCTURES}"
          + (f" (invalid, left out: {', '.join(invalid)})" if invalid else ""))
    print(f"{'design':<36}{'base':>6}{'new':>5}{'repaired':>10}{'changed':>9}{'new s':>8}"
          "  why not (new)")
    configs = {"base": load_config(None, overrides=["repairer=null"]), "new": load_config(None)}
    planned = {"base": 0, "new": 0}
    shares = []
    for k, path in enumerate(paths):
        outcome = {}
        for name, config in configs.items():
            if name == "new" and _planned(outcome["base"][0]):
                outcome[name] = outcome["base"]  # planned as given: repair is never called
            else:
                start = time.perf_counter()
                outcome[name] = (run_design(config, path, tmp / f"{name}{k}"),
                                 time.perf_counter() - start)
            planned[name] += _planned(outcome[name][0])
        new, wall = outcome["new"]
        share = _share(tmp / f"new{k}")
        if new.buildable and new.simulated:
            shares.append(share)
        print(f"{path.stem[:35]:<36}{_yes(outcome['base'][0].buildable):>6}"
              f"{_yes(bool(new.buildable and new.simulated)):>5}{_yes(bool(new.repaired)):>10}"
              f"{share:>9.1%}{wall:>8.1f}  {(new.error or '')[:70]}", flush=True)
    n = max(len(paths), 1)
    print(f"base: planned {planned['base'] / n:.0%}; new: planned {planned['new'] / n:.0%}, "
          f"median share of bricks changed {statistics.median(shares or [0.0]):.1%}")


def _planned(summary) -> bool:
    return bool(summary.buildable and summary.simulated)


def _share(run_dir: Path) -> float:
    report = run_dir / "repair.json"
    if not report.exists():
        return 0.0
    return float(json.loads(report.read_text())["share_changed"])


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--prompts", type=int, default=None, help="the first N prompts only")
    parser.add_argument("--every", type=int, default=1, metavar="K",
                        help="every K-th prompt only (a spread over categories and open-world)")
    parser.add_argument("--start", type=int, default=0, metavar="I",
                        help="with --every: begin at prompt I (0-based), for another spread")
    parser.add_argument("--designs", type=int, default=None, help="the first N designs only")
    parser.add_argument("--skip-prompts", action="store_true")
    parser.add_argument("--skip-designs", action="store_true")
    parser.add_argument("--baseline-checkout", type=Path, default=None, metavar="DIR",
                        help="prompts' baseline: another checkout's default config (its .venv)")
    args = parser.parse_args()
    baseline = Code(overrides=BASELINE) if args.baseline_checkout is None else Code(
        repo=args.baseline_checkout.resolve(),
        python=str(args.baseline_checkout.resolve() / ".venv" / "bin" / "python"))
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ.setdefault("PREFECT_LOGGING_LEVEL", "WARNING")  # the table, not task logs
    prompts = [*CATEGORY_PROMPTS, *OPEN_PROMPTS][args.start::args.every][:args.prompts]
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["PREFECT_HOME"] = str(Path(tmp) / "home")
        if not args.skip_designs:
            design_table(args.designs, Path(tmp))
        if not args.skip_prompts:
            prompt_table(prompts, args.seeds, Path(tmp), baseline)


if __name__ == "__main__":
    main()
