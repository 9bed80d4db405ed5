"""Conformance suites of the design stages: generators, rankers, sequencers, repairers.

Subclass the suite of your stage in your tests and provide its fixtures (each suite's
docstring names them; the ones marked *default* are provided and may be overridden)::

    class TestMySequencer(SequencerConformance):
        @pytest.fixture
        def sequencer(self):
            return MySequencer(MySequencer.Params())

The injected stability checker defaults to the fast graph-only fake
(:class:`p2p_core.testing.fakes.GroundedStability`); override ``stability`` to judge with a
real solver. Every input is a design of a few bricks: each suite runs in seconds.
"""

from __future__ import annotations

from typing import Any

import pytest

from p2p_core.artifacts import Candidate, Ranking, RepairReport
from p2p_core.bricks import Brick, BrickDesign, Inventory, WorldSize
from p2p_core.generation.constraints import Constraints
from p2p_core.protocols import Generator, Ranker, Repairer, Sequencer
from p2p_core.testing.conformance import FLOATING, TOWER
from p2p_core.testing.fakes import GroundedStability
from p2p_core.testing.invariants import (
    check_candidate,
    check_ranking,
    check_repair_report,
    check_sequence,
)

# a loose brick on a fixed one (a pedestal): the sequencer places the loose brick only
ON_A_PEDESTAL = BrickDesign(bricks=(Brick(h=2, w=4, x=0, y=0, z=0, fixed=True),
                                    Brick(h=2, w=4, x=0, y=0, z=1)))
WALL = BrickDesign(bricks=tuple(Brick(h=1, w=4, x=k, y=0, z=0) for k in range(4)))


class _WithStability:
    @pytest.fixture
    def stability(self) -> Any:
        """Default: the graph-only fake (fast); override with your solver."""
        return GroundedStability()


class GeneratorConformance(_WithStability):
    """Every ``p2p.generators`` plugin. Fixtures: ``generator``; *default* ``prompt``
    (``"a small table"``: a generator whose prompt is a file path overrides it),
    ``stability``."""

    @pytest.fixture
    def prompt(self) -> str:
        return "a small table"

    def _constraints(self, stability: Any) -> Constraints:
        return Constraints(stability=stability, inventory=Inventory(), world=WorldSize())

    def test_it_is_a_generator_with_a_name(self, generator: Any) -> None:
        assert isinstance(generator, Generator) and generator.name

    def test_the_candidate_keeps_the_inventory_and_the_world(
            self, generator: Any, prompt: str, stability: Any) -> None:
        candidate = generator.generate(prompt, 3, self._constraints(stability))
        assert isinstance(candidate, Candidate)
        check_candidate(candidate, prompt=prompt, seed=3, generator=generator.name,
                        inventory=Inventory(), world=WorldSize())

    def test_the_same_seed_gives_the_same_design(self, generator: Any, prompt: str,
                                                 stability: Any) -> None:
        first = generator.generate(prompt, 5, self._constraints(stability))
        again = generator.generate(prompt, 5, self._constraints(stability))
        assert first.design == again.design

    def test_a_stable_flag_is_the_injected_checkers_verdict(
            self, generator: Any, prompt: str, stability: Any) -> None:
        candidate = generator.generate(prompt, 0, self._constraints(stability))
        if candidate.stable is not None:
            assert candidate.stable == stability.check(candidate.design).stable


class RankerConformance:
    """Every ``p2p.rankers`` plugin. Fixture: ``ranker``."""

    PROMPT = "a tower"

    def _candidates(self) -> list[Candidate]:
        return [Candidate(prompt=self.PROMPT, design=d, generator="conformance", seed=k)
                for k, d in enumerate((TOWER, FLOATING, WALL))]

    def test_it_is_a_ranker_with_a_name(self, ranker: Any) -> None:
        assert isinstance(ranker, Ranker) and ranker.name

    def test_every_candidate_is_ranked_once_best_first(self, ranker: Any) -> None:
        candidates = self._candidates()
        ranking = ranker.rank(self.PROMPT, candidates)
        assert isinstance(ranking, Ranking)
        check_ranking(ranking, candidates, ranker=ranker.name, prompt=self.PROMPT)
        assert ranking.best == ranking.entries[0].candidate

    def test_the_same_candidates_rank_the_same(self, ranker: Any) -> None:
        first = ranker.rank(self.PROMPT, self._candidates())
        again = ranker.rank(self.PROMPT, self._candidates())
        assert [e.candidate for e in first.entries] == [e.candidate for e in again.entries]

    def test_no_candidates_give_an_empty_ranking(self, ranker: Any) -> None:
        ranking = ranker.rank(self.PROMPT, [])
        assert ranking.entries == () and ranking.best is None


