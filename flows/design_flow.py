"""The ``plan-design`` flow: a design the user brings → stability, sequence, plan, twin."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from prefect import flow

from p2p_core.artifacts import RunSummary
from p2p_core.atomic import sweep_stale_temp_files
from p2p_core.batch_resume import file_sha256
from p2p_core.config import P2PConfig, build_config
from p2p_core.formats import load_design
from p2p_core.runs import RunFolder, new_run_dir
from p2p_flows import tasks
from p2p_flows.chain import run_chain
from p2p_flows.prompt_flow import flow_run_id
from p2p_flows.stages import Stages


def run_design(config: P2PConfig, design_file: Path, run_dir: Path) -> RunSummary:
    design = load_design(design_file, inventory=config.inventory).design
    digest = file_sha256(design_file)  # what a batch resume compares, not the path
    sweep_stale_temp_files(run_dir)  # what a killed run into this folder left half-written
    folder = RunFolder(run_dir)
    folder.design("best", design, "best")
    stages = Stages(config)
    chain = run_chain(stages, design, folder, prefix="")
    report = chain.artifacts.get("stability")
    if report is not None and stages.enabled("renderer"):
        scores = tuple(getattr(report, "scores", ()))
        folder.binary("best.heatmap", "best-heatmap.png", tasks.render(stages, design, scores))
    times = dict(chain.times_s)
    times["total"] = sum(times.values())
    summary = RunSummary(
        run_dir=str(run_dir), design_file=str(design_file), design_sha256=digest,
        seed=config.run.seed,
        config_hash=config.fingerprint(), status="completed", best=0,
        stable=chain.stable, buildable=chain.buildable, simulated=chain.simulated,
        repaired=chain.repaired, files=folder.files, times_s=times,
        error=f"{chain.failed_stage}: {chain.reason}" if chain.failed_stage else None,
    )
    summary.save(run_dir / "summary.json")
    return summary


@flow(name="plan-design")
def plan_design(
    design_file: str,
    config: dict[str, Any] | None = None,
    out_dir: str = "runs",
    run_dir: str | None = None,
) -> dict[str, Any]:
    """Plan a design file (.txt, .ldr, .mpd, .json) for the robot cell.

    Args:
        design_file: The design: a path on the machine that runs the flow (a worker).
        config: A p2p config as a mapping: the content of a YAML such as
            configs/default.yaml (docs/config.md); empty or null for the defaults.
        out_dir: The folder the run folder is made in (runs/<timestamp>-<name>/).
        run_dir: The exact run folder instead; a folder of an earlier run is reused.
    """
    path = Path(design_file)
    target = Path(run_dir) if run_dir else new_run_dir(Path(out_dir), path.stem)
    target.mkdir(parents=True, exist_ok=True)
    summary = run_design(build_config(config or {}), path, target)
    summary = summary.model_copy(update={"flow_run_id": flow_run_id()})
    summary.save(target / "summary.json")
    return summary.model_dump(mode="json")
