"""Stops Prefect's temporary API server when the p2p process that started it dies.

``python -m p2p_flows.server_watchdog PARENT_PID`` reads the server's process ids from stdin,
one a line (temporary_server.py sends them), and checks five times a second whether
PARENT_PID is still its parent. Once it is not (the p2p process died, even by SIGKILL, and
this one was re-parented), it stops every server it was told of: SIGTERM, then SIGKILL after
a grace period. The parent ends it with SIGTERM when it exits normally; Prefect's own exit
handler stops the server then.

Standard library only: it starts in milliseconds and imports nothing of Prefect or p2p.
"""

from __future__ import annotations

import contextlib
import os
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

POLL_S = 0.2
GRACE_S = 5.0


# -- used by the p2p process: start its watchdog, tell it a server, end it ------------------


def start_watchdog() -> subprocess.Popen[bytes]:
    """A watchdog of this process, ready to be told the servers to stop should it die."""
    return subprocess.Popen(
        [sys.executable, "-P", "-m", "p2p_flows.server_watchdog", str(os.getpid())],
        stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def tell(watchdog: subprocess.Popen[bytes], pid: int) -> bool:
    """Give the watchdog a server's pid; False when it is gone (nothing more to tell it)."""
    if watchdog.stdin is None:
        return False
    try:
        watchdog.stdin.write(f"{pid}\n".encode())
        watchdog.stdin.flush()
    except OSError:
        return False
    return True


def dismiss(watchdog: subprocess.Popen[bytes]) -> None:
    """End the watchdog on a normal exit (the server is stopped by whoever started it)."""
    if watchdog.poll() is None:
        watchdog.terminate()
        try:
            watchdog.wait(timeout=2)
        except subprocess.TimeoutExpired:
            watchdog.kill()


def start_time(pid: int) -> str | None:
    """The kernel's start time of ``pid`` (Linux), which tells the server apart from a later
    process given the same pid; None where /proc is not there or the process is gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text.rsplit(")", 1)[1].split()  # after the command name, which may hold spaces
    return None if fields[0] == "Z" else fields[19]  # a zombie has ended; field 22: starttime


def is_running(pid: int, started: str | None) -> bool:
    if started is not None:
        return start_time(pid) == started
    try:  # no /proc: the pid alone
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def stop(servers: dict[int, str | None], grace_s: float = GRACE_S) -> None:
    """SIGTERM every server still running, SIGKILL those still there after ``grace_s``."""
    for sig, wait_s in ((signal.SIGTERM, grace_s), (signal.SIGKILL, 0.0)):
        running = [pid for pid, started in servers.items() if is_running(pid, started)]
        for pid in running:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, sig)
        deadline = time.monotonic() + wait_s
        while running and time.monotonic() < deadline:
            time.sleep(0.05)
            running = [pid for pid in running if is_running(pid, servers[pid])]
        if not running:
            return


def watch(parent: int, source: int = 0) -> dict[int, str | None]:
    """Collect server pids from ``source`` until ``parent`` is no longer our parent."""
    servers: dict[int, str | None] = {}
    pending, open_ = b"", True
    while os.getppid() == parent:
        if not open_:
            time.sleep(POLL_S)
            continue
        ready, _, _ = select.select([source], [], [], POLL_S)
        if not ready:
            continue
        chunk = os.read(source, 4096)
        open_ = bool(chunk)
        *lines, pending = (pending + chunk).split(b"\n")
        for line in lines:
            if line.strip().isdigit():
                pid = int(line)
                servers[pid] = start_time(pid)
    return servers


def main(argv: list[str]) -> int:
    # a Ctrl-C in the terminal reaches the whole process group: p2p then stops its server
    # itself, and this one must live on to stop it should p2p not get that far
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    stop(watch(int(argv[1])))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
