"""p2p check-config F: validate a config and every plugin's params without running."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from p2p_core.config import load_config
from p2p_core.robotics.run_workcell import load_run_workcell, needs_workcell
from p2p_flows.cli.common import config_sources_of
from p2p_flows.cli.output import emit
from p2p_flows.stages import check_plugin_choices


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser("check-config", help="validate a config file without running")
    parser.add_argument("file", type=Path)
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE")
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    config = load_config(args.file, environ=os.environ, overrides=args.overrides)
    stages = check_plugin_choices(config, config.stage_choices(),
                                  sources=config_sources_of(args, args.file))
    if needs_workcell(config):
        load_run_workcell(config)  # the run's cell file too (docs/workcell.md)
    emit(
        {"valid": True, "file": str(args.file), "stages": stages,
         "fingerprint": config.fingerprint()},
        as_json=args.json,
        human=f"{args.file}: valid ("
        + (", ".join(f"{k}={v}" for k, v in stages.items()) or "no stages") + ")",
    )
    return 0
