"""The run's one workcell: shipped as package data, named once in the config (``workcell:``),
loaded and validated once, handed to the allocator, the motion planner and the twin; the old
``params.cell`` of milp and pybullet still read, with a warning, and never two cells."""

from __future__ import annotations

import logging
from pathlib import Path

import pytest
import yaml

from p2p_core.config import P2PConfig, build_config
from p2p_core.errors import ConfigError, StageError
from p2p_core.formats import load_design
from p2p_core.robotics.allocation import file_order_sequence
from p2p_core.robotics.cell import Workcell
from p2p_core.robotics.cell_files import default_cell_path, resolve_cell, shipped_cell_names
from p2p_core.robotics.run_workcell import load_run_workcell, with_workcell

from p2p_test_support import structure_path

PACKAGE = Path(__file__).resolve().parents[2] / "p2p_core"


def _cell_copy(folder: Path, name: str = "gp4_copy", change=None) -> Path:
    """The default cell under another name (URDF paths made absolute), edited by ``change``."""
    source = default_cell_path()
    data = yaml.safe_load(source.read_text(encoding="utf-8"))
    data["name"] = name
    for robot in data["robots"]:
        robot["urdf"] = str(source.parent / robot["urdf"])
    if change is not None:
        change(data)
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def test_the_default_cell_is_package_data_of_p2p_core():
    assert default_cell_path().is_relative_to(PACKAGE / "data" / "cells")
    assert "gp4_dual" in shipped_cell_names()
    cell = load_run_workcell(P2PConfig())
    assert cell.name == "gp4_dual" and cell.path == default_cell_path()


def test_the_workcell_section_names_a_users_cell(tmp_path):
    path = _cell_copy(tmp_path)
    config = build_config({"workcell": {"cell": str(path)}})
    assert load_run_workcell(config).name == "gp4_copy"
    with pytest.raises(ConfigError, match="no cell named 'nowhere' is shipped"):
        load_run_workcell(build_config({"workcell": {"cell": "nowhere"}}))
    with pytest.raises(ConfigError, match=r"workcell\.colour: unknown key"):
        build_config({"workcell": {"colour": "red"}})


@pytest.mark.parametrize(("change", "key"), [
    (lambda d: d["plate"].update(colour="red"), r"plate\.colour: unknown key"),
    (lambda d: d["robots"][1].update(home_q_deg=[0] * 5), r"robots\.1\.home_q_deg: robot r2"),
    (lambda d: d["robots"][0].update(urdf="missing.urdf"), r"robots\.0\.urdf: "),
])
def test_a_bad_cell_file_is_one_line_naming_the_file_and_the_key(tmp_path, change, key):
    path = _cell_copy(tmp_path, change=change)
    with pytest.raises(ConfigError, match=key) as raised:
        load_run_workcell(build_config({"workcell": {"cell": str(path)}}))
    message = str(raised.value)
    assert message.startswith(str(path)) and "\n" not in message


def test_old_params_cell_is_read_once_with_a_one_line_warning(tmp_path, caplog):
    path = _cell_copy(tmp_path)
    config = build_config({"allocator": {"name": "milp", "params": {"cell": str(path)}},
                           "robot": {"name": "pybullet", "params": {"cell": str(path)}}})
    with caplog.at_level(logging.WARNING):
        cell = load_run_workcell(config)
    assert cell.name == "gp4_copy"
    [record] = caplog.records
    assert record.getMessage() == (
        "allocator.params.cell and robot.params.cell: deprecated, the run's workcell is set "
        "once, in workcell.cell (docs/workcell.md)")


def test_an_old_configs_cells_path_still_means_the_shipped_cell(caplog):
    with caplog.at_level(logging.WARNING):
        assert resolve_cell("configs/cells/gp4_dual.yaml") == default_cell_path()
    assert "name this one 'gp4_dual'" in caplog.text


def test_two_different_cells_in_one_config_are_refused_naming_both_keys(tmp_path):
    other = str(_cell_copy(tmp_path))
    with pytest.raises(ConfigError, match=r"--set robot\.params\.cell=.*: robot: .*"
                       r"robot\.params\.cell \(.*\) and allocator\.params\.cell \(gp4_dual\) "
                       r"name different workcells"):
        build_config({"allocator": {"name": "milp", "params": {"cell": "gp4_dual"}}},
                     overrides=[f"robot.params.cell={other}"])
    with pytest.raises(ConfigError, match=r"allocator\.params\.cell .* and workcell\.cell"):
        build_config({"workcell": {"cell": other},
                      "allocator": {"name": "milp", "params": {"cell": "gp4_dual"}}})
    # one cell by its name and by its path is one cell
    by_path = {"name": "pybullet", "params": {"cell": str(default_cell_path())}}
    same = build_config({"workcell": {"cell": "gp4_dual"}, "robot": by_path})
    assert same.workcell.cell == "gp4_dual"


def test_a_verb_without_a_workcell_parameter_is_called_as_before():
    def allocate(design, sequence):
        return "own cell"

    def never() -> Workcell:
        raise AssertionError("the workcell is loaded only for a verb that takes it")

    assert with_workcell(allocate, never)(1, 2) == "own cell"

    def takes(design, *, workcell=None):
        return workcell

    assert with_workcell(takes, lambda: "the run's")(1) == "the run's"


def test_the_run_workcell_reaches_allocation_motion_and_the_twin(tmp_path):
    pytest.importorskip("pybullet")
    from p2p_flows.stages import Stages

    design = load_design(structure_path("apexmr_tower")).design
    stages = Stages(build_config({"workcell": {"cell": str(_cell_copy(tmp_path))}}))
    plan = stages.allocate(design, file_order_sequence(design))
    assert plan.feasible and plan.cell == "gp4_copy"
    assert stages.world(design).name == "gp4_copy"
    assert stages.plugin("robot").cell is stages.workcell()  # one load, shared
    # a task plan of another cell is refused up front, not at the first collision check
    other = plan.model_copy(update={"cell": "gp4_dual"})
    with pytest.raises(StageError, match="allocated in cell 'gp4_dual' but the run's "
                                         "workcell is 'gp4_copy'"):
        stages.plan_motion(design, other)


def test_a_plugins_own_cell_must_be_the_one_handed_in(tmp_path):
    from p2p_core import registry

    design = load_design(structure_path("apexmr_tower")).design
    allocator = registry.create("allocator", "milp", {"cell": "gp4_dual"})
    other = Workcell.load(_cell_copy(tmp_path))
    with pytest.raises(ConfigError, match=r"allocator milp: params\.cell \(gp4_dual\) is not "
                                          "the run's workcell"):
        allocator.allocate(design, file_order_sequence(design), workcell=other)


def test_a_missing_cell_file_fails_before_anything_runs(tmp_path):
    from p2p_flows.stages import Stages

    from p2p_test_support import run_cli

    config = tmp_path / "c.yaml"
    config.write_text("workcell: {cell: nowhere/lab.yaml}\n", encoding="utf-8")
    result = run_cli("check-config", config)
    assert result.code == 2
    assert "workcell.cell: cell file nowhere/lab.yaml does not exist" in result.stderr
    stages = Stages(build_config({"workcell": {"cell": "nowhere/lab.yaml"}}))
    with pytest.raises(ConfigError, match=r"^workcell\.cell: cell file"):
        stages.check_choices()  # what p2p run and p2p batch ask before the first stage
    # a config without allocator, motion planner and robot needs no cell
    Stages(build_config({"workcell": {"cell": "nowhere/lab.yaml"}, "allocator": None,
                         "motion_planner": None, "robot": None})).check_choices()
