"""The ``prompt-to-product`` flow: K heads → rank → the first candidate that a robot can build.

Wiring only. When the best-ranked candidate fails a later stage, the next-ranked one is tried
and the summary records why each was passed over.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from prefect import flow
from prefect.artifacts import create_markdown_artifact, create_table_artifact
from prefect.futures import PrefectFuture, as_completed
from prefect.task_runners import ThreadPoolTaskRunner

from p2p_core.artifacts import Candidate, RunSummary
from p2p_core.artifacts.run import Fallback
from p2p_core.atomic import sweep_stale_temp_files
from p2p_core.chain_order import verified_first
from p2p_core.config import P2PConfig
from p2p_core.generation.prompt import validate_prompt
from p2p_core.run_folder import candidate_prefix
from p2p_core.runs import RunFolder, new_run_dir
from p2p_core.stage_table import spec
from p2p_flows import tasks
from p2p_flows.chain import ChainResult, run_chain
from p2p_flows.progress import Attempt, ended, heads_done, started
from p2p_flows.stages import Stages
from p2p_flows.thumbnails import thumbnail_data_uri

RANKING = spec("ranker")  # the ranking's role and file in the run folder


def _gather_heads(futures: list[PrefectFuture[Candidate]]) -> tuple[list[Candidate], list[str]]:
    candidates, errors = [], []
    for head, future in enumerate(futures):
        try:
            candidates.append(future.result())
        except Exception as exc:  # one failing head never fails the others
            errors.append(f"head {head}: {exc.__class__.__name__}: {exc}")
    return candidates, errors


def _publish(summary: RunSummary, candidates: list[Candidate], scores: dict[int, float]) -> None:
    rows = [
        {"candidate": i, "seed": c.seed, "generator": c.generator,
         "bricks": len(c.design.bricks), "stable": c.stable, "score": scores.get(i)}
        for i, c in enumerate(candidates)
    ]
    create_table_artifact(key="p2p-candidates", table=rows, description="Generated candidates")
    lines = [
        f"# p2p run: {summary.prompt}", "",
        f"- status: **{summary.status}**, buildable: **{summary.buildable}**",
        f"- best candidate: {summary.best}", f"- run folder: `{summary.run_dir}`",
    ]
    lines += [f"- fallback from candidate {f.candidate} at {f.stage}: {f.reason}"
              for f in summary.fallbacks]
    lines += ["", "| stage | seconds |", "|---|---|"]
    lines += [f"| {k} | {v:.2f} |" for k, v in summary.times_s.items()]
    create_markdown_artifact(key="p2p-run-summary", markdown="\n".join(lines))


def _best_heatmap(stages: Stages, folder: RunFolder, chain: ChainResult) -> None:
    report = chain.artifacts.get("stability")
    if report is None or not stages.enabled("renderer"):
        return
    scores = tuple(getattr(report, "scores", ()))
    folder.binary("best.heatmap", "best-heatmap.png",
                  tasks.named(tasks.render, "best-heatmap")(stages, chain.design, scores))


def run_prompt(config: P2PConfig, prompt: str, run_dir: Path) -> RunSummary:
    prompt = validate_prompt(prompt, config.run.max_prompt_chars)
    sweep_stale_temp_files(run_dir)  # what a killed run into this folder left half-written
    stages = Stages(config)
    folder = RunFolder(run_dir)
    times: dict[str, float] = {}
    start = time.perf_counter()
    heads = config.run.heads
    started("generate", total=heads)
    with stages.head_workers(heads):
        futures = [
            tasks.named(tasks.generate, f"head-{head}").submit(stages, prompt,
                                                              config.run.seed + head)
            for head in range(heads)
        ]
        for done, _ in enumerate(as_completed(futures), start=1):
            heads_done(done, heads)
        candidates, head_errors = _gather_heads(futures)
    times["generate"] = time.perf_counter() - start
    ended("generate", f"{len(candidates)} of {heads} heads gave a design",
          times["generate"], failed=not candidates)
    renders: dict[int, str] = {}
    thumbnails: dict[int, str] = {}
    start = time.perf_counter()
    if candidates:
        started("rank")
    pictures = (
        [tasks.named(tasks.render, f"candidate{i}").submit(stages, c.design)
         for i, c in enumerate(candidates)]
        if stages.enabled("renderer") else []
    )
    for index, candidate in enumerate(candidates):
        folder.design(f"candidate{index}", candidate.design, f"candidates/{index}")
        folder.artifact(f"candidate{index}", candidate, f"candidates/{index}.candidate.json")
        if pictures:
            picture = pictures[index].result()
            folder.binary(f"candidate{index}.png", f"candidates/{index}.png", picture)
            renders[index] = f"candidates/{index}.png"
            thumbnails[index] = thumbnail_data_uri(picture)
    if not candidates:
        raise_all = "; ".join(head_errors)
        summary = RunSummary(run_dir=str(run_dir), prompt=prompt, seed=config.run.seed,
                             config_hash=config.fingerprint(), status="failed",
                             error=f"every head failed: {raise_all}", times_s=times,
                             files=folder.files)
        summary.save(run_dir / "summary.json")
        return summary
    order, scores = list(range(len(candidates))), {}
    if stages.enabled("ranker"):
        ranked_at = time.perf_counter()
        ranking = tasks.rank(stages, prompt, candidates).with_renders(renders)
        times["rank"] = time.perf_counter() - ranked_at
        folder.artifact(RANKING.role, ranking, RANKING.file or "")
        # the pictures inline: the Prefect UI cannot reach the run folder's files
        create_markdown_artifact(key="p2p-ranking",
                                 markdown=ranking.to_markdown(image_urls=thumbnails))
        order = [e.candidate for e in ranking.entries]
        scores = {e.candidate: e.score for e in ranking.entries}
    ended("rank", f"best first: {order}", time.perf_counter() - start)  # pictures too
    order = verified_first(order, candidates)
    fallbacks: list[Fallback] = []
    chains = {}
    tried = order[: config.run.max_candidates_tried]
    for n, index in enumerate(tried, start=1):
        chain = chains[index] = run_chain(stages, candidates[index].design, folder,
                                          prefix=candidate_prefix(index),
                                          given=candidates[index].build_order,
                                          attempt=Attempt(index, n, len(tried)))
        for stage, seconds in chain.times_s.items():
            times[stage] = times.get(stage, 0.0) + seconds
        if chain.failed_stage is None:
            break
        fallbacks.append(Fallback(candidate=index, stage=chain.failed_stage, reason=chain.reason))
    passed = [i for i, c in chains.items() if c.failed_stage is None]
    best = passed[0] if passed else order[0]
    folder.design("best", chains[best].design, "best")
    _best_heatmap(stages, folder, chains[best])
    times["total"] = sum(v for k, v in times.items() if k != "total")
    summary = RunSummary(
        run_dir=str(run_dir), prompt=prompt, seed=config.run.seed,
        config_hash=config.fingerprint(), status="completed", best=best,
        stable=chains[best].stable, buildable=chains[best].buildable,
        simulated=chains[best].simulated, repaired=chains[best].repaired,
        files=folder.files, times_s=times, fallbacks=tuple(fallbacks),
        error="; ".join(head_errors) or None,
    )
    summary.save(run_dir / "summary.json")
    _publish(summary, candidates, scores)
    return summary


@flow(name="prompt-to-product", task_runner=ThreadPoolTaskRunner(max_workers=4))  # type: ignore[arg-type]
def prompt_to_product(
    prompt: str,
    config: dict[str, Any] | None = None,
    out_dir: str = "runs",
    run_dir: str | None = None,
) -> dict[str, Any]:
    """Prompt to product: designs for a sentence, ranked, and the best a robot can build.

    Args:
        prompt: What to build, in words, e.g. "a small table" (at most run.max_prompt_chars).
        config: A p2p config as a mapping: the content of a YAML such as
            configs/default.yaml (docs/config.md); empty or null for the defaults.
        out_dir: The folder the run folder is made in (runs/<timestamp>-<slug>/).
        run_dir: The exact run folder instead; a folder of an earlier run is reused.
    """
    from p2p_core.config import build_config

    effective = build_config(config or {})
    target = Path(run_dir) if run_dir else new_run_dir(Path(out_dir), prompt)
    target.mkdir(parents=True, exist_ok=True)
    summary = run_prompt(effective, prompt, target)
    summary = summary.model_copy(update={"flow_run_id": flow_run_id()})
    summary.save(target / "summary.json")
    return summary.model_dump(mode="json")


def flow_run_id() -> str | None:
    from prefect.runtime import flow_run

    run_id = flow_run.get_id()
    return str(run_id) if run_id else None
