"""Batch jobs: one bad item never stops the rest; the CLI's exit codes and report."""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import pytest

from p2p_core.batch import load_batch_job
from p2p_core.errors import ConfigError

from p2p_test_support import run_cli, structure_path

pytestmark = pytest.mark.slow

DESIGNS = ["apexmr_tower", "apexmr_S", "apexmr_faucet", "rlm_stack_1x1", "rlm_chair",
           "nelegolizer_well", "nelegolizer_school", "apexmr_cliff"]


def write_job(folder: Path) -> Path:
    (folder / "designs").mkdir()
    items = []
    for name in DESIGNS:
        shutil.copy(structure_path(name), folder / "designs" / f"{name}.json")
        items.append({"id": name, "design": f"designs/{name}.json"})
    (folder / "designs" / "broken.txt").write_text("2x4 (0,0,0)\n2x4 (0,0\n")
    items.append({"id": "broken", "design": "designs/broken.txt"})
    items.append({"id": "mug", "prompt": "a small mug", "seed": 4, "set": {"run.heads": 2}})
    job = {"concurrency": 2, "config": {"sequencer": None}, "items": items}
    path = folder / "job.yaml"
    path.write_text(json.dumps(job))  # JSON is YAML
    return path


def test_batch_of_ten_with_one_malformed_design(prefect_api_url, tmp_path):
    job_path = write_job(tmp_path)
    result = run_cli("batch", job_path, "--out", tmp_path / "out", "--json",
                     env={"PREFECT_API_URL": prefect_api_url})
    assert result.code == 1, result.stderr
    report = result.json()
    assert report["succeeded"] == 9 and report["failed"] == 1
    rows = {row["id"]: row for row in report["items"]}
    assert rows["broken"]["status"] == "failed"
    assert "broken.txt:2: not a brick line" in rows["broken"]["error"]
    assert all(rows[n]["status"] == "succeeded" for n in [*DESIGNS, "mug"])
    assert rows["apexmr_tower"]["stable"] is True
    out = Path(report["out_dir"])
    with (out / "batch.csv").open() as handle:
        assert len(list(csv.DictReader(handle))) == 10
    assert json.loads((out / "batch.json").read_text())["failed"] == 1
    assert (out / "mug" / "summary.json").exists()


def test_an_invalid_job_file_exits_2_naming_the_problem(tmp_path):
    path = tmp_path / "job.yaml"
    path.write_text("items:\n  - {prompt: a chair, design: x.ldr}\n")
    with pytest.raises(ConfigError, match="exactly one of 'prompt' or 'design'"):
        load_batch_job(path)
    result = run_cli("batch", path)
    assert result.code == 2 and "job.yaml: items.0" in result.stderr
    path.write_text("itemz: []\n")
    assert "itemz: unknown key" in run_cli("batch", path).stderr


def test_run_command_prints_the_contract_keys(prefect_api_url, tmp_path):
    result = run_cli("run", "a wooden bench", "--out", tmp_path, "--set", "run.heads=2",
                     "--json", env={"PREFECT_API_URL": prefect_api_url})
    assert result.code == 0, result.stderr
    data = json.loads(result.stdout)
    assert {"run_dir", "status", "best", "buildable", "simulated", "times_s"} <= set(data)
    assert (Path(data["run_dir"]) / "summary.json").exists()
    # the digital twin runs only on a design the robots can build
    assert data["simulated"] is None or data["buildable"] is True


def test_run_refuses_a_blank_or_huge_prompt_before_starting(tmp_path):
    assert run_cli("run", "   ", "--out", tmp_path).code == 2
    result = run_cli("run", "x" * 2001, "--out", tmp_path)
    assert result.code == 2 and result.stderr.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(("setting", "named"), [
    ("generator.name=nosuch", "no p2p.generators plugin named 'nosuch'"),
    ("generator.params.layouts=0", "generator.params.layouts"),
])
def test_run_refuses_an_unknown_plugin_or_bad_param_before_starting(tmp_path, setting, named):
    result = run_cli("run", "a chair", "--set", setting, "--out", tmp_path)
    assert result.code == 2 and result.stdout == ""
    assert result.stderr.count("\n") == 1 and named in result.stderr
    assert list(tmp_path.iterdir()) == []  # no run folder, no Prefect server


def test_a_batch_with_a_bad_item_is_refused_before_any_item_runs(tmp_path):
    job = {"items": [{"id": "fine", "prompt": "a small mug"},
                     {"id": "typo", "prompt": "a chair", "set": {"ranker.name": "physcal"}}]}
    (tmp_path / "job.yaml").write_text(json.dumps(job))
    result = run_cli("batch", tmp_path / "job.yaml", "--out", tmp_path / "out")
    assert result.code == 2 and result.stderr.count("\n") == 1
    assert "item typo" in result.stderr and "did you mean 'physical'" in result.stderr
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").rglob("summary.json"))


def test_a_design_item_with_no_order_is_repaired_and_says_so(prefect_api_url, tmp_path):
    (tmp_path / "designs").mkdir()
    shutil.copy(structure_path("apexmr_faucet"), tmp_path / "designs" / "faucet.json")
    shutil.copy(structure_path("apexmr_tower"), tmp_path / "designs" / "tower.json")
    job = {"concurrency": 1, "config": {"allocator": None},
           "items": [{"id": "faucet", "design": "designs/faucet.json"},
                     {"id": "tower", "design": "designs/tower.json"}]}
    (tmp_path / "job.yaml").write_text(json.dumps(job))
    result = run_cli("batch", tmp_path / "job.yaml", "--out", tmp_path / "out", "--json",
                     env={"PREFECT_API_URL": prefect_api_url})
    assert result.code == 0, result.stderr
    report = result.json()
    rows = {row["id"]: row for row in report["items"]}
    assert rows["faucet"]["repaired"] is True and rows["tower"]["repaired"] is False
    faucet = Path(report["out_dir"]) / rows["faucet"]["run_dir"]  # relative to the batch
    assert (faucet / "repair.json").exists() and (faucet / "repaired.json").exists()
    with (Path(report["out_dir"]) / "batch.csv").open() as handle:
        assert {r["id"]: r["repaired"] for r in csv.DictReader(handle)} == {
            "faucet": "True", "tower": "False"}
