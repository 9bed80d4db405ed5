"""p2p simulate: from the folder `p2p plan --out DIR` writes, as a user runs it."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from p2p_core.artifacts import ExecutionReport, RunSummary

from p2p_test_support import run_cli, structure_path

pytestmark = pytest.mark.slow  # plans the tower through the CLI once


@pytest.fixture(scope="module")
def plan_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("twin") / "tower"
    result = run_cli("plan", structure_path("apexmr_tower"), "--out", out, "--json",
                     env={"OMP_NUM_THREADS": "1"})
    assert result.code == 0 and result.json()["found"], result.stderr
    return out


def test_simulate_json_keys_and_the_run_folder(plan_dir: Path, tmp_path: Path) -> None:
    folder = tmp_path / "plan"
    shutil.copytree(plan_dir, folder)
    result = run_cli("simulate", folder, "--json", "--inject", "offset=1", "--seed", "2")
    assert result.code == 0, result.stderr
    data = result.json()
    assert set(data) >= {"success", "makespan_s", "collisions", "failures"}
    assert set(data["failures"]) == {"injected", "detected", "recovered"}
    assert data["success"] and data["collisions"] == 0
    assert data["failures"]["injected"] == data["failures"]["detected"] == \
        data["failures"]["recovered"] == 5
    report = ExecutionReport.load(folder / "simulation.json")
    assert report.makespan_s == data["makespan_s"] and report.seed == 2
    summary = RunSummary.load(folder / "summary.json")
    assert summary.files["simulation"] == "simulation.json" and summary.simulated


def test_simulate_takes_the_tpg_file_and_writes_a_gif(plan_dir: Path, tmp_path: Path) -> None:
    video = tmp_path / "run.gif"
    result = run_cli("simulate", plan_dir / "tpg.json", "--video", video, "--frame-period",
                     "1.0", "--frame-size", "96x72", "--out", tmp_path / "report.json")
    assert result.code == 0, result.stderr
    assert "simulated with pybullet: success" in result.stdout
    report = ExecutionReport.load(tmp_path / "report.json")
    assert video.stat().st_size > 0 and report.frames == int(report.makespan_s) + 1
    assert (tmp_path / "run_frames").is_dir()


def test_simulate_exports_for_a_controller(plan_dir: Path, tmp_path: Path) -> None:
    export = tmp_path / "controller.json"
    result = run_cli("simulate", plan_dir, "--backend", "trajectory-export", "--export",
                     export, "--out", tmp_path / "report.json", "--json")
    assert result.code == 0, result.stderr
    data = result.json()
    assert data["success"] and data["executed"] is False and data["output_path"] == str(export)
    assert json.loads(export.read_text())["format"] == "p2p-trajectories"


@pytest.mark.parametrize("args, message", [
    (["--inject", "drop=2"], "probability"),
    (["--video", "out.avi"], ".mp4 or .gif"),
    (["--backend", "nope"], "installed"),
    (["--frame-size", "big"], "WIDTHxHEIGHT"),
])
def test_simulate_bad_input_exits_2(plan_dir: Path, tmp_path: Path, args: list[str],
                                    message: str) -> None:
    result = run_cli("simulate", plan_dir, "--out", tmp_path / "r.json", *args)
    assert result.code == 2 and message in result.stderr
    assert len(result.stderr.strip().splitlines()[-1]) > 0 and result.stdout == ""


def test_simulate_runs_in_the_configured_workcell(plan_dir: Path, tmp_path: Path) -> None:
    result = run_cli("simulate", plan_dir, "--out", tmp_path / "r.json",
                     "--set", f"workcell.cell={tmp_path / 'no_such_cell.yaml'}")
    assert result.code == 2 and result.stdout == ""
    assert "no_such_cell.yaml" in result.stderr and "does not exist" in result.stderr
    assert not (tmp_path / "r.json").exists()


def test_simulate_a_folder_without_a_plan_exits_2(tmp_path: Path) -> None:
    result = run_cli("simulate", tmp_path)
    assert result.code == 2 and "no MotionPlan" in result.stderr
