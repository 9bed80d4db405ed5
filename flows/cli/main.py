"""The ``p2p`` command line. Exit codes: 0 ok, 2 bad input, 1 internal error."""

from __future__ import annotations

import argparse
import importlib
import sys
import traceback
from collections.abc import Sequence

from p2p_core.errors import InputError, P2PError
from p2p_core.pydantic_errors import one_line
from p2p_flows.cli.arguments import OneLineParser
from p2p_flows.cli.output import stdout_for_json_only

COMMANDS = (
    "info",
    "convert",
    "plugins",
    "check_config",
    "schema",
    "stability",
    "sequence",
    "repair",
    "render",
    "generate",
    "allocate",
    "plan",
    "simulate",
    "run",
    "batch",
    "train",
    "eval",
    "instructions",
    "serve",
)


EXAMPLES = """\
examples:
  p2p run "a small table"                       prompt to product: designs, plan, twin
  p2p run "a red chair" --set run.heads=4 --json
  p2p info design.ldr                           bricks, extent, parts list
  p2p convert design.txt design.ldr             between .txt .ldr .mpd .json (.xml out)
  p2p stability design.json --json              does it stand? per-brick scores
  p2p plan design.json --out plans/             sequence, allocation, motions, TPG
  p2p batch job.yaml --out runs/                many prompts or designs
  p2p check-config configs/default.yaml

'p2p COMMAND --help' tells more of each command. Exit codes: 0 ok, 1 a failure or an
internal error, 2 bad input (one line on stderr), 130 / 143 interrupted (Ctrl-C / SIGTERM).
"""


def version() -> str:
    """The installed distribution's version (its metadata, not a constant to keep in step)."""
    from importlib.metadata import PackageNotFoundError
    from importlib.metadata import version as installed

    try:
        return installed("prompt-to-product")
    except PackageNotFoundError:  # run from a checkout that was never installed
        return "unknown (not installed)"


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="p2p", description="Prompt-to-Product: from a sentence to a brick assembly.",
        epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"p2p {version()}")
    parser.add_argument("--verbose", action="store_true", help="show tracebacks on errors")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f"p2p_flows.cli.commands.{name}").register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    verbose = "--verbose" in argv
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse already printed its one line (or --help)
        return int(exc.code or 0)
    try:
        with stdout_for_json_only(bool(getattr(args, "json", False))):
            return int(args.func(args))
    except InputError as exc:
        if verbose:
            traceback.print_exc()
        print(f"p2p {args.command}: error: {one_line(str(exc))}", file=sys.stderr)
        return 2
    except P2PError as exc:
        if verbose:
            traceback.print_exc()
        print(f"p2p {args.command}: error: {one_line(str(exc))}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("p2p: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug: say so in one line, details with --verbose
        if verbose:
            traceback.print_exc()
        print(
            f"p2p {args.command}: internal error: {exc.__class__.__name__}: "
            f"{one_line(str(exc))} "
            "(rerun with --verbose for the traceback)",
            file=sys.stderr,
        )
        return 1


if __name__ == "__main__":
    sys.exit(main())
