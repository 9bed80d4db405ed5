"""Every shared real structure loads, matches its README, and survives format round trips."""

from __future__ import annotations

import re

import pytest

from p2p_core.errors import DesignError
from p2p_core.formats import load_design, save_design
from p2p_core.geometry import DesignGeometry

from p2p_test_support import STRUCTURES, all_structure_names, structure_path

README_ROW = re.compile(r"\| `([\w\-]+)\.json` \| (\d+)[^|]*\| (\d+)x(\d+)x(\d+) \|")


def readme_rows() -> dict[str, tuple[int, tuple[int, int, int]]]:
    text = (STRUCTURES / "README.md").read_text()
    return {
        m.group(1): (int(m.group(2)), (int(m.group(3)), int(m.group(4)), int(m.group(5))))
        for m in README_ROW.finditer(text)
    }


GOOD = [n for n in all_structure_names() if "OVERLAP" not in n]


def test_the_readme_lists_every_structure():
    if not (STRUCTURES / "README.md").is_file():  # as every other shared-structure test does
        pytest.skip(f"shared structures not found at {STRUCTURES} (set P2P_STRUCTURES)")
    assert set(readme_rows()) == set(all_structure_names())


@pytest.mark.parametrize("name", GOOD)
def test_structure_loads_with_the_counts_and_extent_of_its_readme(name):
    design = load_design(structure_path(name)).design
    count, extent = readme_rows()[name]
    assert len(design.bricks) == count
    assert DesignGeometry(design).extent() == extent
    assert design.source and design.license


def test_overlap_file_is_rejected_naming_two_bricks_and_a_cell():
    with pytest.raises(DesignError) as info:
        load_design(structure_path("nelegolizer_simple_mountain_OVERLAP"))
    assert re.search(r"bricks \d+ \(.+\) and \d+ \(.+\) overlap at cell \(\d+,\d+,\d+\)",
                     str(info.value))


def brick_set(design):
    return sorted((b.h, b.w, b.x, b.y, b.z) for b in design.bricks)


@pytest.mark.parametrize("name", GOOD)
def test_json_to_ldraw_to_text_to_json_keeps_the_brick_set(name, tmp_path):
    original = load_design(structure_path(name)).design
    save_design(original, tmp_path / "a.ldr")
    via_ldraw = load_design(tmp_path / "a.ldr").design
    save_design(via_ldraw, tmp_path / "b.txt")
    via_text = load_design(tmp_path / "b.txt").design
    save_design(via_text, tmp_path / "c.json")
    final = load_design(tmp_path / "c.json").design
    assert brick_set(final) == brick_set(original)


@pytest.mark.parametrize("name", ["apexmr_faucet_pedestal", "brickgpt_demo_chair1"])
def test_json_round_trip_keeps_fixed_bricks_and_provenance(name, tmp_path):
    original = load_design(structure_path(name)).design
    save_design(original, tmp_path / "copy.json")
    copy = load_design(tmp_path / "copy.json").design
    assert copy.bricks == original.bricks
    assert (copy.source, copy.license) == (original.source, original.license)
