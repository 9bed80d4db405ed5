"""Plugin ``lp``: the stability LP on any qpsolvers backend, with the same verdicts."""

from __future__ import annotations

import pickle

import pytest
import qpsolvers
from helpers_stability import PIQP, structure

from p2p_core import registry
from p2p_core.errors import ConfigError
from p2p_core.testing.conformance import StabilityConformance
from p2p_plugins.stability_lp import QpsolversParams, QpsolversStability

from p2p_test_support import run_cli, structure_path

# Small shared structures: two that stand, the stair that falls at step 1, a pyramid, a vessel.
SMALL = ["stablelego_stair_19", "stablelego_stair_20", "nelegolizer_school", "bijs_pyramid4",
         "apexmr_vessel"]
# Every backend installed here other than piqp's own path (at least HiGHS through highspy).
BACKENDS = [{"solver": "piqp", "piqp_direct": False},
            *({"solver": name} for name in sorted(qpsolvers.available_solvers) if name != "piqp")]


def lp(**params: object) -> QpsolversStability:
    return QpsolversStability(QpsolversParams.model_validate(params))


def test_highs_is_among_the_installed_backends():
    assert "highs" in qpsolvers.available_solvers  # highspy is a declared dependency


class TestLpHighsConformance(StabilityConformance):
    @pytest.fixture
    def checker(self):
        return lp(solver="highs")


@pytest.mark.parametrize("params", BACKENDS, ids=lambda p: str(p["solver"]))
@pytest.mark.parametrize("name", SMALL)
def test_every_backend_gives_piqps_verdicts(name, params):
    design = structure(name)
    expected, report = PIQP.check(design), lp(**params).check(design)
    assert report.status == expected.status == "solved", report.message
    assert (report.stable, report.failing) == (expected.stable, expected.failing)
    assert [f.reason for f in report.failures] == [f.reason for f in expected.failures]
    assert min(report.scores) == pytest.approx(min(expected.scores), abs=1e-3)
    assert report.max_residual <= 1e-6


def test_piqp_is_the_default_backend_on_its_own_path():
    design = structure("stablelego_stair_20")
    report = registry.create("stability", "lp").check(design)
    assert report.solver == "lp:piqp"
    assert report.scores == PIQP.check(design).scores  # the piqp plugin's very solve


def test_the_report_names_the_backend_chosen_in_the_config():
    checker = registry.create("stability", "lp", {"solver": "highs",
                                                  "options": {"time_limit": 30.0}})
    assert checker.check(structure("nelegolizer_school")).solver == "lp:highs"


@pytest.mark.parametrize("solver", ["piqp", "highs"])
def test_a_checker_crosses_to_a_worker_process(solver):
    checker = lp(solver=solver)  # the run's checker goes to the head processes by pickle
    design = structure("stablelego_stair_20")
    assert pickle.loads(pickle.dumps(checker)).check(design).scores == checker.check(design).scores


def test_a_backend_that_finds_nothing_is_a_failed_solve_never_stable():
    report = lp(solver="highs", options={"time_limit": 1e-9}).check(structure("apexmr_vessel"))
    assert report.status == "failed" and not report.stable
    assert report.message.startswith("highs:")
    assert {f.reason for f in report.failures} == {"solver"}


def test_piqp_options_on_its_own_path_are_checked_like_the_piqp_plugins_params():
    assert lp(options={"max_iter": 2}).check(structure("apexmr_vessel")).status == "failed"
    with pytest.raises(ConfigError, match=r"stability.params.options: .*tolerance: not piqp "
                                          r"settings \(known: eps_abs, eps_rel"):
        registry.create("stability", "lp", {"options": {"tolerance": 1e-6}})


def test_an_uninstalled_backend_is_one_line_naming_the_installed_ones(tmp_path):
    config = tmp_path / "c.yaml"
    config.write_text("stability: {name: lp, params: {solver: no_such_qp}}\n")
    for argv in (["check-config", config],
                 ["stability", structure_path("nelegolizer_school"), "--config", config]):
        result = run_cli(*argv)
        assert result.code == 2 and result.stderr.count("\n") == 1, result.stderr
        assert "stability.params.solver" in result.stderr
        installed = ", ".join(sorted(qpsolvers.available_solvers))
        assert f"no installed backend 'no_such_qp' (installed: {installed})" in result.stderr


def test_the_cli_json_stays_one_document_with_highs(tmp_path):
    config = tmp_path / "c.yaml"
    config.write_text("stability: {name: lp, params: {solver: highs}}\n")
    result = run_cli("stability", structure_path("stablelego_stair_20"), "--config", config,
                     "--json")
    assert result.code == 0, result.stderr
    summary = result.json()  # nothing but the JSON on stdout (no solver banner)
    assert (summary["solver"], summary["stable"], summary["failing"]) == ("lp:highs", False, [1])
