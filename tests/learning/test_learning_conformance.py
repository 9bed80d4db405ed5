"""The causal_lm trainer, on the tiny model and data folder, passes the trainers'
conformance suite as an outside plugin's tests would run it."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from p2p_core import registry
from p2p_core.testing.trainers import TrainerConformance


class TestCausalLMTrainer(TrainerConformance):
    @pytest.fixture
    def trainer(self, tiny_base: Path) -> Any:
        return registry.create("trainer", "causal_lm", {
            "base_model": str(tiny_base), "method": "full", "batch_size": 4, "grad_accum": 1,
            "warmup_steps": 0, "max_steps": 2, "eval_every": 2, "eval_examples": 2,
            "save_every": 2, "device": "cpu"})

    @pytest.fixture
    def dataset_dir(self, tiny_data: Path) -> Path:
        return tiny_data
