"""Conformance suite of ``p2p.stability`` plugins, and the designs the suites share.

Subclass the suite of your stage in your tests and provide its fixture (see the package
docstring; :data:`p2p_core.testing.suites.SUITES` names the suite of every stage). The
suites use only small hand-made designs, so they run in a second or two.
"""

from __future__ import annotations

from typing import Any

from p2p_core.artifacts import StabilityReport
from p2p_core.artifacts.stability import StabilityRequest, VirtualLoad
from p2p_core.bricks import Brick, BrickDesign
from p2p_core.protocols import StabilityChecker
from p2p_core.testing.invariants import check_stability_report


def _design(*specs: tuple[int, int, int, int, int]) -> BrickDesign:
    return BrickDesign(bricks=tuple(Brick(h=h, w=w, x=x, y=y, z=z) for h, w, x, y, z in specs))


TOWER = _design((2, 4, 0, 0, 0), (2, 4, 0, 0, 1), (2, 4, 0, 0, 2))
FLOATING = _design((2, 4, 0, 0, 0), (2, 2, 6, 6, 2))
# brick 1 hangs off brick 0 by one stud row, brick 2 rests on both: linked, heavily loaded
OVERHANG = _design((2, 4, 0, 0, 0), (2, 4, 1, 3, 1), (2, 2, 0, 2, 2))


class StabilityConformance:
    """Every ``p2p.stability`` plugin. Fixture: ``checker``."""

    def test_it_is_a_stability_checker_with_a_name(self, checker: Any) -> None:
        assert isinstance(checker, StabilityChecker) and checker.name

    def test_every_report_keeps_the_report_rules(self, checker: Any) -> None:
        """Scores per brick, failing ones named, stable only when solved, and the
        floating-brick rule: a brick with no stud chain to the plate always fails."""
        for design in (TOWER, FLOATING, OVERHANG, BrickDesign()):
            check_stability_report(checker.check(design), design)

    def test_a_tower_on_the_plate_is_stable_with_a_score_per_brick(self, checker: Any) -> None:
        report = checker.check(TOWER)
        assert isinstance(report, StabilityReport)
        assert report.stable and report.failing == ()
        assert len(report.scores) == 3 and all(0 < s <= 1 for s in report.scores)

    def test_a_brick_touching_nothing_fails_and_is_named(self, checker: Any) -> None:
        report = checker.check(FLOATING)
        assert not report.stable
        assert 1 in report.failing and report.scores[1] == 0

    def test_virtual_loads_are_left_out_of_the_scores(self, checker: Any) -> None:
        request = StabilityRequest(loads=(VirtualLoad(x=0, y=0, z=3, mass_kg=0.01),))
        report = checker.check(TOWER, request)
        assert len(report.scores) == 3

    def test_the_report_round_trips_through_json(self, checker: Any) -> None:
        report = checker.check(TOWER)
        assert StabilityReport.from_json_text(report.to_json_text()) == report

    def test_an_empty_design_is_answered_not_crashed(self, checker: Any) -> None:
        report = checker.check(BrickDesign())
        assert report.scores == ()


__all__ = ["FLOATING", "OVERHANG", "TOWER", "StabilityConformance"]
