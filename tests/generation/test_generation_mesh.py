"""The mesh generator: meshes built with trimesh become stable designs with IoU >= 0.6."""

from __future__ import annotations

import pytest
import trimesh

from p2p_core import registry
from p2p_core.bricks import DEFAULT_INVENTORY, WorldSize
from p2p_core.errors import InputError
from p2p_core.generation.constraints import Constraints
from p2p_core.validation import design_problems
from p2p_plugins.gen_mesh import MeshGenerator


def _chair() -> trimesh.Trimesh:
    parts = [trimesh.creation.box(extents=(1, 1, 0.15)).apply_translation((0, 0, 0.5))]
    for sx in (-0.42, 0.42):
        for sy in (-0.42, 0.42):
            parts.append(trimesh.creation.box(extents=(0.16, 0.16, 0.5))
                         .apply_translation((sx, sy, 0.25)))
    parts.append(trimesh.creation.box(extents=(1, 0.15, 0.7)).apply_translation((0, 0.425, 0.9)))
    return trimesh.util.concatenate(parts)


MESHES = {
    "box.obj": lambda: trimesh.creation.box(extents=(2, 1, 1)),
    "cylinder.stl": lambda: trimesh.creation.cylinder(radius=1, height=2, sections=48),
    "chair.ply": _chair,
}


@pytest.fixture(scope="module")
def piqp():
    return registry.create("stability", "piqp")


@pytest.mark.parametrize("name", sorted(MESHES))
def test_meshes_become_stable_designs_that_match_the_shape(tmp_path, piqp, name):
    path = tmp_path / name
    MESHES[name]().export(path)
    generator = registry.create("generator", "mesh", {"size": 12})
    candidate = generator.generate(str(path), 0, Constraints(stability=piqp))
    assert candidate.stable is True and piqp.check(candidate.design).stable
    assert design_problems(candidate.design, DEFAULT_INVENTORY, WorldSize()) == []
    assert candidate.metrics["voxel_iou"] >= 0.6 and candidate.metrics["fine_iou"] >= 0.6
    assert candidate.confidence == candidate.metrics["voxel_iou"]
    assert max(b.x + b.h for b in candidate.design.bricks) <= 20


def test_the_chair_keeps_its_legs_apart(tmp_path, piqp):
    path = tmp_path / "chair.glb"
    _chair().export(path)
    generator = MeshGenerator(MeshGenerator.Params(up_axis="z", size=14))
    design = generator.generate(str(path), 1, Constraints(stability=piqp)).design
    ground = {(i, j) for b in design.bricks if b.z == 0 for i, j, _ in b.cells()}
    xs, ys = [i for i, _ in ground], [j for _, j in ground]
    box = (max(xs) - min(xs) + 1) * (max(ys) - min(ys) + 1)
    assert len(ground) < 0.5 * box  # four feet, not a solid footprint


def test_hollow_fill_keeps_only_the_shell(tmp_path, piqp):
    path = tmp_path / "box.stl"
    trimesh.creation.box(extents=(1, 1, 1)).export(path)
    constraints = Constraints(stability=piqp)
    solid = MeshGenerator(MeshGenerator.Params(size=10)).generate(str(path), 0, constraints)
    hollow = MeshGenerator(MeshGenerator.Params(size=10, fill="hollow")).generate(
        str(path), 0, constraints)
    assert hollow.metrics["mesh_voxels"] < solid.metrics["mesh_voxels"]
    assert hollow.stable


def test_the_mesh_path_can_come_from_params(tmp_path, piqp):
    path = tmp_path / "box.obj"
    trimesh.creation.box(extents=(1, 1, 1)).export(path)
    generator = MeshGenerator(MeshGenerator.Params(mesh_path=str(path), size=6))
    candidate = generator.generate("my box", 0, Constraints(stability=piqp))
    assert candidate.prompt == "my box" and candidate.design.meta["mesh"] == str(path)


@pytest.mark.parametrize("bad", ["missing.obj", "notes.txt"])
def test_missing_or_unknown_files_are_input_errors(tmp_path, piqp, bad):
    (tmp_path / "notes.txt").write_text("hello")
    with pytest.raises(InputError):
        MeshGenerator().generate(str(tmp_path / bad), 0, Constraints(stability=piqp))


def test_with_a_sequencer_the_chair_comes_with_an_order_that_replays(tmp_path, piqp):
    from p2p_core.sequencing import replay_sequence
    from p2p_plugins.seq_disassembly import DisassemblyParams, DisassemblySequencer

    path = tmp_path / "chair.ply"
    _chair().export(path)
    cell = DisassemblySequencer(DisassemblyParams(
        time_budget_s=20, small_press=True, support_from_below_min_layer=7,
        top_hold_min_distance_studs=16))
    generator = registry.create("generator", "mesh", {"size": 10})
    candidate = generator.generate(str(path), 0, Constraints(stability=piqp, sequencer=cell))
    order = candidate.build_order
    assert order is not None and order.found, order.reason if order else None
    assert sorted(order.order) == candidate.design.movable_indices
    assert replay_sequence(candidate.design, order, piqp, tool_side_studs=3).ok
    assert "buildability_edits" in candidate.metrics
