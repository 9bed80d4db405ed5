"""The ``p2p-train`` flow: data folder (read, synthesise, re-validate, split) → fine-tune.

Wiring only: the data logic is :mod:`p2p_core.learning`, the training loop the configured
``p2p.trainers`` plugin. The output folder holds ``data/``, ``checkpoints/``, ``model/``,
``metrics.jsonl``, ``training.json``, ``train-config.json`` and ``generator.yaml`` (a run
config whose generator is the trained model). Running the flow again on the same folder
resumes from the latest checkpoint; a changed data or trainer config is refused there.
"""

from __future__ import annotations

import json
import shutil
import time
from pathlib import Path
from typing import Any

import yaml
from prefect import flow, get_run_logger, task
from prefect.artifacts import create_markdown_artifact
from prefect.cache_policies import NO_CACHE

from p2p_core import registry
from p2p_core.atomic import write_text_atomic
from p2p_core.errors import InputError
from p2p_core.learning import AdmissionRules, TrainingDataset, TrainingRequest, TrainingResult
from p2p_core.learning.config import TrainConfig, resolve
from p2p_core.learning.dataset import build_dataset, write_dataset
from p2p_core.learning.metrics import MetricsLog
from p2p_core.learning.sources import all_rows
from p2p_core.protocols import StabilityChecker

DATA_DIR, CONFIG_FILE, GENERATOR_FILE = "data", "train-config.json", "generator.yaml"


def _stability(config: TrainConfig) -> StabilityChecker | None:
    choice = config.data.stability
    if choice is None:
        return None
    checker: StabilityChecker = registry.create(
        "stability", choice.name, choice.params, allow=config.plugins.allow,
        deny=config.plugins.deny)
    return checker


# Never read back (no cache): not persisted, so nothing of them is pickled to disk.
@task(name="prepare-training-data", cache_policy=NO_CACHE, persist_result=False)
def prepare_data(config: TrainConfig, out: Path) -> TrainingDataset:
    """Build the data folder, or reuse it when it was made from the same data config."""
    folder = out / DATA_DIR
    fingerprint = config.data.fingerprint()
    if (folder / "dataset.json").exists():
        existing = TrainingDataset.load(folder / "dataset.json")
        if existing.fingerprint == fingerprint:
            return existing
    checker = _stability(config)
    # The synthetic generator repairs against a checker even when admission skips one.
    repair = checker or registry.create("stability", "connectivity")
    rules = AdmissionRules(config.data.inventory, config.data.world, checker,
                           config.data.max_bricks, config.data.order)
    rows = all_rows(config.data, Path(config.base_dir), repair, config.plugins)
    build = build_dataset(rows, rules, config.data.splits, workers=config.data.workers)
    dataset = write_dataset(build, folder, fingerprint=fingerprint,
                            stability_checked=checker is not None)
    get_run_logger().info("training data: %s", dataset.summary_line())
    return dataset


def _sink(metrics: MetricsLog) -> Any:
    logger = get_run_logger()

    def log(record: dict[str, Any]) -> None:
        metrics(record)
        logger.info("%s", json.dumps(record, default=str))

    return log


@task(name="train-model", cache_policy=NO_CACHE, persist_result=False)
def train_model(config: TrainConfig, out: Path, resume: bool) -> TrainingResult:
    trainer = registry.create("trainer", config.trainer.name, config.trainer.params,
                              allow=config.plugins.allow, deny=config.plugins.deny)
    request = TrainingRequest(dataset_dir=str(out / DATA_DIR), output_dir=str(out),
                              inventory=config.data.inventory, resume=resume)
    result: TrainingResult = trainer.train(request, _sink(MetricsLog(out / "metrics.jsonl")))
    return result


def _check_resumable(config: TrainConfig, out: Path, resume: bool) -> None:
    """A folder's checkpoints belong to the config that made them."""
    saved = out / CONFIG_FILE
    if not resume:
        shutil.rmtree(out / "checkpoints", ignore_errors=True)
        (out / "metrics.jsonl").unlink(missing_ok=True)
    elif saved.exists() and (out / "checkpoints").is_dir():
        before = json.loads(saved.read_text(encoding="utf-8"))
        now = config.model_dump(mode="json")
        changed = [k for k in ("data", "trainer") if before.get(k) != now.get(k)]
        if changed:
            raise InputError(
                f"{out} holds checkpoints of another {' and '.join(changed)} config; use "
                "another out_dir, or --fresh to start over there")
    write_text_atomic(saved, json.dumps(config.model_dump(mode="json"), indent=1) + "\n")


def _generator_config(config: TrainConfig, result: TrainingResult, out: Path) -> Path:
    """A run config whose generator is the trained model, prompted as it was trained."""
    prompt = config.trainer.params.get("prompt", {})
    params = {"model": str(Path(result.model_dir).resolve()), **prompt}
    text = (f"# Written by p2p train: the model trained in {out.resolve()}.\n"
            f"# Use it with: p2p run \"a chair\" --config {out / GENERATOR_FILE}\n"
            + yaml.safe_dump({"generator": {"name": "brickgpt", "params": params}},
                             sort_keys=False))
    return write_text_atomic(out / GENERATOR_FILE, text)


def run_training(config: TrainConfig, out: Path, resume: bool = True) -> dict[str, Any]:
    start = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    _check_resumable(config, out, resume)
    dataset = prepare_data(config, out)
    result = train_model(config, out, resume)
    generator_file = _generator_config(config, result, out)
    summary = {
        "out_dir": str(out), "model_dir": result.model_dir,
        "generator_config": str(generator_file), "dataset": dataset.model_dump(mode="json"),
        "steps": result.steps, "epochs": result.epochs,
        "resumed_from_step": result.resumed_from_step,
        "train_loss_last": result.train_loss_last,
        "validation_loss_initial": result.validation_loss_initial,
        "validation_loss_final": result.validation_loss_final,
        "device": result.device, "time_s": time.perf_counter() - start,
    }
    create_markdown_artifact(key="p2p-training", markdown="\n".join([
        f"# p2p train: `{out}`", "", f"- data: {dataset.summary_line()}",
        f"- steps: {result.steps} ({result.epochs:.2f} epochs) on {result.device}",
        f"- validation loss: {result.validation_loss_initial} → {result.validation_loss_final}",
        f"- model: `{result.model_dir}`; generator config: `{generator_file}`",
    ]))
    return summary


@flow(name="p2p-train")
def p2p_train(config: dict[str, Any], out_dir: str | None = None,
              resume: bool = True) -> dict[str, Any]:
    """Train a generator on text-brick data; a rerun resumes from the latest checkpoint.

    Args:
        config: A p2p train config as a mapping: the content of its YAML (docs/learning.md).
        out_dir: Where checkpoints and metrics go; null for the config's out_dir.
        resume: Resume from the latest checkpoint in out_dir, where there is one.
    """
    parsed = TrainConfig.model_validate(config)
    out = Path(out_dir) if out_dir else resolve(parsed.out_dir, parsed.base_dir)
    return run_training(parsed, out, resume)
