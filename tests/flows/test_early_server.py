"""The temporary server started before Prefect is imported: it answers, Prefect uses it, and
it goes away with the process; where a profile or the environment names a server, p2p
leaves Prefect to it."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import urllib.request
from pathlib import Path

import pytest

from p2p_flows.early_server import _no_server_configured, start_server_early

SCRIPT = textwrap.dedent("""
    import os, sys
    from p2p_flows.early_server import start_server_early, startup_timeout_s
    server = start_server_early()
    server.wait(startup_timeout_s())
    from prefect import flow

    @flow
    def answer() -> int:
        return 42

    print(server.api_url, server.process.pid, answer(), flush=True)
""")


def test_an_early_server_runs_a_flow_and_goes_away_at_exit(tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items() if not k.startswith("PREFECT_API")}
    env.update(PREFECT_HOME=str(tmp_path / "home"), PREFECT_SERVER_ANALYTICS_ENABLED="false",
               PREFECT_LOGGING_LEVEL="WARNING")
    (tmp_path / "home").mkdir()
    done = subprocess.run([sys.executable, "-c", SCRIPT], env=env, capture_output=True,
                          text=True, timeout=180)
    assert done.returncode == 0, done.stderr[-2000:]
    url, pid, answer = done.stdout.split()
    assert answer == "42"
    assert url.startswith("http://127.0.0.1:")
    with pytest.raises(OSError):
        urllib.request.urlopen(f"{url}/health", timeout=2)
    assert not Path(f"/proc/{pid}").exists() or "Z" in Path(f"/proc/{pid}/stat").read_text()


def test_no_early_server_where_one_is_configured_or_prefect_is_loaded(tmp_path: Path) -> None:
    home = tmp_path / "home"
    home.mkdir()
    assert _no_server_configured({"PREFECT_HOME": str(home)})
    assert not _no_server_configured({"PREFECT_HOME": str(home),
                                      "PREFECT_API_URL": "http://elsewhere/api"})
    (home / "profiles.toml").write_text(
        'active = "cloud"\n[profiles.cloud]\nPREFECT_API_URL = "https://api.example/x"\n'
        '[profiles.local]\nPREFECT_SERVER_ANALYTICS_ENABLED = "false"\n')
    assert not _no_server_configured({"PREFECT_HOME": str(home)})
    assert _no_server_configured({"PREFECT_HOME": str(home), "PREFECT_PROFILE": "local"})
    (home / "profiles.toml").write_text("not = [toml")
    assert not _no_server_configured({"PREFECT_HOME": str(home)})
    # this test process has imported Prefect: it would never see the address
    import prefect  # noqa: F401

    env = {"PREFECT_HOME": str(tmp_path / "other")}
    assert start_server_early(env) is None and "PREFECT_API_URL" not in env
