"""p2p serve [--host H] [--port P]: the web interface, on 127.0.0.1 unless told otherwise."""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

from pydantic import ValidationError

from p2p_core.errors import InputError
from p2p_core.pydantic_errors import describe
from p2p_flows.cli.arguments import int_in
from p2p_flows.environment import prefect_defaults
from p2p_flows.web.settings import LOOPBACK_HOSTS

# An upload is a design file, and no design file over 16 MiB is read.
MAX_UPLOAD_BYTES = 16 * 1024 * 1024


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser("serve", help="the web interface (FastAPI)")
    parser.add_argument("--host", default="127.0.0.1",
                        help="address to bind (default 127.0.0.1: this machine only)")
    parser.add_argument("--port", type=int, default=8000, help="port, 1..65535 (default 8000)")
    parser.add_argument("--runs", type=Path, default=Path("runs"),
                        help="folder of run folders (default runs/)")
    parser.add_argument("--configs", type=Path, default=Path("configs"),
                        help="folder of config presets, *.yaml (default configs/)")
    parser.add_argument("--max-runs", type=int_in(1, 64), default=2,
                        help="runs at once, 1..64; more are answered 'busy' (default 2)")
    parser.add_argument("--max-prompt", type=int_in(1, 100_000), default=500,
                        help="longest prompt, 1..100000 chars (default 500)")
    parser.add_argument("--max-upload", type=int_in(1_000, MAX_UPLOAD_BYTES), default=1_000_000,
                        help="largest uploaded design file, 1000..16 MiB bytes (default 1 MB)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if not 0 < args.port < 65536:
        raise InputError(f"--port {args.port}: choose 1..65535")
    if args.runs.exists() and not args.runs.is_dir():
        raise InputError(f"--runs {args.runs}: exists and is not a folder")
    prefect_defaults(results_dir=args.runs / ".p2p-cache")  # before Prefect is imported
    import uvicorn

    from p2p_flows.web.app import create_app
    from p2p_flows.web.settings import WebSettings

    loopback = args.host in LOOPBACK_HOSTS
    try:
        settings = WebSettings(
            runs_dir=args.runs, configs_dir=args.configs if args.configs.is_dir() else None,
            max_active_runs=args.max_runs, max_prompt_chars=args.max_prompt,
            max_upload_bytes=args.max_upload,
            allowed_hosts=LOOPBACK_HOSTS if loopback else ("*",),
        )
    except ValidationError as exc:  # the argument types hold the same bounds; a backstop
        raise InputError(describe(exc, "settings")) from None
    if not loopback:
        print(f"p2p serve: warning: listening on {args.host}: anyone who can reach this "
              "machine can start runs (there is no login)", file=sys.stderr)
    print(f"p2p serve: http://{args.host}:{args.port}/ (runs in {args.runs})", file=sys.stderr)
    # uvicorn shuts down on SIGTERM and then raises the signal again; with this handler that
    # ends in SystemExit, so exit handlers run (Prefect's stops its temporary API server).
    signal.signal(signal.SIGTERM, _exit_on_sigterm)
    uvicorn.run(create_app(settings), host=args.host, port=args.port, log_level="warning")
    return 0


def _exit_on_sigterm(signum: int, frame: object) -> None:
    raise SystemExit(0)