class SequencerConformance(_WithStability):
    """Every ``p2p.sequencers`` plugin. Fixtures: ``sequencer``; *default* ``stability``."""

    def test_it_is_a_sequencer_with_a_name(self, sequencer: Any) -> None:
        assert isinstance(sequencer, Sequencer) and sequencer.name

    def test_a_tower_is_built_bottom_up_nothing_floating(self, sequencer: Any,
                                                         stability: Any) -> None:
        sequence = sequencer.sequence(TOWER, stability, 0)
        assert sequence.found, sequence.reason
        check_sequence(sequence, TOWER)
        assert sequence.order == (0, 1, 2)

    def test_a_floating_brick_has_no_order_and_is_named(self, sequencer: Any,
                                                        stability: Any) -> None:
        sequence = sequencer.sequence(FLOATING, stability, 0)
        assert not sequence.found
        check_sequence(sequence, FLOATING)
        assert 1 in {u.brick for u in sequence.unplaceable}

    def test_fixed_bricks_stay_out_of_the_order(self, sequencer: Any, stability: Any) -> None:
        sequence = sequencer.sequence(ON_A_PEDESTAL, stability, 0)
        check_sequence(sequence, ON_A_PEDESTAL)
        assert sequence.found and sequence.order == (1,)

    def test_an_empty_design_is_answered_not_crashed(self, sequencer: Any,
                                                     stability: Any) -> None:
        sequence = sequencer.sequence(BrickDesign(), stability, 0)
        assert sequence.order == ()

    def test_the_same_seed_gives_the_same_order(self, sequencer: Any, stability: Any) -> None:
        first = sequencer.sequence(WALL, stability, 7)
        assert sequencer.sequence(WALL, stability, 7).order == first.order


class RepairerConformance(_WithStability):
    """Every ``p2p.repairers`` plugin. Fixtures: ``repairer``, ``sequencer`` (the one that
    judges its edits); *default* ``stability``."""

    def test_it_is_a_repairer_with_a_name(self, repairer: Any) -> None:
        assert isinstance(repairer, Repairer) and repairer.name

    def test_a_buildable_design_is_left_as_it_is(self, repairer: Any, sequencer: Any,
                                                 stability: Any) -> None:
        report = repairer.repair(TOWER, sequencer, stability, 0)
        assert isinstance(report, RepairReport)
        check_repair_report(report, TOWER, repairer=repairer.name)
        assert report.buildable and not report.repaired and report.design == TOWER

    def test_an_unbuildable_design_is_repaired_or_says_why(
            self, repairer: Any, sequencer: Any, stability: Any) -> None:
        before = FLOATING.model_copy(deep=True)
        report = repairer.repair(FLOATING, sequencer, stability, 0)
        check_repair_report(report, FLOATING, repairer=repairer.name)
        assert before == FLOATING, "a repairer never writes over its input"

    def test_the_same_seed_gives_the_same_repair(self, repairer: Any, sequencer: Any,
                                                 stability: Any) -> None:
        first = repairer.repair(FLOATING, sequencer, stability, 2)
        again = repairer.repair(FLOATING, sequencer, stability, 2)
        assert (again.design, again.edits) == (first.design, first.edits)


__all__ = [
    "ON_A_PEDESTAL", "WALL", "GeneratorConformance", "RankerConformance",
    "RepairerConformance", "SequencerConformance",
]
