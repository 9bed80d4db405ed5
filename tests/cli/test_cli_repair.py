"""p2p repair: a design made buildable, one already buildable, one that stays unbuildable,
the --json keys, and one-line errors (exit 2) on bad input."""

from __future__ import annotations

import shutil
from collections import Counter
from pathlib import Path

from p2p_core.bricks import Brick
from p2p_core.formats import load_design

from p2p_test_support import run_cli, structure_path

JSON_KEYS = {
    "buildable", "changed", "edits", "bricks_changed", "share_changed", "voxels_added",
    "voxels_removed", "original", "repaired", "reason", "unplaceable", "sequence_found",
    "n_steps", "time_s", "rounds", "pictures",
}
EDIT_KEYS = {"kind", "targets", "bricks_removed", "bricks_added", "voxels_added",
             "voxels_removed", "note"}
TOWER = "2x4 (0,0,0)\n2x4 (0,0,1)\n2x4 (0,0,2)\n"


def _box(b: Brick) -> tuple[int, int, int, int, int]:
    return (b.x, b.y, b.z, b.h, b.w)


def _faucet(tmp_path: Path) -> tuple[Path, bytes]:
    shared = structure_path("apexmr_faucet")  # skips when the shared structures are absent
    path = tmp_path / "faucet.json"
    shutil.copyfile(shared, path)
    return path, shared.read_bytes()


def test_a_design_with_no_order_is_propped_into_one(tmp_path: Path) -> None:
    path, before = _faucet(tmp_path)
    out = tmp_path / "fixed.json"
    result = run_cli("repair", path, "--out", out, "--json", cwd=tmp_path)
    assert result.code == 0, result.stderr
    data = result.json()
    assert data["buildable"] is True and data["changed"] is True
    assert data["sequence_found"] is True
    assert len(data["edits"]) >= 1 and all(set(e) >= EDIT_KEYS for e in data["edits"])
    assert any(e["kind"] == "prop" for e in data["edits"])
    assert data["repaired"] == str(out) and data["original"] == str(path)
    assert path.read_bytes() == before                  # the input is never written
    original = load_design(path).design
    fixed = load_design(out).design
    assert fixed.source == original.source and fixed.license == original.license
    # every original brick is still there except those an edit removed
    old, new = Counter(map(_box, original.bricks)), Counter(map(_box, fixed.bricks))
    removed = sum(e["bricks_removed"] for e in data["edits"])
    added = sum(e["bricks_added"] for e in data["edits"])
    assert sum((old - new).values()) <= removed
    assert sum((new - old).values()) <= added
    assert len(fixed.bricks) == len(original.bricks) - removed + added
    assert data["n_steps"] == len(fixed.bricks)
    assert 0 < data["bricks_changed"] <= 0.25 * len(original.bricks)
    # the pictures before and after lie beside the fixed design, and differ
    pictures = data["pictures"]
    assert pictures == {"before": str(tmp_path / "fixed.before.png"),
                        "after": str(tmp_path / "fixed.after.png")}
    before_png, after_png = (Path(pictures[k]).read_bytes() for k in ("before", "after"))
    assert before_png.startswith(b"\x89PNG") and after_png.startswith(b"\x89PNG")
    assert before_png != after_png
    # the written design sequences on its own, with the same default config
    again = run_cli("sequence", out, "--json", cwd=tmp_path)
    assert again.code == 0 and again.json()["found"] is True


def test_human_output_is_a_summary_then_one_line_per_edit(tmp_path: Path) -> None:
    path, _ = _faucet(tmp_path)
    out = tmp_path / "fixed.ldr"
    result = run_cli("repair", path, "--out", out, cwd=tmp_path)
    assert result.code == 0, result.stderr
    lines = result.stdout.strip().splitlines()
    assert lines[0].startswith(f"{path}: buildable after 1 edit: ")
    assert lines[0].endswith(f"; wrote {out}")
    assert "prop for brick" in lines[1]
    assert out.exists() and "0 STEP" in out.read_text()   # one step per assembly step


def test_a_design_that_stays_unbuildable_is_an_answer_and_nothing_is_written(
        tmp_path: Path) -> None:
    path, _ = _faucet(tmp_path)
    out = tmp_path / "fixed.json"
    result = run_cli("repair", path, "--out", out, "--json",
                     "--set", "repairer.params.props=false", cwd=tmp_path)
    assert result.code == 0, result.stderr
    data = result.json()
    assert data["buildable"] is False and data["repaired"] is None and data["edits"] == []
    assert data["reason"] and data["unplaceable"]
    assert {"brick", "reason"} <= set(data["unplaceable"][0])
    assert not out.exists()
    human = run_cli("repair", path, "--out", out, "--set", "repairer.params.props=false",
                    cwd=tmp_path)
    assert human.code == 0 and "buildable: false" in human.stdout
    assert not out.exists()


def test_an_already_buildable_design_needs_no_edit(tmp_path: Path) -> None:
    path = tmp_path / "tower.txt"
    path.write_text(TOWER)
    out = tmp_path / "tower_fixed.txt"
    result = run_cli("repair", path, "--out", out, cwd=tmp_path)
    assert result.code == 0, result.stderr
    assert result.stdout.strip() == f"{path}: buildable as given (no edit); wrote {out}"
    assert out.read_text() == TOWER and path.read_text() == TOWER


def test_json_prints_exactly_one_document_with_the_keys(tmp_path: Path) -> None:
    path = tmp_path / "tower.txt"
    path.write_text(TOWER)
    out = tmp_path / "tower.json"
    result = run_cli("repair", path, "--out", out, "--json", "--seed", "4", cwd=tmp_path)
    assert result.code == 0, result.stderr
    assert len(result.stdout.strip().splitlines()) == 1
    data = result.json()
    assert set(data) >= JSON_KEYS
    assert data["buildable"] is True and data["changed"] is False and data["edits"] == []
    assert data["bricks_changed"] == 0 and data["voxels_added"] == data["voxels_removed"] == 0
    assert data["repaired"] == str(out) and data["n_steps"] == 3 and data["seed"] == 4
    assert data["pictures"] is None and not list(tmp_path.glob("*.png"))  # nothing changed
    assert len(load_design(out).design.bricks) == 3


def _one_line_exit_2(*args: str | Path, cwd: Path) -> str:
    result = run_cli("repair", *args, cwd=cwd)
    assert result.code == 2, result.stdout + result.stderr
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    return lines[0]


def test_bad_input_is_one_line_and_exit_2(tmp_path: Path) -> None:
    missing = _one_line_exit_2(tmp_path / "nope.json", "--out", tmp_path / "x.json",
                               cwd=tmp_path)
    assert "nope.json: no such file" in missing
    overlap = tmp_path / "overlap.txt"
    overlap.write_text("2x4 (0,0,0)\n2x2 (1,1,0)\n")
    assert "overlap at cell (1,1,0)" in _one_line_exit_2(overlap, "--out", tmp_path / "x.json",
                                                         cwd=tmp_path)
    tower = tmp_path / "tower.txt"
    tower.write_text(TOWER)
    same = _one_line_exit_2(tower, "--out", tmp_path / "." / "tower.txt", cwd=tmp_path)
    assert "is the input file" in same
    assert tower.read_text() == TOWER
    assert ".json" in _one_line_exit_2(tower, "--out", tmp_path / "parts.xml", cwd=tmp_path)
    assert not (tmp_path / "x.json").exists() and not (tmp_path / "parts.xml").exists()


def test_out_is_required() -> None:
    result = run_cli("repair", "design.json")
    assert result.code == 2 and "--out" in result.stderr
