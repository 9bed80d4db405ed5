"""Prefect's temporary API server, started so that it dies with the p2p process.

With no ``PREFECT_API_URL``, Prefect starts a server in a subprocess (``uvicorn``, through
``prefect.server.api.server.SubprocessASGIServer``) and stops it from an exit handler. A
p2p process killed by SIGKILL, or by SIGTERM outside ``p2p serve``, never runs that handler:
the server was re-parented to PID 1 and kept listening for minutes. Prefect offers no hook
into that subprocess's start (and PR_SET_PDEATHSIG would fire when the *thread* that started
it ends, which in the web app is a worker thread), so a watchdog process
(server_watchdog.py) is told the server's pid and stops it when its parent is gone.
"""

from __future__ import annotations

import atexit
import subprocess
import threading
from typing import Any

from p2p_flows.server_watchdog import dismiss, start_watchdog, tell

REPORT_EVERY_S = 0.02


def uses_temporary_server() -> bool:
    from prefect.settings import PREFECT_API_URL, PREFECT_SERVER_EPHEMERAL_ENABLED

    return not PREFECT_API_URL.value() and bool(PREFECT_SERVER_EPHEMERAL_ENABLED.value())


def start_temporary_server() -> list[subprocess.Popen[bytes]]:
    """Start Prefect's temporary server now, watched, where this process would use one;
    returns the server's and the watchdog's processes (to stop on an interrupt).

    Call it before anything reaches the Prefect API (flows do on their first call); it does
    nothing with ``PREFECT_API_URL`` set or when the server is already running.
    """
    if not uses_temporary_server():
        return []
    from prefect.server.api.server import SubprocessASGIServer

    server = SubprocessASGIServer()  # Prefect's one instance: its clients find it started
    if server.running:
        return []
    watchdog = start_watchdog()
    atexit.register(dismiss, watchdog)
    # The server's pid goes to the watchdog as soon as the subprocess exists, while start()
    # still waits for it to answer (seconds): a kill in that time is covered too.
    started = threading.Event()
    reporter = threading.Thread(target=_report, args=(server, watchdog, started), daemon=True)
    reporter.start()
    try:
        server.start()
    finally:
        started.set()
        reporter.join()
    process = server.server_process
    return [watchdog] if process is None else [process, watchdog]


def _report(server: Any, watchdog: subprocess.Popen[bytes], started: threading.Event) -> None:
    sent: set[int] = set()
    while True:
        done = started.is_set()  # read first: one more look after start() has returned
        process = server.server_process
        if process is not None and process.pid not in sent:
            sent.add(process.pid)
            if not tell(watchdog, process.pid):
                return
        if done:
            return
        started.wait(REPORT_EVERY_S)

