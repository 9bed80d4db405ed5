"""BrickGPT heads check build orders: a brick the cell cannot place is rejected and the
model resamples from there; what resampling cannot fix is left to re-tiling."""

from __future__ import annotations

from pathlib import Path

from brickgpt_fakes import Constraints

from p2p_core import registry
from p2p_core.artifacts import AssemblySequence, Candidate
from p2p_core.artifacts.sequence import UnplaceableBrick
from p2p_core.bricks import Brick, BrickDesign, WorldSize
from p2p_core.protocols import Sequencer, StabilityChecker

PARAMS = {"max_bricks": 6, "max_brick_rejections": 25, "max_regenerations": 4}
WORLD = WorldSize(x=8, y=8, z=4)


class NamesOneBrick:
    """Finds an order unless the design holds the brick it named the first time: the
    second-to-last brick of the first design (or brick 0 with ``first=True``)."""

    name = "names-one-brick"

    def __init__(self, *, first: bool = False,
                 reason: str = "pressing it in breaks the structure") -> None:
        self.first = first
        self.reason = reason
        self.named: Brick | None = None
        self.calls = 0

    def sequence(self, design: BrickDesign, stability: StabilityChecker,
                 seed: int) -> AssemblySequence:
        self.calls += 1
        if self.named is None:
            self.named = design.bricks[0 if self.first else len(design.bricks) - 2]
        if self.named in design.bricks:
            index = design.bricks.index(self.named)
            stuck = UnplaceableBrick(brick=index, reason=self.reason)
            return AssemblySequence(found=False, sequencer=self.name, reason="no order",
                                    unplaceable=(stuck,))
        return AssemblySequence(found=True, order=tuple(range(len(design.bricks))),
                                sequencer=self.name)


def _generate(model_dir: Path, sequencer: Sequencer, **params: object) -> Candidate:
    generator = registry.create("generator", "brickgpt",
                                {"model": str(model_dir), **PARAMS, **params})
    constraints = Constraints(world=WORLD, sequencer=sequencer)
    return generator.generate("a table", 0, constraints)


def test_the_unplaceable_brick_is_rejected_and_resampled(tiny_model_dir: Path) -> None:
    sequencer = NamesOneBrick()
    candidate = _generate(tiny_model_dir, sequencer)
    assert sequencer.named not in candidate.design.bricks
    assert candidate.build_order is not None and candidate.build_order.found
    cut = candidate.design.meta["buildability_cuts"][0]
    assert cut["brick"] == sequencer.named.to_text()  # type: ignore[union-attr]
    assert cut["kept"] == cut["failing_brick"] == 4
    assert candidate.rejected["buildability"] >= 1
    assert candidate.metrics["buildability_resampled"] >= 1


def test_a_cut_that_would_lose_most_bricks_is_left_to_retiling(tiny_model_dir: Path) -> None:
    sequencer = NamesOneBrick(first=True)
    candidate = _generate(tiny_model_dir, sequencer, buildability_rounds=1)
    assert "buildability_cuts" not in candidate.design.meta
    order = candidate.build_order
    assert order is not None
    if not order.found:  # the re-tiling kept the named brick: the candidate says so
        assert any("no build order the cell can execute" in w for w in candidate.warnings)


def test_without_buildable_no_order_is_asked(tiny_model_dir: Path) -> None:
    sequencer = NamesOneBrick()
    candidate = _generate(tiny_model_dir, sequencer, buildable=False)
    assert sequencer.calls == 0 and candidate.build_order is None


def test_no_resamples_goes_straight_to_retiling(tiny_model_dir: Path) -> None:
    sequencer = NamesOneBrick()
    candidate = _generate(tiny_model_dir, sequencer, buildability_resamples=0)
    assert "buildability_cuts" not in candidate.design.meta
    assert candidate.build_order is not None


def test_a_time_out_names_no_brick_to_resample(tiny_model_dir: Path) -> None:
    sequencer = NamesOneBrick(reason="not tried before the time budget ran out")
    candidate = _generate(tiny_model_dir, sequencer, buildability_rounds=1)
    assert "buildability_cuts" not in candidate.design.meta
    assert candidate.build_order is not None and not candidate.build_order.found
