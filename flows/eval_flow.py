"""The ``p2p-eval`` flow: generators x K heads over a prompt set → the evaluation table.

Wiring only: each prompt's heads are the ``generate`` task, ranking the ``rank`` task, and
each candidate goes through :func:`p2p_flows.chain.run_chain` (stability → sequence →
allocation → ...) until one passes, as in the prompt flow. The K values of one generator
share their work: head ``k`` and its chain result are computed once and reused by every
K > k, so K = 8 sees exactly what K = 1 saw, and more. Definitions of every column:
:mod:`p2p_core.learning.evaluation`.
"""

from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from prefect import flow
from prefect.artifacts import create_markdown_artifact, create_table_artifact
from prefect.task_runners import ThreadPoolTaskRunner

from p2p_core import registry
from p2p_core.artifacts import Candidate
from p2p_core.atomic import write_bytes_atomic, write_text_atomic
from p2p_core.config import P2PConfig, build_config, read_yaml
from p2p_core.errors import ConfigError
from p2p_core.learning.config import EvalConfig, EvalGenerator, resolve
from p2p_core.learning.evaluation import (
    EvalReport,
    PromptOutcome,
    summarize,
    to_csv,
    to_markdown,
)
from p2p_core.run_folder import candidate_prefix
from p2p_core.runs import RunFolder, slugify
from p2p_core.stage_table import CHAIN
from p2p_core.validation import design_problems
from p2p_flows import tasks
from p2p_flows.chain import ChainResult, run_chain
from p2p_flows.eval_plot import plot_png
from p2p_flows.stages import STAGE_ORDER, Stages

# The chain's artifact of each stage that can make a design robot-buildable.
STAGE_ARTIFACT = {stage.name: stage.step for stage in CHAIN[1:]}


def row_config(config: EvalConfig, entry: EvalGenerator) -> tuple[P2PConfig, dict[str, str]]:
    """The run config of one table row, and what it leaves unevaluated (stage -> why).

    A configured stage whose plugin is not installed is switched off (the chain ends
    before it) and named; it never counts as a pass.
    """
    if isinstance(config.config, str):
        data = read_yaml(resolve(config.config, config.base_dir))
    else:
        data = dict(config.config or {})
    data["generator"] = entry.generator.model_dump(mode="json")
    overrides = [f"{key}={json.dumps(value)}" for key, value in entry.set.items()]
    run = build_config(data, overrides=overrides, source=f"generators[{entry.label}]")
    missing: dict[str, str] = {}
    off: dict[str, None] = {}
    for stage in STAGE_ORDER[1:]:
        choice = getattr(run, stage)
        if choice is not None and choice.name not in {p.name for p in registry.installed(stage)}:
            off[stage] = None
            missing[stage] = f"{choice.name!r} is not installed"
    for stage in config.buildable_stages:
        if getattr(run, stage) is None and stage not in missing:
            missing[stage] = "not configured"
    return run.model_copy(update=off), missing


@dataclass
class _Tried:
    chain: ChainResult | None
    error: str | None

    @property
    def passed(self) -> bool:
        return self.chain is not None and self.chain.failed_stage is None

    @property
    def seconds(self) -> float:
        return sum(self.chain.times_s.values()) if self.chain is not None else 0.0


@dataclass
class _PromptRun:
    """One prompt under one generator: its heads, and the chain of each, computed once."""

    stages: Stages
    label: str
    prompt: str
    folder: RunFolder
    buildable_stages: tuple[str, ...] | None  # None: robot-buildable is not evaluated
    clip: Any
    candidates: dict[int, Candidate] = field(default_factory=dict)
    errors: dict[int, str] = field(default_factory=dict)
    tried: dict[int, _Tried] = field(default_factory=dict)
    clips: dict[int, float] = field(default_factory=dict)

    def generate(self, heads: int) -> None:
        seed = self.stages.config.run.seed
        with self.stages.head_workers(heads):
            futures = {k: tasks.generate.submit(self.stages, self.prompt, seed + k)
                       for k in range(heads)}
            for k, future in futures.items():
                try:
                    self.candidates[k] = future.result()
                    self.folder.design(f"candidate{k}", self.candidates[k].design,
                                       f"candidates/{k}")
                except Exception as exc:  # one failing head never fails the others
                    self.errors[k] = f"head {k}: {exc.__class__.__name__}: {exc}"

    def chain(self, k: int) -> _Tried:
        if k not in self.tried:
            try:
                candidate = self.candidates[k]
                result = run_chain(self.stages, candidate.design, self.folder,
                                   prefix=candidate_prefix(k), given=candidate.build_order)
                self.tried[k] = _Tried(result, None)
            except Exception as exc:  # a crashing stage fails this candidate, visibly
                self.tried[k] = _Tried(None, f"candidate {k}: {exc.__class__.__name__}: {exc}")
        return self.tried[k]

    def clip_score(self, k: int) -> float | None:
        if self.clip is None:
            return None
        if k not in self.clips:
            ranking = self.clip.rank(self.prompt, [self.candidates[k]])
            term = ranking.entries[0].terms.get("clip")
            if term is None:
                raise ConfigError(f"clip: ranker {self.clip.name!r} gives no 'clip' term")
            self.clips[k] = 100.0 * term
        return self.clips[k]

    def order(self, heads: list[int]) -> tuple[list[int], float]:
        """The heads in ranked order (generation order without a ranker), rank seconds."""
        if len(heads) < 2 or not self.stages.enabled("ranker"):
            return heads, 0.0
        ranking = tasks.rank(self.stages, self.prompt, [self.candidates[k] for k in heads])
        return [heads[e.candidate] for e in ranking.entries], ranking.time_s

    def outcome(self, heads: int) -> PromptOutcome:
        present = [k for k in range(heads) if k in self.candidates]
        errors = tuple(self.errors[k] for k in range(heads) if k in self.errors)
        if not present:
            return PromptOutcome(self.label, heads, self.prompt, False,
                                 False if self.stages.enabled("stability") else None,
                                 None if self.buildable_stages is None else False, 0.0, None,
                                 0.0, 0.0, None, 0, "generate", "every head failed", errors)
        order, rank_s = self.order(present)
        chosen, seconds = order[0], rank_s
        for k in order:
            tried = self.chain(k)
            seconds += tried.seconds
            if tried.passed:
                chosen = k
                break
        return self._outcome(heads, present, chosen, seconds, errors)

    def _outcome(self, heads: int, present: list[int], chosen: int, seconds: float,
                 errors: tuple[str, ...]) -> PromptOutcome:
        candidate, tried = self.candidates[chosen], self.tried[chosen]
        design = candidate.design
        chain = tried.chain
        stable = None
        if self.stages.enabled("stability"):
            stable = bool(chain is not None and chain.stable)
        buildable = None
        if self.buildable_stages is not None:
            buildable = bool(tried.passed and chain is not None and all(
                STAGE_ARTIFACT[s] in chain.artifacts for s in self.buildable_stages))
        generate_s = sum(self.candidates[k].wall_time_s for k in present)
        return PromptOutcome(
            generator=self.label, heads=heads, prompt=self.prompt,
            valid=bool(design.bricks) and not design_problems(
                design, self.stages.config.inventory, self.stages.config.run.world),
            stable=stable, buildable=buildable,
            rollbacks=sum(self.candidates[k].rollbacks for k in present) / len(present),
            clip=self.clip_score(chosen), time_s=generate_s + seconds,
            generate_s_per_head=generate_s / len(present), chosen_seed=candidate.seed,
            n_bricks=len(design.bricks),
            failed_stage=None if tried.passed else (chain.failed_stage if chain else "error"),
            reason=tried.error or (chain.reason if chain else ""),
            errors=errors + ((tried.error,) if tried.error else ()),
        )


