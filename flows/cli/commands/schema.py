"""p2p schema [-o F]: the JSON Schema of the config, for editors (configs/schema.json)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from p2p_core.atomic import write_text_atomic
from p2p_core.config import config_json_schema
from p2p_flows.cli.out_paths import check_output_file


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser("schema", help="print or write the config's JSON Schema")
    parser.add_argument("-o", "--out", type=Path, default=None, help="write to this file")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    text = json.dumps(config_json_schema(), indent=2, sort_keys=True) + "\n"
    if args.out is None:
        sys.stdout.write(text)
    else:
        check_output_file(args.out, "-o")
        write_text_atomic(args.out, text)
    return 0
