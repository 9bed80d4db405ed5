"""The ``brickgpt`` generator: the published BrickGPT inference over any HF causal LM.

One call of :meth:`BrickGPTGenerator.generate` is one head: build the prompt, decode bricks
with the grammar mask and rejection sampling, check stability through the injected checker,
cut before the first failing brick and regenerate from there, at most
``max_regenerations`` times. The model is loaded on first use and shared by the heads of
this instance; each head has its own KV cache and its own seeded random generator.
"""

from __future__ import annotations

import random
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from p2p_core.artifacts import AssemblySequence, Candidate, StabilityReport
from p2p_core.bricks import Brick, BrickDesign, Inventory, WorldSize
from p2p_core.errors import InputError, StageError
from p2p_core.protocols import GenerationConstraints, Sequencer
from p2p_core.repair.buildability import (
    checking_sequencer,
    find_order,
    order_or_repair,
    with_build_order,
)
from p2p_core.repair.search import targets_of
from p2p_core.search_clock import search_seconds
from p2p_core.validation import design_problems
from p2p_plugins.gen_brickgpt.decoding import BrickDecoder, DecodingSettings, PassEnd
from p2p_plugins.gen_brickgpt.grammar import BrickGrammar
from p2p_plugins.gen_brickgpt.masks import TokenMasks
from p2p_plugins.gen_brickgpt.params import BrickGPTParams
from p2p_plugins.gen_brickgpt.prompt import prompt_token_ids, user_message
from p2p_plugins.gen_brickgpt.rollback import Cut, cut_to_stable_prefix
from p2p_plugins.gen_brickgpt.sampler import SamplingSettings
from p2p_plugins.gen_brickgpt.vocabulary import eos_token_ids, token_texts

if TYPE_CHECKING:
    from p2p_plugins.gen_brickgpt.loading import LoadedModel


class _Vocabulary:
    """What decoding needs of a tokenizer, computed once per model."""

    def __init__(self, loaded: LoadedModel):
        self.texts = token_texts(loaded.tokenizer)
        self.eos_ids = eos_token_ids(
            loaded.tokenizer, getattr(loaded.model, "generation_config", None)
        )
        if not self.eos_ids:
            raise InputError(f"the tokenizer of {loaded.description} has no EOS token")
        config = getattr(loaded.model, "config", None)
        self.max_length: int | None = getattr(config, "max_position_embeddings", None)


@dataclass
class _Head:
    """One head's decoding and what its checks found so far."""

    decoder: BrickDecoder
    check: Callable[[tuple[Brick, ...]], StabilityReport]
    end: PassEnd
    report: StabilityReport
    regenerations: int = 0
    cuts: list[Cut] = field(default_factory=list)
    resampled: list[Cut] = field(default_factory=list)
    order: AssemblySequence | None = None


