"""p2p allocate: JSON keys, the three sources of a sequence, bad input; the milp plugin."""

from __future__ import annotations

import argparse

import pytest
from apexmr_sequences import apexmr_sequence

from p2p_core import registry
from p2p_core.errors import ConfigError
from p2p_core.formats import load_design
from p2p_core.protocols import Allocator
from p2p_core.robotics.allocation import file_order_sequence

from p2p_test_support import run_cli, structure_path


def test_the_milp_plugin_is_registered_and_strict():
    allocator = registry.create("allocator", "milp", {"time_limit_s": 5})
    assert isinstance(allocator, Allocator) and allocator.name == "milp"
    with pytest.raises(ConfigError, match="colour"):
        registry.create("allocator", "milp", {"colour": "red"})


def test_plugin_allocates_a_small_design():
    design = load_design(structure_path("apexmr_tower")).design
    allocator = registry.create("allocator", "milp", {"cell": "gp4_dual"})
    plan = allocator.allocate(design, file_order_sequence(design))
    assert plan.feasible and plan.checked and plan.allocator == "milp"
    assert plan.cell == "gp4_dual" and len(plan.steps) == len(design.bricks)


def test_cli_json_with_a_sequence_file(tmp_path):
    name = "apexmr_faucet_pedestal"
    design = load_design(structure_path(name)).design
    sequence_file = apexmr_sequence(name, design).save(tmp_path / "seq.json")
    out = tmp_path / "plan.json"
    result = run_cli("allocate", structure_path(name), "--json", "--sequence", sequence_file,
                     "--out", out)
    assert result.code == 0, result.stderr
    data = result.json()
    assert data["feasible"] and data["checked"]
    assert {"steps", "time_s", "placement", "supply_mode"} <= set(data)
    assert data["supply_mode"] == "single" and data["placement"] == "centred"
    assert all({"place_arm", "support_arm", "supply_use"} <= set(s) for s in data["steps"])
    assert any(s["support_arm"] is not None for s in data["steps"])
    assert data["sequence_source"].startswith("file ")
    assert out.exists() and data["plan_path"] == str(out)


@pytest.mark.slow
def test_cli_falls_back_to_file_order_and_says_so():
    # allow only the allocator: no sequencer can load, whatever is installed
    args = ("allocate", structure_path("apexmr_tower"), "--set", "plugins.allow=[milp]")
    result = run_cli(*args, "--json")
    assert result.code == 0, result.stderr
    data = result.json()
    assert "design file order" in data["sequence_source"]
    assert "no sequencer plugin is installed" in data["sequence_source"]
    assert all(s["support_arm"] is None for s in data["steps"])
    human = run_cli(*args)
    assert human.code == 0 and "places per arm" in human.stdout
    assert human.stdout.startswith("sequence: design file order")


def test_an_installed_sequencer_is_used(monkeypatch):
    """The command's wiring: a sequencer plugin, run with a stability checker and the seed."""
    from p2p_core.config import build_config
    from p2p_core.registry import PluginInfo
    from p2p_flows.cli.commands import allocate as command
    from p2p_flows.stages import Stages

    design = load_design(structure_path("apexmr_tower")).design
    calls = {}

    class FakeSequencer:
        name = "fake"

        def sequence(self, design, stability, seed):
            calls["args"] = (stability, seed)
            return file_order_sequence(design).model_copy(update={"sequencer": "fake"})

    def installed(stage, **_):
        names = {"sequencer": ["fake"], "stability": ["highs"]}[stage]
        return [PluginInfo(n, stage, "x:y", "test", "0") for n in names]

    def create(stage, name, params=None, **_):
        return FakeSequencer() if stage == "sequencer" else f"checker {name}"

    monkeypatch.setattr(command.registry, "installed", installed)
    monkeypatch.setattr(command.registry, "create", create)
    args = argparse.Namespace(sequence=None)
    config = build_config({"run": {"seed": 4}, "sequencer": {"name": "fake"}})
    sequence, source = command.obtain_sequence(design, args, Stages(config))
    assert source == "sequencer fake" and sequence.sequencer == "fake"
    checker = config.stability.name if config.stability else "highs"
    assert calls["args"] == (f"checker {checker}", 4)


@pytest.mark.slow
def test_cli_bad_sequence_is_one_line_and_exit_2(tmp_path):
    design = load_design(structure_path("apexmr_tower")).design
    sequence = file_order_sequence(design)
    step = sequence.steps[0].model_copy(update={"brick": 50})
    bad = sequence.model_copy(update={"steps": (step,)})
    path = bad.save(tmp_path / "bad.json")
    result = run_cli("allocate", structure_path("apexmr_tower"), "--sequence", path)
    assert result.code == 2 and result.stdout == ""
    assert len(result.stderr.strip().splitlines()) == 1 and "brick 50" in result.stderr
    missing = run_cli("allocate", structure_path("apexmr_tower"), "--cell", "nope")
    assert missing.code == 2 and "no cell named" in missing.stderr
    assert len(missing.stderr.strip().splitlines()) == 1  # no deprecation line: --cell is the run's
