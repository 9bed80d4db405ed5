"""Config: YAML validated strictly, overrides and precedence, the committed JSON Schema."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from p2p_core.config import build_config, config_json_schema, load_config
from p2p_core.errors import ConfigError

from p2p_test_support import REPO, run_cli

DEFAULT = REPO / "configs" / "default.yaml"
SCHEMA = REPO / "configs" / "schema.json"


def test_default_yaml_is_the_built_in_default():
    assert load_config(DEFAULT) == load_config(None)


def test_committed_schema_is_current():
    committed = json.loads(SCHEMA.read_text())
    assert committed == config_json_schema(), "regenerate with: p2p schema -o configs/schema.json"


def test_unknown_key_is_rejected_with_its_path(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("run:\n  seeed: 3\n")
    with pytest.raises(ConfigError, match=r"c.yaml: run.seeed: unknown key"):
        load_config(path)


def test_yaml_syntax_error_names_the_line(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("run:\n  seed: [1,\n  heads: 2\n")
    with pytest.raises(ConfigError, match=r"c.yaml:\d+:"):
        load_config(path)


def test_precedence_is_file_then_environment_then_set(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("run: {seed: 1, heads: 2}\n")
    env = {"P2P__RUN__SEED": "5", "P2P__RUN__HEADS": "3"}
    config = load_config(path, environ=env, overrides=["run.seed=9"])
    assert (config.run.seed, config.run.heads) == (9, 3)


def test_overrides_are_typed_and_validated():
    assert build_config(overrides=["run.world={x: 30, y: 30, z: 10}"]).run.world.x == 30
    with pytest.raises(ConfigError, match=r"run\.heads"):
        build_config(overrides=["run.heads=many"])
    with pytest.raises(ConfigError, match=r"expected key\.path=value"):
        build_config(overrides=["run.heads"])


def test_plugin_choice_with_params():
    config = build_config({"stability": {"name": "piqp", "params": {"tolerance": 1e-6}}})
    assert config.stage_choices()["stability"].params == {"tolerance": 1e-6}


def test_check_config_accepts_the_default_and_rejects_unknown_plugins(tmp_path: Path):
    ok = run_cli("check-config", DEFAULT, "--json")
    assert ok.code == 0, ok.stderr
    assert ok.json()["valid"] is True
    bad = tmp_path / "bad.yaml"
    bad.write_text("ranker: {name: clipp}\n")
    result = run_cli("check-config", bad)
    assert result.code == 2
    assert result.stderr.count("\n") == 1
    assert "no p2p.rankers plugin named 'clipp'" in result.stderr


def test_every_problem_is_kept_in_one_line():
    with pytest.raises(ConfigError) as caught:
        load_config(REPO / "tests" / "data" / "fuzz_configs" / "several_problems.yaml")
    message = str(caught.value)
    assert "\n" not in message
    for key in ("run.seed:", "run.heads:", "run.seeed: unknown key", "ranker:"):
        assert key in message


def test_a_bad_override_is_blamed_on_its_layer_not_the_file(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("run: {seed: 1}\ninventory: 3\n")
    with pytest.raises(ConfigError) as caught:
        load_config(path, environ={"P2P__RUN__SEED": "-3"}, overrides=["run.heads=0"])
    message = str(caught.value)
    assert "environment P2P__RUN__SEED: run.seed: Input should be greater than" in message
    assert "--set run.heads=0: run.heads: Input should be greater than" in message
    assert f"{path}: inventory:" in message
    assert f"{path}: run.seed" not in message


def test_an_override_may_not_hold_what_a_file_may_not():
    with pytest.raises(ConfigError, match=r"^--set run.seed=!!binary aGk=: the tag !!binary"):
        build_config(overrides=["run.seed=!!binary aGk="])
    assert build_config(overrides=["run.out_dir=2024-01-01"]).run.out_dir == "2024-01-01"
