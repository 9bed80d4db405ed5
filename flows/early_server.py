"""Prefect's temporary API server started before Prefect is imported, so the two overlap.

A ``p2p run`` spends about 5 s importing its plugins and Prefect, and Prefect's temporary
server then spends about 5 s more starting (its own imports, the database) before the first
stage can run. Started as the very first thing, from this module (standard library only),
the server boots on the other core while this process imports: the same uvicorn command and
settings as Prefect's ``SubprocessASGIServer``, given to Prefect as ``PREFECT_API_URL``. It
dies with this process (the watchdog of :mod:`p2p_flows.server_watchdog`) and is stopped at
exit.

Used only where p2p can tell no other server is meant: no ``PREFECT_API_URL`` in the
environment and none in the active profile of the Prefect home (a profile may name a
server or Prefect Cloud; then Prefect is left to do as configured).
"""

from __future__ import annotations

import atexit
import contextlib
import importlib.util
import os
import socket
import subprocess
import sys
import time
import tomllib
import urllib.request
from collections.abc import MutableMapping
from pathlib import Path

from p2p_flows.server_watchdog import dismiss, start_watchdog, tell

HEALTH_POLL_S = 0.1


class EarlyServer:
    """The server process and its address; :meth:`wait` until it answers."""

    def __init__(self, process: subprocess.Popen[bytes], port: int,
                 watchdog: subprocess.Popen[bytes]):
        self.process = process
        self.port = port
        self.watchdog = watchdog

    @property
    def api_url(self) -> str:
        return f"http://127.0.0.1:{self.port}/api"

    def wait(self, timeout_s: float) -> None:
        """Return once the server answers its health check; RuntimeError when it exits or
        does not answer within ``timeout_s``."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                raise RuntimeError(f"Prefect's temporary server exited with code "
                                   f"{self.process.returncode} while starting")
            with contextlib.suppress(OSError), urllib.request.urlopen(
                    f"{self.api_url}/health", timeout=1) as answer:
                if answer.status == 200:
                    return
            time.sleep(HEALTH_POLL_S)
        raise RuntimeError(f"Prefect's temporary server did not answer within {timeout_s:g} s "
                           "(PREFECT_SERVER_EPHEMERAL_STARTUP_TIMEOUT_SECONDS)")

    def processes(self) -> list[subprocess.Popen[bytes]]:
        """The server's and its watchdog's, to stop on an interrupt."""
        return [self.process, self.watchdog]

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        dismiss(self.watchdog)


def start_server_early(environ: MutableMapping[str, str] | None = None) -> EarlyServer | None:
    """Start the temporary server now and point Prefect at it (``PREFECT_API_URL``), or None
    where another server may be meant or Prefect is already imported (it would not see the
    address). Call after :func:`p2p_flows.environment.prefect_defaults`."""
    env = os.environ if environ is None else environ
    if "prefect" in sys.modules or not _no_server_configured(env):
        return None
    package = importlib.util.find_spec("prefect")
    if package is None or not package.submodule_search_locations:
        return None
    port = _free_port()
    process = subprocess.Popen(
        [sys.executable, "-m", "uvicorn", "--app-dir",
         str(Path(next(iter(package.submodule_search_locations))).parent),
         "--factory", "prefect.server.api.server:create_app", "--host", "127.0.0.1",
         "--port", str(port), "--log-level", "error", "--lifespan", "on"],
        env={**env, "PREFECT_UI_ENABLED": "0", "PREFECT__SERVER_EPHEMERAL": "1",
             "PREFECT__SERVER_FINAL": "1"},
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        # out of the terminal's process group: a Ctrl-C stops p2p, which then stops the
        # server after its last call to it, instead of the server dying under it
        start_new_session=True)
    watchdog = start_watchdog()
    tell(watchdog, process.pid)
    server = EarlyServer(process, port, watchdog)
    atexit.register(server.stop)
    env["PREFECT_API_URL"] = server.api_url
    return server


def startup_timeout_s(environ: MutableMapping[str, str] | None = None) -> float:
    env = os.environ if environ is None else environ
    try:
        return float(env.get("PREFECT_SERVER_EPHEMERAL_STARTUP_TIMEOUT_SECONDS", "90"))
    except ValueError:
        return 90.0


def _no_server_configured(env: MutableMapping[str, str]) -> bool:
    if env.get("PREFECT_API_URL") or env.get("PREFECT_PROFILES_PATH"):
        return False
    home = env.get("PREFECT_HOME")
    if not home:
        return False
    profiles = Path(home) / "profiles.toml"
    if not profiles.is_file():
        return True  # Prefect's own default profile: the temporary server
    try:
        data = tomllib.loads(profiles.read_text())
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return False
    active = env.get("PREFECT_PROFILE") or data.get("active") or "ephemeral"
    settings = data.get("profiles", {}).get(active, {})
    return isinstance(settings, dict) and not settings.get("PREFECT_API_URL")


def _free_port() -> int:
    with contextlib.closing(socket.socket(socket.AF_INET, socket.SOCK_STREAM)) as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])
