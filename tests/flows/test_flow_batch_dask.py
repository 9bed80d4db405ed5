"""Batch items as tasks on a Dask cluster (run.task_runner.kind: dask), and a scheduler
that does not answer refused before any item runs."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from p2p_test_support import REPO, run_cli, structure_path

pytestmark = pytest.mark.slow

DESIGNS = ["apexmr_tower", "rlm_stack_1x1", "apexmr_S"]


def write_job(folder: Path) -> Path:
    (folder / "designs").mkdir()
    items = []
    for name in DESIGNS:
        shutil.copy(structure_path(name), folder / "designs" / f"{name}.json")
        items.append({"id": name, "design": f"designs/{name}.json"})
    job = {"config": {"sequencer": None, "renderer": None}, "items": items}
    (folder / "job.yaml").write_text(json.dumps(job))
    return folder / "job.yaml"


def test_items_run_as_tasks_on_a_local_dask_cluster(prefect_api_url, tmp_path):
    result = run_cli("batch", write_job(tmp_path), "--out", tmp_path / "out", "--json",
                     "--set", "run.task_runner.kind=dask",
                     "--set", "run.task_runner.max_workers=2",
                     env={"PREFECT_API_URL": prefect_api_url})
    assert result.code == 0, result.stderr[-3000:]
    report = result.json()
    assert report["succeeded"] == 3
    workers = {row["worker"] for row in report["items"]}
    assert all(w.startswith("dask ") for w in workers), workers
    batch = Path(report["out_dir"])
    assert all((batch / r["run_dir"] / "summary.json").exists() for r in report["items"])


def test_a_scheduler_that_does_not_answer_is_refused_before_any_item_runs(tmp_path):
    result = run_cli("batch", write_job(tmp_path), "--out", tmp_path / "out",
                     "--set", "run.task_runner.kind=dask",
                     "--set", "run.task_runner.dask_address=tcp://127.0.0.1:9",
                     timeout=120)
    assert result.code == 2, result.stderr
    # (the lines before it: what plugins print as they load, pybullet's build time)
    last = result.stderr.splitlines()[-1]
    assert last.startswith("p2p batch: error: run.task_runner.dask_address tcp://127.0.0.1:9")
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "out").exists()


def start(*args: str, env: dict[str, str]) -> subprocess.Popen[str]:
    return subprocess.Popen([str(REPO / ".venv" / "bin" / "dask"), *args], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            text=True, start_new_session=True)


def test_an_item_whose_worker_is_killed_is_retried_on_another(prefect_api_url, tmp_path):
    env = {**os.environ, "PREFECT_API_URL": prefect_api_url}
    address = tmp_path / "scheduler.json"
    procs = [start("scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                   "--scheduler-file", str(address), env=env)]
    try:
        for _ in range(2):  # as on two machines: one worker process each, one thread
            procs.append(start("worker", "--scheduler-file", str(address), "--nthreads", "1",
                               "--no-nanny", "--no-dashboard", env=env))
        from distributed import Client

        deadline = time.monotonic() + 60
        while not address.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        with Client(scheduler_file=str(address), timeout=30) as client:
            client.wait_for_workers(2, timeout=60)
            scheduler = client.scheduler.address
        job = {"config": {"sequencer": None, "motion_planner": None},
               "items": [{"id": "victim", "prompt": "a small stool", "set": {"run.heads": 2}}]}
        (tmp_path / "job.yaml").write_text(json.dumps(job))
        batch = tmp_path / "batch"
        run = subprocess.Popen(
            [sys.executable, "-P", "-m", "p2p_flows.cli.main", "batch", str(tmp_path / "job.yaml"),
             "--resume", str(batch), "--json", "--set", "run.task_runner.kind=dask",
             "--set", f"run.task_runner.dask_address={scheduler}"],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        attempt = batch / "victim" / ".p2p-attempt.json"
        deadline = time.monotonic() + 240
        while not attempt.exists():
            assert run.poll() is None and time.monotonic() < deadline, run.communicate()
            time.sleep(0.02)
        first = json.loads(attempt.read_text())["worker"]
        os.kill(int(first.rsplit(":", 1)[1]), signal.SIGKILL)  # the worker, mid-item
        stdout, stderr = run.communicate(timeout=300)
        assert run.returncode == 0, stderr[-3000:]
        row = json.loads(stdout)["items"][0]
        assert row["status"] == "succeeded" and row["retries"] == 1
        assert row["worker"] != first
    finally:
        for proc in procs:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(timeout=30)
