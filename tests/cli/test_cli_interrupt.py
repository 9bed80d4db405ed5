"""Ctrl-C and SIGTERM stop a run within seconds: exit 130 / 143, one line, no traceback, and
no process of the run left behind (the temporary server, its watchdog, the head workers).

The guard alone first (a script with a busy thread pool and a worker process, a second or
two), then a real ``p2p run`` on the default config, sent the signal in the middle.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import pytest

from p2p_test_support import REPO

NOISE = ("Traceback", "Crash detected", "EventsWorker", "Error", "Exception")

GUARDED = textwrap.dedent("""
    import multiprocessing, os, signal, subprocess, sys, time
    from concurrent.futures import ThreadPoolExecutor
    from p2p_flows.interrupt import InterruptGuard

    def busy():
        time.sleep(60)  # a stage that would keep the exit waiting

    class TerminationSignal(BaseException):  # what Prefect's own SIGTERM handler raises
        def __init__(self, number):
            self.signal = number

    def prefect_like(number, frame):
        raise TerminationSignal(number)

    if __name__ == "__main__":
        server = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
        worker = multiprocessing.get_context("spawn").Process(target=time.sleep, args=(60,))
        with InterruptGuard(lambda: [server], message=lambda s: f"stopped ({s})"):
            worker.start()
            pool = ThreadPoolExecutor(2)
            pool.submit(busy)
            if sys.argv[1] == "prefect":
                signal.signal(signal.SIGTERM, prefect_like)
            print(server.pid, worker.pid, flush=True)
            try:
                pool.submit(busy).result()
            finally:
                pool.shutdown(wait=True)  # as Prefect's task runner does on the way out
""")


def _gone(pid: int, timeout_s: float = 3.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            return True
        if state == "Z":
            return True
        time.sleep(0.05)
    return False


@pytest.mark.parametrize(("how", "signum", "code"), [
    ("plain", signal.SIGINT, 130), ("plain", signal.SIGTERM, 143),
    ("prefect", signal.SIGTERM, 143)])
def test_the_guard_stops_busy_threads_and_child_processes(tmp_path, how, signum, code):
    script = tmp_path / "guarded.py"
    script.write_text(GUARDED)
    proc = subprocess.Popen([sys.executable, str(script), how], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, cwd=REPO)
    assert proc.stdout is not None
    server, worker = map(int, proc.stdout.readline().split())
    began = time.monotonic()
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=15)
    assert proc.returncode == code, err
    assert time.monotonic() - began < 5
    name = "Ctrl-C" if signum == signal.SIGINT else "SIGTERM"
    assert err.strip() == f"stopped ({name})"
    assert _gone(server) and _gone(worker)


def _descendants(root: int) -> dict[int, str]:
    """Every process below ``root``, by pid, with its start time (a later process given the
    same pid is not taken for it)."""
    parents: dict[int, tuple[int, str]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            parents[int(entry.name)] = (int(fields[1]), fields[19])
    found: dict[int, str] = {}
    todo = [root]
    while todo:
        parent = todo.pop()
        for pid, (ppid, started) in parents.items():
            if ppid == parent and pid not in found:
                found[pid] = started
                todo.append(pid)
    return found


def _still_there(processes: dict[int, str]) -> list[int]:
    left = []
    for pid, started in processes.items():
        deadline = time.monotonic() + 3
        while time.monotonic() < deadline:
            try:
                fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                break
            if fields[19] != started or fields[0] == "Z":
                break
            time.sleep(0.05)
        else:
            left.append(pid)
    return left


@pytest.fixture(scope="module")
def prefect_home(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("prefect-home")  # shared: one database migration


def _interrupt_a_run(tmp_path: Path, home: Path, signum: int, after: str, delay_s: float = 0
                     ) -> tuple[int, float, str, dict[int, str]]:
    env = {k: v for k, v in os.environ.items()
           if not k.startswith(("PREFECT_API", "PREFECT_PROFILE"))}
    env.update(PREFECT_HOME=str(home), P2P_PROGRESS="1")
    proc = subprocess.Popen(
        [sys.executable, "-P", "-m", "p2p_flows.cli.main", "run", "a small table",
         "--out", str(tmp_path / "runs")],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=tmp_path,
        start_new_session=True)  # a process group of its own, as a terminal's job is
    lines: list[str] = []
    seen = threading.Event()

    def read() -> None:
        assert proc.stderr is not None
        for line in proc.stderr:
            lines.append(line)
            if line.startswith("[p2p]") and after in line:
                seen.set()

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    try:
        assert seen.wait(240), "".join(lines)[-3000:]
        time.sleep(delay_s)
        processes = _descendants(proc.pid)
        began = time.monotonic()
        if signum == signal.SIGINT:
            os.killpg(proc.pid, signal.SIGINT)  # Ctrl-C reaches the whole foreground group
        else:
            proc.send_signal(signal.SIGTERM)  # `kill PID`
        proc.wait(timeout=30)
        took = time.monotonic() - began
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    reader.join(timeout=5)
    return proc.returncode, took, "".join(lines), processes


@pytest.mark.slow
def test_ctrl_c_in_a_run_stops_it_in_seconds_and_keeps_the_finished_stages(
        tmp_path, prefect_home):
    code, took, err, processes = _interrupt_a_run(tmp_path, prefect_home, signal.SIGINT,
                                                  "heads gave a design")
    assert code == 130, err[-3000:]
    assert took < 10, took
    after = err.split("heads gave a design", 1)[1]
    assert not [word for word in NOISE if word in after], after[-3000:]
    assert "p2p run: interrupted (Ctrl-C)" in after
    assert processes and not _still_there(processes)  # server, watchdog, head workers
    cache = tmp_path / "runs" / ".p2p-cache"
    assert any(p.is_file() for p in cache.rglob("*"))  # the heads are in the cache


@pytest.mark.slow
def test_sigterm_while_the_heads_are_made_stops_the_run_in_seconds(tmp_path, prefect_home):
    code, took, err, processes = _interrupt_a_run(tmp_path, prefect_home, signal.SIGTERM,
                                                  "generate", delay_s=3)  # workers at work
    assert code == 143, err[-3000:]
    assert took < 10, took
    assert not [word for word in NOISE if word in err], err[-3000:]
    assert "p2p run: interrupted (SIGTERM)" in err
    assert processes and not _still_there(processes)
