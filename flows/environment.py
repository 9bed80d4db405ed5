"""Environment defaults that make Prefect work offline, set before Prefect is imported.

Each is a default only: a value the user already set wins.
"""

from __future__ import annotations

import os
from collections.abc import MutableMapping
from pathlib import Path


def user_data_dir() -> Path:
    base = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
    return Path(base) / "p2p"


def prefect_defaults(
    results_dir: Path | None = None, environ: MutableMapping[str, str] | None = None
) -> None:
    env = os.environ if environ is None else environ
    data = user_data_dir()
    env.setdefault("PREFECT_HOME", str(data / "prefect"))
    env.setdefault("PREFECT_SERVER_ANALYTICS_ENABLED", "false")
    # the variable Prefect's client reads for its telemetry (and its first-run notice)
    env.setdefault("DO_NOT_TRACK", "1")
    env.setdefault("PREFECT_SERVER_EPHEMERAL_STARTUP_TIMEOUT_SECONDS", "90")
    env.setdefault("PREFECT_LOGGING_LEVEL", "WARNING")
    # the ephemeral server logs harmless tracebacks when it stops with events in flight
    env.setdefault("PREFECT_SERVER_LOGGING_LEVEL", "CRITICAL")
    env.setdefault("PREFECT_RESULTS_PERSIST_BY_DEFAULT", "true")
    # Nothing is pickled into a folder others may write: the stage tasks name their own JSON
    # serializer (cache_serializer.py); flow results, which p2p never reads back, are JSON.
    env.setdefault("PREFECT_RESULTS_DEFAULT_SERIALIZER", "json")
    env.setdefault("PREFECT_RESULTS_LOCAL_STORAGE_PATH", str(results_dir or data / "results"))
    Path(env["PREFECT_HOME"]).mkdir(parents=True, exist_ok=True)
