"""The brickgpt generator, on the tiny random model, passes the generators' conformance
suite as an outside plugin's tests would run it."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from p2p_core import registry
from p2p_core.testing.design_stages import GeneratorConformance

QUICK = {"max_bricks": 6, "max_brick_rejections": 25, "max_regenerations": 1,
         "device": "cpu"}


class TestBrickGPTGenerator(GeneratorConformance):
    @pytest.fixture
    def generator(self, tiny_model_dir: Path) -> Any:
        return registry.create("generator", "brickgpt", {"model": str(tiny_model_dir), **QUICK})
