"""The built-in generators, ranker, sequencer and repairer (and the ``lp`` stability
plugin, whose siblings run the suite in tests/physics) pass their stage's conformance
suite, as an outside plugin's tests would run it."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from p2p_core import registry
from p2p_core.testing.conformance import StabilityConformance
from p2p_core.testing.design_stages import (
    GeneratorConformance,
    RankerConformance,
    RepairerConformance,
    SequencerConformance,
)


class TestLpStability(StabilityConformance):
    @pytest.fixture
    def checker(self) -> Any:
        return registry.create("stability", "lp")


class TestProceduralGenerator(GeneratorConformance):
    @pytest.fixture
    def generator(self) -> Any:
        return registry.create("generator", "procedural")


class TestProceduralGeneratorWithPiqp(GeneratorConformance):
    """The same suite judged by a real solver instead of the graph-only fake."""

    @pytest.fixture
    def generator(self) -> Any:
        return registry.create("generator", "procedural")

    @pytest.fixture
    def stability(self) -> Any:
        return registry.create("stability", "piqp")


class TestMeshGenerator(GeneratorConformance):
    @pytest.fixture
    def generator(self) -> Any:
        return registry.create("generator", "mesh", {"size": 6})

    @pytest.fixture
    def prompt(self, tmp_path: Path) -> str:
        trimesh = pytest.importorskip("trimesh")
        path = tmp_path / "box.obj"
        trimesh.creation.box(extents=(2, 1, 1)).export(path)
        return str(path)


class TestPhysicalRanker(RankerConformance):
    @pytest.fixture
    def ranker(self) -> Any:
        return registry.create("ranker", "physical")


class TestDisassemblySequencer(SequencerConformance):
    @pytest.fixture
    def sequencer(self) -> Any:
        return registry.create("sequencer", "disassembly")


class TestDisassemblySequencerWithPiqp(SequencerConformance):
    @pytest.fixture
    def sequencer(self) -> Any:
        return registry.create("sequencer", "disassembly")

    @pytest.fixture
    def stability(self) -> Any:
        return registry.create("stability", "piqp")


class TestRetileRepairer(RepairerConformance):
    @pytest.fixture
    def repairer(self) -> Any:
        return registry.create("repairer", "retile")

    @pytest.fixture
    def sequencer(self) -> Any:
        return registry.create("sequencer", "disassembly")
