"""Kill a run in its last stage, rerun it: finished stages are cache hits (asserted from the
task-run state records) and the outputs equal those of an uninterrupted run."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from p2p_test_support import REPO, task_states

pytestmark = pytest.mark.slow

# The kill lands in the sequence search; the stages after the allocation add nothing here.
OVERRIDES = ["--set", "run.heads=2", "--set", "sequencer.params.time_budget_s=20",
             "--set", "motion_planner=null"]


def p2p(*args: str, env: dict[str, str]) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-P", "-m", "p2p_flows.cli.main", *args], env=env, cwd=REPO,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
    )


def wait_for(pattern: str, folder: Path, proc: subprocess.Popen[str], timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if list(folder.glob(pattern)):
            return
        assert proc.poll() is None, proc.communicate()[1][-2000:]
        time.sleep(0.05)
    raise AssertionError(f"{pattern} never appeared in {folder}")


def test_a_killed_run_resumes_from_its_cache(prefect_api_url, tmp_path):
    env = {**os.environ, "PREFECT_API_URL": prefect_api_url}
    run_dir, out = tmp_path / "run", tmp_path / "out"
    args = ["run", "a small stool", "--run-dir", str(run_dir), "--out", str(out), "--json",
            *OVERRIDES]
    first = p2p(*args, env=env)
    # the stability verdict is written just before the sequence search starts
    wait_for("c*-stability.json", run_dir, first, timeout=240)
    os.killpg(first.pid, signal.SIGKILL)
    first.wait(timeout=30)
    assert not (run_dir / "summary.json").exists()

    again = p2p(*args, env=env)
    stdout, stderr = again.communicate(timeout=600)
    assert again.returncode == 0, stderr[-2000:]
    summary = json.loads(stdout)
    states = task_states(summary["flow_run_id"])
    assert states.count("Cached") >= 2 + 2 + 1 + 1  # heads, renders, rank, verify
    assert "Completed" in states  # the interrupted sequence search ran again

    clean_dir = tmp_path / "clean"
    clean = p2p("run", "a small stool", "--run-dir", str(clean_dir), "--out",
                str(tmp_path / "out2"), "--json", *OVERRIDES, env=env)
    _, clean_err = clean.communicate(timeout=600)
    assert clean.returncode == 0, clean_err[-2000:]
    assert (run_dir / "best.json").read_text() == (clean_dir / "best.json").read_text()
    for name in ("ranking.json", *[p.name for p in clean_dir.glob("c*-sequence.json")]):
        resumed = json.loads((run_dir / name).read_text())
        fresh = json.loads((clean_dir / name).read_text())
        for volatile in ("time_s", "press_options_time_s", "entries"):
            resumed.pop(volatile, None), fresh.pop(volatile, None)
        assert resumed == fresh, name
