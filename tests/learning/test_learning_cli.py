"""p2p train and p2p eval end to end through their Prefect flows, and the deployment."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from conftest import SMALL_CATEGORIES, TINY_SPLITS

from p2p_core.config import load_config
from p2p_core.learning.config import EvalConfig, EvalGenerator
from p2p_core.learning.evaluation import EvalReport

from p2p_test_support import REPO, run_cli

CORRUPT = [
    {"captions": ["a short tower"], "bricks": "2x4 (0,0,0)\n2x4 (0,0,1)\n"},
    {"captions": ["x"], "bricks": "3x3 (0,0,0)\n"},  # unknown size
    {"captions": ["x"], "bricks": "2x4 (0,0,0)\n2x4 (1,0,0)\n"},  # overlap
    {"captions": ["x"], "bricks": "2x4 (0,0\n"},  # unparsable
]
# Small objects whose designs sequence and allocate quickly (seconds per candidate).
EVAL_PROMPTS = ["a small mug", "a small bottle", "a small cup", "a small jar", "a small car",
                "a small pot", "a small vase", "a small table", "a small tower", "a small bowl"]
# Robot-buildable needs a sequence, an allocation and motions; the chain stops before the
# TPG and the twin (each has its own acceptance tests), which would add minutes here.
FAST_STAGES = {
    "renderer": None,
    "sequencer": {"name": "disassembly", "params": {"time_budget_s": 1,
                                                    "top_hold_min_distance_studs": 16}},
    "allocator": {"name": "milp", "params": {"ik_seeds": 2, "time_limit_s": 2}},
    "scheduler": None,
}


def train_config(folder: Path, base: Path, max_steps: int) -> Path:
    (folder / "rows.jsonl").write_text("".join(json.dumps(r) + "\n" for r in CORRUPT))
    config = {
        "data": {"sources": [
            {"kind": "stabletext2brick", "path": "rows.jsonl"},
            {"kind": "synthetic", "count": 14, "seed": 0, "categories": list(SMALL_CATEGORIES)},
        ], "splits": TINY_SPLITS},
        "trainer": {"name": "causal_lm", "params": {
            "base_model": str(base), "method": "full", "batch_size": 4, "grad_accum": 1,
            "learning_rate": 0.01, "warmup_steps": 0, "max_steps": max_steps,
            "eval_every": 10, "eval_examples": 6, "save_every": 2, "device": "cpu"}},
        "out_dir": "out",
    }
    path = folder / "train.yaml"
    path.write_text(yaml.safe_dump(config))
    return path


def cli_command(*args: str | Path) -> list[str]:
    return [sys.executable, "-P", "-m", "p2p_flows.cli.main", *map(str, args)]


@pytest.mark.slow
def test_p2p_train_counts_bad_rows_survives_a_kill_and_resumes(
        prefect_api_url: str, tiny_base: Path, tmp_path: Path) -> None:
    config = train_config(tmp_path, tiny_base, max_steps=12)
    env = {"PREFECT_API_URL": prefect_api_url}
    import os

    proc = subprocess.Popen(cli_command("train", config), env={**os.environ, **env},
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    first = tmp_path / "out" / "checkpoints" / "step-00000002" / "state.json"
    deadline = time.monotonic() + 240
    while not first.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    proc.kill()  # the worker dies mid-run, after its first checkpoint
    proc.wait(timeout=60)
    assert first.exists()

    result = run_cli("train", config, "--json", env=env)
    assert result.code == 0, result.stderr[-3000:]
    summary = result.json()
    assert summary["resumed_from_step"] >= 2 and summary["steps"] == 12
    dataset = summary["dataset"]
    assert dataset["rejected"] == {"overlap": 1, "unknown_size": 1, "unparsable": 1}
    assert dataset["admitted"] == 15 and dataset["rows_read"] == 18
    assert summary["validation_loss_final"] < summary["validation_loss_initial"]
    records = [json.loads(line) for line in (tmp_path / "out" / "metrics.jsonl").open()]
    train_steps = [r["step"] for r in records if r["event"] == "train"]
    assert train_steps == list(range(1, 13))  # one uninterrupted run, as far as the log goes

    generator = load_config(summary["generator_config"]).generator
    assert generator is not None and generator.name == "brickgpt"
    assert Path(generator.params["model"]) == Path(summary["model_dir"]).resolve()

    changed = run_cli("train", config, "--set", "trainer.params.learning_rate=0.5", env=env)
    assert changed.code == 2 and "--fresh" in changed.stderr


@pytest.mark.slow
def test_p2p_eval_on_ten_prompts_k8_is_at_least_as_buildable_as_k1(
        prefect_api_url: str, tmp_path: Path) -> None:
    config = {"prompts": EVAL_PROMPTS, "heads": [1, 8], "config": FAST_STAGES,
              "generators": [{"label": "procedural", "generator": {"name": "procedural"}}]}
    path = tmp_path / "eval.yaml"
    path.write_text(yaml.safe_dump(config))
    out = tmp_path / "report"
    result = run_cli("eval", path, "--out", out, env={"PREFECT_API_URL": prefect_api_url},
                     timeout=900)
    assert result.code == 0, result.stderr[-3000:]
    assert "| generator | K | prompts | valid % | stable % | robot-buildable %" in result.stdout
    assert "| procedural | 1 | 10 |" in result.stdout
    assert "| procedural | 8 | 10 |" in result.stdout
    report = EvalReport.load(out / "eval.json")
    k1, k8 = (next(r for r in report.rows if r.heads == k) for k in (1, 8))
    assert k1.buildable_pct is not None and k8.buildable_pct is not None
    assert k8.buildable_pct >= k1.buildable_pct and k8.buildable_pct > 0
    assert k8.valid_pct >= k1.valid_pct and k8.stable_pct >= k1.stable_pct
    assert len((out / "outcomes.jsonl").read_text().splitlines()) == 20
    assert (out / "eval.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    csv_lines = (out / "eval.csv").read_text().splitlines()
    assert csv_lines[0].startswith("generator,heads,prompts,valid_pct") and len(csv_lines) == 3


@pytest.mark.slow
def test_eval_scores_clip_and_never_passes_a_stage_it_did_not_run(
        prefect_api_url: str, tmp_path: Path) -> None:
    from p2p_flows.eval_flow import p2p_eval
    from p2p_plugins.rank_clip.tiny import save_tiny_clip

    clip = save_tiny_clip(tmp_path / "clip")
    config = EvalConfig(
        prompts=["a small mug", "a small bottle"], heads=[1, 2],
        config={"renderer": None, "sequencer": None,
                "motion_planner": {"name": "warp-drive"}},
        generators=[EvalGenerator(label="procedural", generator={"name": "procedural"})],
        clip={"name": "clip", "params": {"model": str(clip), "views": ["iso", "top"],
                                          "render_size": 32}},
        buildable_stages=["sequencer", "allocator", "motion_planner"],
    )
    report = EvalReport.model_validate(
        p2p_eval(config=config.model_dump(mode="json"), out_dir=str(tmp_path / "out")))
    assert report.not_evaluated == {
        "procedural: motion_planner": "'warp-drive' is not installed",
        "procedural: sequencer": "not configured"}
    for row in report.rows:
        assert row.buildable_pct is None and row.stable_pct == 100.0
        assert row.clip_score is not None and -100 <= row.clip_score <= 100
    markdown = (tmp_path / "out" / "eval.md").read_text()
    assert "not evaluated" in markdown and "'warp-drive' is not installed" in markdown


def test_a_bad_eval_config_exits_2_before_any_work(tmp_path: Path) -> None:
    path = tmp_path / "eval.yaml"
    path.write_text("prompts: prompts.txt\ngenerators: [{label: a, generator: {name: x}}]\n")
    result = run_cli("eval", path)
    assert result.code == 2 and "prompts: cannot read" in result.stderr
    path.write_text("prompts: [a]\ngenerators: []\nheds: [1]\n")
    result = run_cli("eval", path)
    assert result.code == 2 and "heds: unknown key" in result.stderr


def test_the_train_deployment_names_the_train_flow() -> None:
    from p2p_flows.train_flow import p2p_train

    deployments = yaml.safe_load((REPO / "prefect.yaml").read_text())["deployments"]
    train = next(d for d in deployments if d["name"] == "train")
    assert train["entrypoint"] == "flows/train_flow.py:p2p_train"
    assert p2p_train.name == "p2p-train"
    assert set(train["parameters"]) <= set(p2p_train.parameters.properties)
