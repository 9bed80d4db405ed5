"""p2p batch --resume DIR, --config and --set, and the report's keys, through the CLI."""

from __future__ import annotations

import csv
import json
import re
import shutil
from pathlib import Path

import pytest

from p2p_test_support import run_cli, structure_path

pytestmark = pytest.mark.slow

DESIGNS = ["apexmr_tower", "rlm_stack_1x1"]


def write_job(folder: Path) -> Path:
    (folder / "designs").mkdir()
    items: list[dict[str, object]] = []
    for name in DESIGNS:
        shutil.copy(structure_path(name), folder / "designs" / f"{name}.json")
        items.append({"id": name, "design": f"designs/{name}.json"})
    items.append({"id": "seeded", "design": "designs/apexmr_tower.json", "seed": 2})
    (folder / "designs" / "broken.txt").write_text("2x4 (0,0,0)\n2x4 (0,0\n")
    items.append({"id": "broken", "design": "designs/broken.txt"})
    job = {"concurrency": 2, "config": {"sequencer": None}, "items": items}
    (folder / "job.yaml").write_text(json.dumps(job))
    (folder / "cli.yaml").write_text("renderer: null\n")
    return folder / "job.yaml"


def summaries(batch: Path) -> dict[str, dict[str, object]]:
    return {p.parent.name: json.loads(p.read_text()) for p in batch.glob("*/summary.json")}


def progress_artifact(key: str):  # type: ignore[no-untyped-def]
    import asyncio

    from prefect.client.orchestration import get_client
    from prefect.client.schemas.filters import ArtifactFilter, ArtifactFilterKey
    from prefect.client.schemas.sorting import ArtifactSort

    async def read():  # type: ignore[no-untyped-def]
        async with get_client() as client:
            found = await client.read_artifacts(
                artifact_filter=ArtifactFilter(key=ArtifactFilterKey(any_=[key])),
                sort=ArtifactSort.CREATED_DESC, limit=1)
            return found[0]

    return asyncio.run(read())


def mtimes(batch: Path) -> dict[str, int]:
    return {p.parent.name: p.stat().st_mtime_ns for p in batch.glob("*/summary.json")}


def test_resume_runs_the_missing_items_and_a_finished_batch_runs_nothing(prefect_api_url,
                                                                          tmp_path):
    job = write_job(tmp_path)
    batch = tmp_path / "batch"
    args = ["batch", job, "--resume", batch, "--config", tmp_path / "cli.yaml",
            "--set", "run.seed=5"]
    env = {"PREFECT_API_URL": prefect_api_url}

    first = run_cli(*args, env=env)  # no --json: progress on stderr, the report in the folder
    assert first.code == 1, first.stderr
    progress = [line for line in first.stderr.splitlines() if line.startswith("[p2p] batch")]
    assert len(progress) == 4 and progress[-1].startswith("[p2p] batch 4/4 done, 1 failed")
    assert "broken: failed" in first.stdout
    report = json.loads((batch / "batch.json").read_text())
    rows = {r["id"]: r for r in report["items"]}
    assert report["skipped"] == [] and rows["broken"]["status"] == "failed"
    assert all(re.fullmatch(r".+:\d+", r["worker"]) and r["retries"] == 0
               for r in rows.values())
    assert all(r["run_dir"] == r["id"] for r in rows.values())  # relative to the batch
    done = summaries(batch)
    assert done["apexmr_tower"]["seed"] == 5 and done["seeded"]["seed"] == 2  # --set, seed:
    assert done["apexmr_tower"]["stable"] is True  # the job's config ran no sequencer...
    assert not (batch / "apexmr_tower" / "best-heatmap.png").exists()  # ...--config no renderer
    with (batch / "batch.csv").open() as handle:
        assert {r["id"]: r["worker"] for r in csv.DictReader(handle)}.keys() == rows.keys()
    stamps = mtimes(batch)
    bar = progress_artifact("p2p-batch-progress")  # Prefect's bar, as the UI shows it
    assert bar.data == 100.0 and bar.description.startswith("4/4 done, 1 failed")

    (tmp_path / "designs" / "broken.txt").write_text("2x4 (0,0,0)\n2x4 (0,0,1)\n")  # fixed
    second = run_cli(*args, "--json", env=env)
    assert second.code == 0, second.stderr
    resumed = second.json()
    assert resumed["skipped"] == [*DESIGNS, "seeded"] and resumed["failed"] == 0
    assert resumed["items"][:3] == report["items"][:3]  # taken as they were
    assert mtimes(batch) == {**stamps, "broken": mtimes(batch)["broken"]}

    stamps = mtimes(batch)
    third = run_cli(*args, "--json", env=env)
    assert third.code == 0, third.stderr
    finished = third.json()
    assert finished["items"] == resumed["items"]  # the same report...
    assert finished["skipped"] == [*DESIGNS, "seeded", "broken"]
    assert mtimes(batch) == stamps  # ...and nothing ran


@pytest.mark.parametrize(("extra", "named"), [
    (["--set", "run.heads=0"], "--set run.heads=0: run.heads"),
    (["--set", "generator.name=nosuch"], "no p2p.generators plugin named 'nosuch'"),
    (["--config", "missing.yaml"], "missing.yaml"),
    (["--resume", "job.yaml"], "--resume"),
])
def test_a_bad_command_line_layer_is_refused_before_any_item_runs(tmp_path, extra, named):
    job = {"items": [{"id": "mug", "prompt": "a small mug"}]}
    (tmp_path / "job.yaml").write_text(json.dumps(job))
    result = run_cli("batch", "job.yaml", "--out", "out", *extra, cwd=tmp_path)
    assert result.code == 2 and result.stdout == "", result.stderr
    assert result.stderr.count("\n") == 1 and named in result.stderr
    assert not (tmp_path / "out").exists()
