"""p2p train CONFIG.yaml: build the data folder and fine-tune a generator (resumable).

Exit 0 when training finished; 2 on a bad config or data path. Running it again on the same
output folder resumes from the latest checkpoint (``--fresh`` starts over).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from p2p_core.learning.config import load_train_config, resolve
from p2p_flows.cli.out_paths import check_output_dir
from p2p_flows.cli.output import emit
from p2p_flows.environment import prefect_defaults


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser("train", help="fine-tune a generator on text-brick data")
    parser.add_argument("config", type=Path, help="training config (YAML)")
    parser.add_argument("--out", type=Path, default=None,
                        help="output folder (default: the config's out_dir)")
    parser.add_argument("--fresh", action="store_true",
                        help="ignore the folder's checkpoints and start over")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE", help="override a config value (repeatable), "
                        "e.g. --set trainer.params.max_steps=10")
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    config = load_train_config(args.config, environ=os.environ, overrides=args.overrides)
    out = args.out or resolve(config.out_dir, config.base_dir)
    check_output_dir(out, "--out" if args.out else "out_dir")
    prefect_defaults(results_dir=out / ".p2p-cache")
    from p2p_flows.temporary_server import start_temporary_server
    from p2p_flows.train_flow import p2p_train

    start_temporary_server()  # one that dies with this process, even by SIGKILL

    summary = p2p_train(config=config.model_dump(mode="json"), out_dir=str(out),
                        resume=not args.fresh)
    data = summary["dataset"]
    rejects = ", ".join(f"{k} {v}" for k, v in data["rejected"].items()) or "none"
    lines = [
        f"data: {data['rows_read']} rows, {data['admitted']} admitted "
        f"(examples: train {data['examples']['train']}, validation "
        f"{data['examples']['validation']}, test {data['examples']['test']}); "
        f"rejected: {rejects}",
        f"trained {summary['steps']} steps ({summary['epochs']:.2f} epochs) on "
        f"{summary['device']}" + (f", resumed from step {summary['resumed_from_step']}"
                                  if summary["resumed_from_step"] is not None else ""),
        f"validation loss: {_loss(summary['validation_loss_initial'])} -> "
        f"{_loss(summary['validation_loss_final'])}",
        f"model: {summary['model_dir']}",
        f"use it: p2p run \"a chair\" --config {summary['generator_config']}",
    ]
    emit(summary, as_json=args.json, human="\n".join(lines))
    return 0


def _loss(value: float | None) -> str:
    return "n/a" if value is None else f"{value:.4f}"
