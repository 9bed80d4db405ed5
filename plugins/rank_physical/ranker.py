"""PhysicalRanker: the offline default ranker, from what can be measured without model weights.

For each candidate ``c`` and each term ``k`` in [0, 1] (see :mod:`.terms`)::

    score(c) = sum_k w_k * t_k(c) / sum_k w_k  -  (1 if require_stable and c is unstable)

over the terms every candidate has: ``confidence`` and ``category`` drop out of the whole set
when any candidate lacks them, so all candidates are compared on the same terms. The penalty
puts every unstable candidate after every stable one. Ties keep the generation order.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any, ClassVar

from pydantic import BaseModel, ConfigDict, Field

from p2p_core import registry
from p2p_core.artifacts import Candidate, Ranking, StabilityReport
from p2p_core.artifacts.ranking import RankedCandidate
from p2p_core.config import P2PConfig, PluginChoice
from p2p_core.errors import PluginNotFoundError, StageError
from p2p_core.protocols import StabilityChecker
from p2p_plugins.rank_physical import terms as t


class Weights(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    stability_margin: float = Field(default=0.35, ge=0)
    confidence: float = Field(default=0.2, ge=0)
    category: float = Field(default=0.15, ge=0)
    bricks: float = Field(default=0.1, ge=0)
    symmetry: float = Field(default=0.1, ge=0)
    compactness: float = Field(default=0.1, ge=0)


class PhysicalParams(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    stability: str | None = Field(
        default=None, description="p2p.stability plugin for the margin; null: the run's own "
        "stability checker (the config's stability stage, handed over when the run builds the "
        "ranker)")
    stability_params: dict[str, Any] = Field(
        default_factory=dict, description="params of the `stability` plugin named here")
    weights: Weights = Weights()
    require_stable: bool = Field(default=True, description="rank unstable candidates last")


class PhysicalRanker:
    """``p2p.rankers`` ``physical``: see the module docstring for the formula."""

    name = "physical"
    Params: ClassVar[type[PhysicalParams]] = PhysicalParams

    def __init__(
        self, params: PhysicalParams | None = None, *, stability: StabilityChecker | None = None
    ):
        self.params = params or PhysicalParams()
        # a checker named in the ranker's own params wins over the run's
        self._stability = stability if self.params.stability is None else None

    @property
    def stability(self) -> StabilityChecker:
        """The plugin named in params, else the run's checker, else (a ranker built on its
        own) the configuration's default stability plugin, built on first use."""
        if self._stability is None:
            choice = self._own_choice()
            try:
                self._stability = registry.create("stability", choice.name, choice.params)
            except (ImportError, AttributeError) as exc:
                raise PluginNotFoundError(
                    f"ranker physical: stability plugin {choice.name!r} cannot be "
                    f"loaded ({exc})"
                ) from None
        return self._stability

    def _own_choice(self) -> PluginChoice:
        if self.params.stability is not None:
            return PluginChoice(name=self.params.stability, params=self.params.stability_params)
        default = P2PConfig().stability
        assert default is not None  # the built-in config always names one
        return default

    def rank(self, prompt: str, candidates: Sequence[Candidate]) -> Ranking:
        start = time.perf_counter()
        reports = [self._check(c) for c in candidates]
        table = self.term_table(prompt, candidates, reports)
        weights = self.params.weights.model_dump()
        entries = []
        for index, (row, report) in enumerate(zip(table, reports, strict=True)):
            used = {k: v for k, v in row.items() if k in weights}
            total = sum(weights[k] for k in used)
            score = sum(weights[k] * v for k, v in used.items()) / total if total else 0.0
            row["stable"] = 1.0 if report is not None and report.stable else 0.0
            penalty = -1.0 if self.params.require_stable and not row["stable"] else 0.0
            row["unstable_penalty"] = penalty
            entries.append(RankedCandidate(candidate=index, score=score + penalty, terms=row))
        entries.sort(key=lambda e: -e.score)
        return Ranking(
            ranker=self.name, prompt=prompt, entries=tuple(entries),
            params=self.params.model_dump(mode="json"), time_s=time.perf_counter() - start,
        )

    def term_table(
        self,
        prompt: str,
        candidates: Sequence[Candidate],
        reports: Sequence[StabilityReport | None],
    ) -> list[dict[str, float]]:
        """Per candidate, every term the score uses (optional terms only where all have it)."""
        confidence = [t.confidence_term(c.confidence) for c in candidates]
        category = [t.category_term(prompt, t.recorded_category(c)) for c in candidates]
        bricks = t.brick_count_terms([c.design for c in candidates])
        rows = []
        for k, candidate in enumerate(candidates):
            report = reports[k]
            row = {
                "stability_margin": t.stability_margin(report.scores) if report else 0.0,
                "bricks": bricks[k],
                "symmetry": t.symmetry_term(candidate.design),
                "compactness": t.compactness_term(candidate.design),
            }
            if all(v is not None for v in confidence):
                row["confidence"] = float(confidence[k] or 0.0)
            if all(v is not None for v in category):
                row["category"] = float(category[k] or 0.0)
            rows.append(row)
        return rows

    def _check(self, candidate: Candidate) -> StabilityReport | None:
        """The candidate's stability; None for an empty design (nothing stands, nothing fails)."""
        if not candidate.design.bricks:
            return None
        report = self.stability.check(candidate.design)
        if len(report.scores) != len(candidate.design.bricks):
            raise StageError(
                f"stability plugin {self.stability.name!r} gave "
                f"{len(report.scores)} scores for {len(candidate.design.bricks)} bricks",
                stage="ranker", plugin=self.name,
            )
        return report
