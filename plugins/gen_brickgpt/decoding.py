"""Brick-by-brick decoding: constrained sampling of one line, rejection sampling of a brick.

One *line* is sampled token by token under the grammar mask (:func:`sample_line`). The
:class:`BrickDecoder` turns lines into bricks: a line the validator refuses is rejected, the
KV cache goes back to the brick's start and the brick is sampled again; an identical line
rejected again raises the temperature a little (published: +0.01, at most 2.0, reset for
each brick). After ``max_brick_rejections`` rejections of one brick the pass stops with that
reason rather than keep an invalid brick (the published code keeps it).
"""

from __future__ import annotations

import random
from collections import Counter
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

import numpy as np
import numpy.typing as npt

from p2p_core.bricks import Brick, Inventory, WorldSize
from p2p_plugins.gen_brickgpt.grammar import START, BrickGrammar
from p2p_plugins.gen_brickgpt.masks import TokenMasks
from p2p_plugins.gen_brickgpt.sampler import SamplingSettings, sample_index
from p2p_plugins.gen_brickgpt.validator import BrickValidator

if TYPE_CHECKING:  # the decoder itself needs no torch; the session brings it
    from p2p_plugins.gen_brickgpt.session import LMSession

PassReason = Literal["eos", "max_bricks", "max_rejections", "context_full"]


@dataclass(frozen=True)
class SampledLine:
    text: str
    token_ids: tuple[int, ...]
    logits: tuple[npt.NDArray[np.float32], ...]  # the distribution each token came from

    def logprob(self) -> float:
        """The model's log-probability of the line; computed only for bricks that are kept."""
        return sum(log_softmax_at(lg, t) for lg, t in zip(self.logits, self.token_ids, strict=True))


@dataclass(frozen=True)
class EndOfSequence:
    logprob: float


@dataclass(frozen=True)
class DecodingSettings:
    temperature: float = 0.6
    temperature_increase: float = 0.01
    max_temperature: float = 2.0
    sampling: SamplingSettings = field(default_factory=SamplingSettings)
    max_bricks: int = 2000
    max_brick_rejections: int = 500
    max_length: int | None = None  # the model's context, in tokens


@dataclass(frozen=True)
class Attempt:
    """One sampled brick line and what became of it (``reason`` None: accepted)."""

    brick_index: int
    line: str
    reason: str | None
    temperature: float


@dataclass(frozen=True)
class PlacedBrick:
    brick: Brick
    start: int  # sequence length where its first token goes
    logprob: float  # model log-probability of its tokens (temperature 1, no mask)
    n_tokens: int


@dataclass(frozen=True)
class PassEnd:
    reason: PassReason
    detail: str = ""
    eos_logprob: float | None = None


def log_softmax_at(logits: npt.NDArray[np.float32], token: int) -> float:
    """log p(token) under the model's own distribution (full vocabulary, temperature 1)."""
    shifted = logits - logits.max()
    return float(shifted[token]) - float(np.log(np.exp(shifted).sum(dtype=np.float64)))


def sample_line(
    session: LMSession,
    masks: TokenMasks,
    token_texts: list[str | None],
    temperature: float,
    sampling: SamplingSettings,
    rng: random.Random,
) -> SampledLine | EndOfSequence:
    """Sample tokens under the grammar until a line ends or EOS comes.

    Every token but the line's last one is fed to the model; the caller feeds the last one
    if it keeps the brick, so a rejected line never pays a forward pass for its final token.
    The logits seen are kept with the line, for its log-probability.
    """
    state = START
    tokens: list[int] = []
    pieces: list[str] = []
    seen: list[npt.NDArray[np.float32]] = []
    while True:
        options = masks.options(state)
        logits = session.next_logits
        k = sample_index(logits[options.token_ids].tolist(), temperature, sampling, rng)
        token = options.ids[k]
        if k >= options.n_grammar:  # end of sequence
            return EndOfSequence(log_softmax_at(logits, token))
        tokens.append(token)
        pieces.append(token_texts[token] or "")
        seen.append(logits)
        if options.ends_line[k]:
            return SampledLine("".join(pieces), tuple(tokens), tuple(seen))
        session.feed(token)
        state = options.next_states[k]


