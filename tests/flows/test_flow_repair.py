"""A design the sequencer finds no order for is repaired in the chain; the original stays."""

from __future__ import annotations

from pathlib import Path

from p2p_core.artifacts import AssemblySequence, RepairReport
from p2p_core.config import load_config
from p2p_core.formats import load_design

from p2p_test_support import structure_path


def test_the_chain_takes_the_repaired_design_on(prefect_api_url, tmp_path: Path):
    from p2p_flows.design_flow import run_design

    faucet = structure_path("apexmr_faucet")  # no order in the cell as given (docs/repair.md)
    config = load_config(None, overrides=["allocator=null"])
    summary = run_design(config, faucet, tmp_path)
    assert summary.repaired is True
    report = RepairReport.load(tmp_path / "repair.json")
    assert report.buildable and report.edits and report.edits[0].kind == "prop"
    sequence = AssemblySequence.load(tmp_path / "sequence.json")
    assert sequence.found and len(sequence.order) == len(report.design.bricks)
    original = load_design(faucet).design
    assert load_design(tmp_path / "best.json").design.bricks == original.bricks
    assert load_design(tmp_path / "repaired.json").design.bricks == report.design.bricks
    assert (tmp_path / "repaired.png").read_bytes().startswith(b"\x89PNG")  # after the edits
    given = AssemblySequence.load(tmp_path / "sequence-original.json")
    assert not given.found and given.unplaceable  # why the design as given could not be built


def test_with_no_repairer_the_design_stays_unbuildable(prefect_api_url, tmp_path: Path):
    from p2p_flows.design_flow import run_design

    config = load_config(None, overrides=["allocator=null", "repairer=null"])
    summary = run_design(config, structure_path("apexmr_faucet"), tmp_path)
    assert summary.repaired is False
    assert summary.error is not None and summary.error.startswith("sequence: no assembly")
    assert not (tmp_path / "repair.json").exists()
