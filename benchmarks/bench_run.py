"""`p2p run "a small table"` end to end, and Prefect's own overhead measured separately.

Run: .venv/bin/python benchmarks/bench_run.py [--repeats N] [--prompt TEXT]
Repeat k runs seed k (the first is the default run), once as a fresh `p2p run` and once in
process; each line says whether a robot can build what it chose, after how many candidates.
Target: the whole run on the default config in <= 60 s on a 2-core machine.

Columns (medians over the repeats, same machine, same run):
- cli wall: a fresh `p2p run` process, including Python start-up and Prefect's temporary
  server start (what a user waits for);
- flow wall: the same flow called in-process against an already running server;
- stage work: the sum of the stage times the run itself recorded (the baseline: the work
  without any orchestration);
- Prefect overhead = flow wall - stage work; start-up = cli wall - flow wall.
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
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SEED = 0  # the default run's seed; repeat k runs seed SEED + k


def cli_run(prompt: str, out: Path, seed: int) -> tuple[float, dict]:
    start = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-P", "-m", "p2p_flows.cli.main", "run", prompt, "--out", str(out),
         "--set", f"run.seed={seed}", "--json"], capture_output=True, text=True, cwd=REPO,
        # its own result cache, so no repeat finds the stage results of an earlier one
        env={**os.environ, "PREFECT_API_URL": "",
             "PREFECT_RESULTS_LOCAL_STORAGE_PATH": str(out / ".p2p-cache")},
    )
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        raise SystemExit(f"p2p run failed: {proc.stderr[-2000:]}")
    return wall, json.loads(proc.stdout)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--prompt", default="a small table")
    args = parser.parse_args()
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["PREFECT_HOME"] = str(Path(tmp) / "home")
        from p2p_flows.environment import prefect_defaults

        prefect_defaults(results_dir=Path(tmp) / "cache-inproc")
        os.environ["PREFECT_RESULTS_PERSIST_BY_DEFAULT"] = "false"
        cli, flow, work, outcomes = [], [], [], []
        for k in range(args.repeats):
            # repeat k has seed SEED + k here and in process below: the same candidates, so
            # the two walls compare; each has its own cache, so none finds an earlier result
            wall, data = cli_run(args.prompt, Path(tmp) / f"cli{k}", SEED + k)
            cli.append(wall)
            outcomes.append((SEED + k, wall, data["buildable"], data["simulated"],
                             len(data["fallbacks"]) + bool(data["buildable"])))
        from prefect.testing.utilities import prefect_test_harness

        from p2p_core.config import load_config
        from p2p_flows.prompt_flow import prompt_to_product

        config = load_config(REPO / "configs" / "default.yaml").model_dump(mode="json")
        with prefect_test_harness(server_startup_timeout=120):
            for k in range(args.repeats):
                config["run"]["seed"] = SEED + k
                start = time.perf_counter()
                summary = prompt_to_product(prompt=args.prompt, config=config,
                                            run_dir=str(Path(tmp) / f"flow{k}"))
                flow.append(time.perf_counter() - start)
                work.append(sum(v for s, v in summary["times_s"].items() if s != "total"))
    med = statistics.median
    print(f"prompt: {args.prompt!r}, default config, {args.repeats} repeats")
    print(f"{'seed':>4}{'cli wall s':>12}{'buildable':>11}{'twin':>7}{'tried':>7}")
    for seed, wall, buildable, simulated, tried in outcomes:
        print(f"{seed:>4}{wall:>12.2f}{buildable!s:>11}{simulated!s:>7}{tried:>7}")
    print("medians:")
    print(f"{'measure':<34}{'seconds':>10}")
    rows = [
        ("cli wall (p2p run, fresh process)", med(cli)),
        ("flow wall (in-process, warm server)", med(flow)),
        ("stage work (baseline, no Prefect)", med(work)),
        ("Prefect overhead per run", med(flow) - med(work)),
        ("start-up (Python + temporary server)", med(cli) - med(flow)),
    ]
    for name, value in rows:
        print(f"{name:<34}{value:>10.2f}")
    print("target: p2p run end to end <= 60 s")


if __name__ == "__main__":
    main()
