"""Why a chain fails, in physical terms; the tool length as one cell parameter."""

from __future__ import annotations

import numpy as np
import pytest

from p2p_core.errors import ConfigError
from p2p_core.robotics.allocation.problem import Geometry
from p2p_core.robotics.cell import Workcell, default_cell_path, read_cell_spec
from p2p_core.robotics.chain import with_tool_length
from p2p_core.robotics.explain import (
    bottom_hold_floor,
    explain_chains,
    explain_poses,
    lowest_bottom_hold_layer,
)
from p2p_core.robotics.placement import BrickPose, Grasp
from p2p_core.robotics.skills import skill_patterns
from p2p_core.robotics.waypoints import CLEARANCE, OK, UNREACHABLE, solve_chains


def test_the_bottom_hold_floor_is_the_sensor_radius(cell):
    for arm in cell.arms:
        depth, link = bottom_hold_floor(cell, arm)
        assert link == "fts" and depth == pytest.approx(0.058, abs=1e-9)
    # 58 mm + 2 mm clearance over 9.6 mm layers: layer 7 (67.2 mm) is the lowest
    assert lowest_bottom_hold_layer(cell) == 7
    # with the 8 mm approach from below over the plate: 68 mm, layer 8 (76.8 mm)
    assert lowest_bottom_hold_layer(cell, with_approach=True) == 8


def test_a_pose_beyond_reach_says_how_far(cell):
    far = np.eye(4)
    far[:3, 3] = [1.5, 0.0, 0.3]
    why = explain_poses(cell.arms[0], far[None], ["far"])[0]
    assert why.failure == UNREACHABLE and "'far' lies" in why.text
    assert "mm beyond the arm's reach" in why.text


def test_a_hold_from_below_at_layer_1_puts_the_sensor_into_the_plate(cell):
    geometry = Geometry(cell)
    names = skill_patterns(cell.spec.skills)["support_bottom"].names
    chains = np.stack([geometry.on_cell("support_bottom", (28, 24, 1), side)
                       for side in range(4)])
    texts = []
    for arm in cell.arms:
        assert not solve_chains(cell, arm, chains).ok.any()
        found = explain_chains(cell, arm, chains, names)
        assert all(e.failure in (CLEARANCE, UNREACHABLE) for e in found)
        texts += [e.text for e in found]
    # contact 9.6 mm above the plate, 'below' 8 mm lower, sensor radius 58 mm: 56.4 mm deep
    assert "link fts would go 56.4 mm below the plate top at 'below'" in texts


def test_a_feasible_chain_is_explained_as_feasible(cell):
    geometry = Geometry(cell)
    names = skill_patterns(cell.spec.skills)["place_down"].names
    chain = geometry.on_brick("place_down", BrickPose(2, 4, 26, 22, 0, False), Grasp(0, 1))
    assert solve_chains(cell, cell.arms[0], chain[None]).ok[0]
    assert explain_chains(cell, cell.arms[0], chain[None], names)[0].failure == OK


def _cell_with_tool(length: float) -> Workcell:
    path = default_cell_path()
    spec = read_cell_spec(path)
    robots = tuple(r.model_copy(update={"tcp_beyond_flange_m": length}) for r in spec.robots)
    return Workcell.from_spec(spec.model_copy(update={"robots": robots}), root=path.parent)


def test_the_tool_length_is_one_number_per_arm(cell):
    q = np.radians([10.0, 20.0, 30.0, 40.0, 50.0, 60.0])
    assert all(r.tcp_beyond_flange_m == 0.183 for r in cell.spec.robots)
    for length in (0.183, 0.111):
        arm = _cell_with_tool(length).arms[0]
        flange = arm.chain.link_frames(q)["flange"]
        tcp = np.linalg.inv(flange) @ arm.chain.fk(q)
        assert np.allclose(tcp[:3, :3], np.eye(3), atol=1e-12)
        assert np.allclose(tcp[:3, 3], [0.0, 0.0, length], atol=1e-12)
        column, tip = arm.chain.shapes["tool"]
        sensor, tip_length = 0.0505, 0.04
        # the column still runs from the sensor's face to the tip, the tip to the centre point
        assert column.size[2] == pytest.approx(length - sensor - tip_length)
        assert column.origin[2, 3] == pytest.approx((length - sensor - tip_length) / 2)
        assert tip.size[2] == pytest.approx(tip_length)
        assert tip.origin[2, 3] == pytest.approx(length - sensor - tip_length / 2)
    # the default cell's value is the URDF as written
    written = Workcell.load(default_cell_path()).arms[0].chain
    assert np.allclose(written.fk(q), cell.arms[0].chain.fk(q), atol=1e-12)


def test_a_tool_length_the_chain_cannot_take_is_refused(cell):
    chain = cell.arms[0].chain
    with pytest.raises(ConfigError, match="is not on the chain"):
        with_tool_length(chain, "no_such_link", 0.1, "test")
    with pytest.raises(ConfigError, match="only fixed joints may follow"):
        with_tool_length(chain, "link_5", 0.1, "test")
    with pytest.raises(ConfigError, match="too short"):
        with_tool_length(chain, "flange", 0.04, "test")
