"""Prefect's temporary server dies with the p2p process: the watchdog on its own (a second),
and a real ``p2p run`` killed with SIGKILL while it starts its server."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from p2p_flows.server_watchdog import is_running, start_time

from p2p_test_support import REPO

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")

# A stand-in for p2p: starts a "server" and the watchdog, tells it the server's pid, waits.
PARENT = """
import subprocess, sys, time
server = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"])
watchdog = subprocess.Popen([sys.executable, "-P", "-m", "p2p_flows.server_watchdog",
                             str(__import__("os").getpid())], stdin=subprocess.PIPE)
watchdog.stdin.write(f"{server.pid}\\n".encode()); watchdog.stdin.flush()
print(server.pid, watchdog.pid, flush=True)
time.sleep(120)
"""


def gone(pid: int) -> bool:
    return start_time(pid) is None  # no such process, or a zombie nobody reaps


def wait_gone(pid: int, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if gone(pid):
            return True
        time.sleep(0.05)
    return False


def children(pid: int) -> dict[int, str]:
    found = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:
            continue
        if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
            found[int(entry.name)] = cmdline
    return found


def test_the_watchdog_stops_the_server_when_its_parent_is_killed() -> None:
    parent = subprocess.Popen([sys.executable, "-c", PARENT], stdout=subprocess.PIPE,
                              text=True, start_new_session=True, cwd=REPO)
    try:
        server, watchdog = map(int, parent.stdout.readline().split())  # type: ignore[union-attr]
        time.sleep(0.5)  # the parent lives: the server is left alone
        assert not gone(server) and not gone(watchdog)
        parent.send_signal(signal.SIGKILL)
        parent.wait(timeout=10)
        assert wait_gone(server, timeout=5), "the server outlived its parent"
        assert wait_gone(watchdog, timeout=5), "the watchdog did not end"
    finally:
        os.killpg(parent.pid, signal.SIGKILL)  # the group this test started, whatever is left


def test_a_pid_given_to_another_process_is_not_the_server() -> None:
    mine = start_time(os.getpid())
    assert mine is not None and is_running(os.getpid(), mine)
    assert not is_running(os.getpid(), str(int(mine) + 1))  # same pid, another start time


@pytest.mark.slow
def test_a_killed_p2p_run_takes_its_temporary_server_with_it(tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items() if k != "PREFECT_API_URL"}  # its own server
    with open(tmp_path / "stderr", "w") as stderr:
        run = subprocess.Popen(
            [sys.executable, "-P", "-m", "p2p_flows.cli.main", "run", "a small table",
             "--set", "run.heads=1", "--set", "sequencer=null", "--out", str(tmp_path)],
            env=env, cwd=REPO, stdout=subprocess.DEVNULL, stderr=stderr,
            start_new_session=True)
    try:
        deadline, server = time.monotonic() + 120, None
        while time.monotonic() < deadline and server is None:
            assert run.poll() is None, (tmp_path / "stderr").read_text()[-2000:]
            servers = [p for p, cmd in children(run.pid).items()
                       if "prefect.server.api.server" in cmd]
            server = servers[0] if servers else None
            time.sleep(0.05)
        assert server is not None, "p2p run never started its temporary server"
        time.sleep(0.3)  # the server's pid reaches the watchdog 20 ms after its start
        run.send_signal(signal.SIGKILL)  # mid-start: the server does not answer yet
        run.wait(timeout=10)
        assert run.returncode == -signal.SIGKILL
        assert wait_gone(server, timeout=10), "the temporary server outlived p2p run"
    finally:
        os.killpg(run.pid, signal.SIGKILL)  # the group this test started, whatever is left