def _publish(out: Path, rows_md: str, report: EvalReport) -> None:
    create_markdown_artifact(key="p2p-eval", markdown=f"# p2p eval: `{out}`\n\n{rows_md}")
    create_table_artifact(key="p2p-eval-table",
                          table=[r.model_dump(mode="json") for r in report.rows])


def run_eval(config: EvalConfig, out: Path) -> EvalReport:
    start = time.perf_counter()
    prompts = config.prompt_list()
    clip = (registry.create("ranker", config.clip.name, config.clip.params)
            if config.clip is not None else None)
    outcomes: list[PromptOutcome] = []
    not_evaluated: dict[str, str] = {}
    for entry in config.generators:
        run, missing = row_config(config, entry)
        not_evaluated.update({f"{entry.label}: {stage}": why for stage, why in missing.items()})
        stages = Stages(run)
        stages.plugin("generator")  # an unknown generator fails before any work
        buildable = None if set(missing) & set(config.buildable_stages) else tuple(
            config.buildable_stages)
        for number, prompt in enumerate(prompts):
            folder = RunFolder(out / "designs" / slugify(entry.label)
                               / f"{number:03d}-{slugify(prompt)}")
            item = _PromptRun(stages, entry.label, prompt, folder, buildable, clip)
            item.generate(max(config.heads))
            outcomes.extend(item.outcome(k) for k in sorted(config.heads))
    return _write(config, out, prompts, outcomes, not_evaluated, time.perf_counter() - start)


def _write(config: EvalConfig, out: Path, prompts: list[str], outcomes: list[PromptOutcome],
           not_evaluated: dict[str, str], seconds: float) -> EvalReport:
    rows = summarize(outcomes)
    markdown = to_markdown(rows)
    files = {"csv": "eval.csv", "markdown": "eval.md", "json": "eval.json", "plot": "eval.png",
             "outcomes": "outcomes.jsonl"}
    write_text_atomic(out / files["csv"], to_csv(rows))
    notes = "".join(f"- not evaluated: {k} ({v})\n" for k, v in not_evaluated.items())
    write_text_atomic(out / files["markdown"], markdown + ("\n" + notes if notes else ""))
    write_bytes_atomic(out / files["plot"], plot_png(rows))
    write_text_atomic(out / files["outcomes"], "".join(
        json.dumps(dataclasses.asdict(o)) + "\n" for o in outcomes))
    report = EvalReport(
        rows=tuple(rows), outcomes=tuple(dataclasses.asdict(o)
                                         for o in outcomes),
        not_evaluated=not_evaluated, buildable_stages=tuple(config.buildable_stages),
        prompts=tuple(prompts), files=files, time_s=seconds,
    )
    report.save(out / files["json"])
    _publish(out, markdown, report)
    return report


@flow(name="p2p-eval", task_runner=ThreadPoolTaskRunner(max_workers=4))
def p2p_eval(config: dict[str, Any], out_dir: str) -> dict[str, Any]:
    """Evaluate generators on a prompt set, through the whole chain.

    Args:
        config: A p2p eval config as a mapping: the content of its YAML (docs/learning.md).
        out_dir: Where the evaluation's runs, table and plot go.
    """
    parsed = EvalConfig.model_validate(config)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return run_eval(parsed, out).model_dump(mode="json")
