"""One resolver: the config's choice, or an override that keeps the params that apply."""

from __future__ import annotations

import pytest

from p2p_core.config import build_config
from p2p_core.errors import ConfigError
from p2p_core.resolution import overridden, required, resolve, with_params


def test_without_an_override_the_config_chooses_and_null_stays_null() -> None:
    config = build_config({"stability": {"name": "highs", "params": {"time_limit_s": 5}}})
    assert resolve(config, "stability").choice == config.stability
    assert resolve(build_config({"repairer": None}), "repairer").choice is None


def test_an_override_of_the_same_plugin_keeps_every_param() -> None:
    config = build_config({"stability": {"name": "piqp", "params": {"max_iter": 50}}})
    resolved = resolve(config, "stability", "piqp", flag="--solver")
    assert resolved.choice is not None and resolved.choice.params == {"max_iter": 50}
    assert resolved.note is None


def test_an_override_keeps_the_params_the_other_plugin_has_and_names_the_others() -> None:
    config = build_config({"stability": {"name": "piqp", "params": {
        "max_iter": 50, "accuracy": {"max_residual": 1e-6}}}})
    resolved = resolve(config, "stability", "highs", flag="--solver")
    assert resolved.choice is not None and resolved.choice.name == "highs"
    assert resolved.choice.params == {"accuracy": {"max_residual": 1e-6}}
    assert resolved.note is not None and "\n" not in resolved.note
    assert resolved.note.startswith("--solver highs:") and "max_iter" in resolved.note
    assert "kept accuracy" in resolved.note


def test_an_override_of_a_null_stage_names_its_plugin() -> None:
    config, notes = overridden(build_config({"sequencer": None}),
                               {"sequencer": ("--sequencer", "disassembly")})
    assert config.sequencer is not None and config.sequencer.name == "disassembly"
    assert notes == ()


def test_a_command_that_needs_a_null_stage_says_so_in_one_line() -> None:
    resolved = resolve(build_config({"stability": None}), "stability")
    with pytest.raises(ConfigError) as info:
        required(resolved, "--solver")
    message = str(info.value)
    assert "\n" not in message and "stability to null" in message and "--solver" in message


def test_command_params_go_on_top_of_the_config_params() -> None:
    config = build_config({})
    changed = with_params(config, "sequencer", {"time_budget_s": 3.0})
    assert changed.sequencer is not None and changed.sequencer.params["time_budget_s"] == 3.0
    assert changed.sequencer.params["small_press"] is True  # the config's own stay
    assert with_params(build_config({"sequencer": None}), "sequencer", {"x": 1}).sequencer is None


def test_an_unknown_stage_is_a_config_error() -> None:
    with pytest.raises(ConfigError, match="unknown stage"):
        resolve(build_config({}), "painter")
