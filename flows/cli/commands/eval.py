"""p2p eval CONFIG.yaml: the evaluation table of generators x K heads over a prompt set.

Prints the markdown table (``--json``: the rows and the files); writes ``eval.csv``,
``eval.md``, ``eval.json``, ``eval.png`` and ``outcomes.jsonl`` into the output folder.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from p2p_core.learning.config import load_eval_config, resolve
from p2p_core.runs import new_run_dir
from p2p_flows.cli.out_paths import check_output_dir
from p2p_flows.cli.output import emit
from p2p_flows.environment import prefect_defaults


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser("eval", help="compare generators: valid, stable, buildable, time")
    parser.add_argument("config", type=Path, help="evaluation config (YAML)")
    parser.add_argument("--out", type=Path, default=None,
                        help="exact output folder (default: a new folder in out_dir)")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE", help="override a config value (repeatable), "
                        "e.g. --set heads=[1,4]")
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    config = load_eval_config(args.config, environ=os.environ, overrides=args.overrides)
    config.prompt_list()  # a missing prompt file is a bad config: exit 2 before any work
    out = args.out or new_run_dir(resolve(config.out_dir, config.base_dir), "eval")
    check_output_dir(out, "--out" if args.out else "out_dir")
    out.mkdir(parents=True, exist_ok=True)
    prefect_defaults(results_dir=out.parent / ".p2p-cache")
    from p2p_flows.eval_flow import p2p_eval
    from p2p_flows.temporary_server import start_temporary_server

    start_temporary_server()  # one that dies with this process, even by SIGKILL

    report = p2p_eval(config=config.model_dump(mode="json"), out_dir=str(out))
    markdown = (out / report["files"]["markdown"]).read_text(encoding="utf-8")
    data = {"out_dir": str(out), "rows": report["rows"],
            "not_evaluated": report["not_evaluated"], "files": report["files"],
            "time_s": report["time_s"]}
    emit(data, as_json=args.json, human=markdown + f"\nreport in {out}")
    return 0