class BrickGPTGenerator:
    name = "brickgpt"
    Params = BrickGPTParams

    def __init__(self, params: BrickGPTParams | None = None, *, loaded: LoadedModel | None = None):
        """``loaded`` replaces loading from ``params.model`` (tests, or a model already in
        memory)."""
        self.params = params or BrickGPTParams()
        self._loaded = loaded
        self._vocabulary: _Vocabulary | None = None
        self._masks: dict[tuple[int, int, int, int], TokenMasks] = {}
        self._lock = threading.Lock()

    # -- the Generator protocol -----------------------------------------------------------

    def generate(self, prompt: str, seed: int, constraints: GenerationConstraints) -> Candidate:
        if not prompt.strip():
            raise InputError("the prompt is empty")
        started = time.perf_counter()
        deadline = search_seconds() + self.params.buildability_budget_s
        loaded, vocabulary = self._model()
        inventory, world = constraints.inventory, constraints.world
        decoder = self._decoder(loaded, vocabulary, prompt, seed, inventory, world)

        def check(bricks: tuple[Brick, ...]) -> StabilityReport:
            return constraints.stability.check(BrickDesign(bricks=bricks, world=world))

        end = decoder.run()
        head = _Head(decoder, check, end, check(decoder.bricks))
        self._until_stable(head)
        sequencer = checking_sequencer(self.params, constraints)
        if sequencer is not None:
            self._resample_unbuildable(head, sequencer, constraints, seed, deadline)
        candidate = self._candidate(prompt, seed, loaded, head, world,
                                    time.perf_counter() - started)
        if sequencer is None or not head.report.stable or not decoder.placed:
            return candidate
        repair = order_or_repair(candidate.design, self.params, constraints, seed, deadline,
                                 f"{self.name}-buildability", known=head.order)
        assert repair is not None  # a sequencer is configured and the design has bricks
        candidate = with_build_order(candidate, repair, resampled=len(head.resampled))
        return candidate.model_copy(update={"wall_time_s": time.perf_counter() - started})

    def _until_stable(self, head: _Head) -> None:
        """The published rollback: cut before the first failing brick and regenerate, until
        the design stands or ``max_regenerations`` is spent (counted over the whole head)."""
        decoder = head.decoder
        while _should_regenerate(head.report, head.end, head.regenerations, self.params,
                                 decoder):
            head.regenerations += 1
            kept, new_cuts, _ = cut_to_stable_prefix(
                decoder.bricks, head.report, head.check, regeneration=head.regenerations
            )
            head.cuts.extend(new_cuts)
            decoder.cut(kept)
            head.end = decoder.run()
            head.report = head.check(decoder.bricks)

    def _resample_unbuildable(self, head: _Head, sequencer: Sequencer,
                              constraints: GenerationConstraints, seed: int,
                              deadline: float) -> None:
        """Reject the first brick the cell cannot place and let the model resample from
        there (then make it stand again), as the published method does for collisions."""
        decoder = head.decoder
        while head.report.stable and decoder.placed:
            design = BrickDesign(bricks=decoder.bricks, world=decoder.world)
            head.order = find_order(sequencer, design, constraints, seed)
            cut = self._buildability_cut(head.order, decoder, head.resampled, deadline)
            if cut is None:
                return
            head.resampled.append(cut)
            head.order = None
            decoder.forbid(cut.failing_brick)
            decoder.cut(cut.kept)
            head.end = decoder.run()
            head.report = head.check(decoder.bricks)
            self._until_stable(head)

    def _buildability_cut(self, order: AssemblySequence, decoder: BrickDecoder,
                          done: list[Cut], deadline: float) -> Cut | None:
        """Where to cut a stable design the cell finds no order for: before the first brick
        (in generation order) whose press fails or whose removal breaks the structure, while
        resamples and time are left and the cut keeps at least ``1 - buildability_max_share``
        of the bricks; else None (the rest is left to re-tiling)."""
        p = self.params
        if order.found or not order.unplaceable or len(done) >= p.buildability_resamples:
            return None
        if search_seconds() > deadline:
            return None
        targets = targets_of(order)  # bricks the trouble is at (a time-out names none)
        if not targets:
            return None
        first = min(targets)
        n = len(decoder.placed)
        if first >= n or n - first > p.buildability_max_share * n:
            return None
        reason = next(u.reason for u in order.unplaceable if u.brick == first)
        return Cut(regeneration=len(done) + 1, failing_brick=first,
                   brick=decoder.placed[first].brick.to_text(), reason=reason[:200],
                   kept=first, removed=n - first)

    # -- pieces ------------------------------------------------------------------------------

    def _model(self) -> tuple[LoadedModel, _Vocabulary]:
        with self._lock:  # heads start together; the model loads once
            if self._loaded is None:
                from p2p_plugins.gen_brickgpt.loading import load_model

                self._loaded = load_model(self.params)
            if self._vocabulary is None:
                self._vocabulary = _Vocabulary(self._loaded)
            return self._loaded, self._vocabulary

    def masks_for(self, inventory: Inventory, world: WorldSize) -> TokenMasks:
        """The grammar masks of this model for an inventory and world (loads the model)."""
        _, vocabulary = self._model()
        max_size = max(t.long for t in inventory.types)
        key = (max_size, world.x, world.y, world.z)
        with self._lock:
            if key not in self._masks:
                grammar = BrickGrammar(max_size, world.x, world.y, world.z)
                self._masks[key] = TokenMasks(grammar, vocabulary.texts, vocabulary.eos_ids)
            return self._masks[key]

    def _decoder(
        self,
        loaded: LoadedModel,
        vocabulary: _Vocabulary,
        prompt: str,
        seed: int,
        inventory: Inventory,
        world: WorldSize,
    ) -> BrickDecoder:
        from p2p_plugins.gen_brickgpt.session import LMSession

        params = self.params
        ids, _ = prompt_token_ids(
            loaded.tokenizer,
            system=params.system_prompt,
            user=user_message(params.instruction, prompt, inventory),
            use_chat_template=params.use_chat_template,
            plain_template=params.plain_template,
        )
        settings = DecodingSettings(
            temperature=params.temperature,
            temperature_increase=params.temperature_increase,
            max_temperature=params.max_temperature,
            sampling=SamplingSettings(top_k=params.top_k, top_p=params.top_p),
            max_bricks=params.max_bricks,
            max_brick_rejections=params.max_brick_rejections,
            max_length=vocabulary.max_length,
        )
        return BrickDecoder(
            LMSession(loaded.model, ids),
            self.masks_for(inventory, world),
            vocabulary.texts,
            inventory,
            world,
            settings,
            random.Random(seed),
        )

    def _candidate(self, prompt: str, seed: int, loaded: LoadedModel, head: _Head,
                   world: WorldSize, wall_time_s: float) -> Candidate:
        decoder, end, report, cuts = head.decoder, head.end, head.report, head.cuts
        regenerations, resampled = head.regenerations, head.resampled
        stop_reason, warnings = _outcome(end, report, regenerations, self.params)
        design = BrickDesign(
            bricks=decoder.bricks,
            world=world,
            source=f"generated by brickgpt with {loaded.description}",
            meta={"generator": self.name, "rollbacks": [c.to_dict() for c in cuts],
                  **({"buildability_cuts": [c.to_dict() for c in resampled]}
                     if resampled else {})},
        )
        problems = design_problems(design, decoder.inventory, world)
        if problems:  # the validator lets no invalid brick through; this is a bug
            raise StageError(problems[0], stage="generate", plugin=self.name, item=prompt)
        return Candidate(
            prompt=prompt,
            design=design,
            generator=self.name,
            generator_params=self.params.model_dump(mode="json"),
            seed=seed,
            bricks_proposed=decoder.proposed,
            rejected=dict(decoder.rejected),
            rollbacks=len(cuts),
            regenerations=regenerations,
            wall_time_s=wall_time_s,
            stable=report.stable,
            confidence=_mean_logprob(decoder, end),
            stop_reason=stop_reason,
            warnings=tuple(warnings),
        )


