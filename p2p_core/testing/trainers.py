"""Conformance suite of ``p2p.trainers`` plugins (see :class:`p2p_core.learning.Trainer`).

Subclass it and provide a ``trainer`` set up for a few steps on a tiny model, and a
``dataset_dir`` (a folder written by :func:`p2p_core.learning.dataset.write_dataset`)::

    class TestMyTrainer(TrainerConformance):
        @pytest.fixture
        def trainer(self, tiny_model):
            return MyTrainer(MyTrainer.Params(base_model=str(tiny_model), max_steps=4))
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from p2p_core.learning.trainer import Trainer, TrainingRequest, TrainingResult
from p2p_core.testing.invariants import check_training_result


class TrainerConformance:
    """Every ``p2p.trainers`` plugin. Fixtures: ``trainer``, ``dataset_dir``."""

    def test_it_is_a_trainer_with_a_name(self, trainer: Any) -> None:
        assert isinstance(trainer, Trainer) and trainer.name

    def test_it_writes_the_model_and_its_result_and_logs_events(
            self, trainer: Any, dataset_dir: Path, tmp_path: Path) -> None:
        events: list[dict[str, Any]] = []
        request = TrainingRequest(dataset_dir=str(dataset_dir), output_dir=str(tmp_path))
        result = trainer.train(request, events.append)
        assert isinstance(result, TrainingResult)
        check_training_result(result, request, trainer=trainer.name)
        assert Path(result.model_dir).is_dir(), "the final model is a folder"
        assert TrainingResult.load(tmp_path / "training.json") == result
        assert events and all("event" in e for e in events), "every record names its event"
        assert events[-1]["event"] == "done"


__all__ = ["TrainerConformance"]
