"""Batch items as tasks on a Dask cluster (run.task_runner.kind: dask), and a scheduler
that does not answer refused before any item runs."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from p2p_test_support import run_cli, structure_path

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