def _should_regenerate(
    report: StabilityReport,
    end: PassEnd,
    regenerations: int,
    params: BrickGPTParams,
    decoder: BrickDecoder,
) -> bool:
    # A head stopped by its rejection limit stays stopped: that is its stop reason.
    return (
        not report.stable
        and end.reason != "max_rejections"
        and regenerations < params.max_regenerations
        and bool(decoder.placed)
    )


def _outcome(
    end: PassEnd, report: StabilityReport, regenerations: int, params: BrickGPTParams
) -> tuple[str, list[str]]:
    """The candidate's stop reason and warnings."""
    warnings = [end.detail] if end.reason in ("max_rejections", "context_full") else []
    if report.stable or end.reason == "max_rejections":
        return end.reason, warnings
    warnings.append(
        f"still unstable after {regenerations} regeneration(s) "
        f"(max_regenerations={params.max_regenerations}); failing bricks "
        f"{list(report.failing)}"
    )
    return "max_regenerations", warnings


def _mean_logprob(decoder: BrickDecoder, end: PassEnd) -> float | None:
    """Mean log-probability per token of the kept bricks (and the final EOS, if any)."""
    total = sum(p.logprob for p in decoder.placed)
    count = sum(p.n_tokens for p in decoder.placed)
    if end.eos_logprob is not None:
        total += end.eos_logprob
        count += 1
    return total / count if count else None