class BrickDecoder:
    """Bricks of one design, sampled with rejection; can be cut back to a prefix."""

    def __init__(
        self,
        session: LMSession,
        masks: TokenMasks,
        token_texts: list[str | None],
        inventory: Inventory,
        world: WorldSize,
        settings: DecodingSettings,
        rng: random.Random,
        *,
        keep_trace: bool = False,
    ):
        self.session = session
        self.masks = masks
        self.token_texts = token_texts
        self.inventory = inventory
        self.world = world
        self.settings = settings
        self.rng = rng
        self.placed: list[PlacedBrick] = []
        self.rejected: Counter[str] = Counter()
        self.proposed = 0
        self.trace: list[Attempt] | None = [] if keep_trace else None
        self._validator = BrickValidator(inventory, world)
        # position -> bricks not to place there again (the cell could not place them)
        self._forbidden: dict[int, set[Brick]] = {}

    @property
    def bricks(self) -> tuple[Brick, ...]:
        return tuple(p.brick for p in self.placed)

    def run(self) -> PassEnd:
        """Add bricks until EOS, the brick limit, the rejection limit or a full context."""
        max_length = self.settings.max_length
        while len(self.placed) < self.settings.max_bricks:
            if max_length is not None and (
                self.session.length + self.masks.grammar.max_line_chars > max_length
            ):  # the next line could need more positions than the model has
                return PassEnd("context_full", f"the model's {max_length}-token context is full")
            end = self._next_brick()
            if end is not None:
                return end
        return PassEnd("max_bricks", f"reached max_bricks={self.settings.max_bricks}")

    def cut(self, keep: int) -> None:
        """Keep the first ``keep`` bricks; the model's state goes back to where they ended."""
        if keep < len(self.placed):
            self.session.truncate(self.placed[keep].start)
            del self.placed[keep:]
            self._forbidden = {i: b for i, b in self._forbidden.items() if i <= keep}
            self._validator = BrickValidator(self.inventory, self.world, self.bricks)

    def forbid(self, index: int) -> None:
        """Never place again, at position ``index``, the brick that is there now."""
        self._forbidden.setdefault(index, set()).add(self.placed[index].brick)

    def _reason(self, text: str, values: tuple[int, int, int, int, int], index: int,
                seen: set[str]) -> str | None:
        if text in seen:
            return "already_rejected"
        reason: str | None = self._validator.reason(values)
        if reason is None and index in self._forbidden:
            h, w, x, y, z = values
            if Brick(h=h, w=w, x=x, y=y, z=z) in self._forbidden[index]:
                return "unbuildable"
        return reason

    def _next_brick(self) -> PassEnd | None:
        settings = self.settings
        mark = self.session.mark()
        index = len(self.placed)
        temperature = settings.temperature
        seen: set[str] = set()
        n_rejected = 0
        while True:
            line = sample_line(
                self.session, self.masks, self.token_texts, temperature, settings.sampling,
                self.rng,
            )
            if isinstance(line, EndOfSequence):
                return PassEnd("eos", eos_logprob=line.logprob)
            self.proposed += 1
            values = BrickGrammar.parse(line.text)
            reason = self._reason(line.text, values, index, seen)
            if self.trace is not None:
                self.trace.append(Attempt(index, line.text, reason, temperature))
            if reason is None:
                self._place(line, values, mark.length)
                return None
            self.session.rollback(mark)
            self.rejected[reason] += 1
            seen.add(line.text)
            n_rejected += 1
            if reason == "already_rejected":
                temperature = min(temperature + settings.temperature_increase,
                                  settings.max_temperature)
            if n_rejected >= settings.max_brick_rejections:
                return PassEnd(
                    "max_rejections",
                    f"brick {index} was rejected {n_rejected} times (last: "
                    f"{line.text.strip()}, {reason})",
                )

    def _place(self, line: SampledLine, values: tuple[int, int, int, int, int], start: int) -> None:
        self.session.feed(line.token_ids[-1])
        h, w, x, y, z = values
        self.placed.append(
            PlacedBrick(
                Brick(h=h, w=w, x=x, y=y, z=z), start, line.logprob(), len(line.token_ids)
            )
        )
        self._validator.add(values)
