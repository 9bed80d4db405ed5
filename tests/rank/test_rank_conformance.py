"""The CLIP ranker, on a tiny random CLIP, passes the rankers' conformance suite as an
outside plugin's tests would run it."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from p2p_core.testing.design_stages import RankerConformance

pytestmark = pytest.mark.slow  # builds a model: transformers' import alone takes seconds


@pytest.fixture(scope="module")
def tiny_clip(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from p2p_plugins.rank_clip.tiny import save_tiny_clip

    return save_tiny_clip(tmp_path_factory.mktemp("clip") / "tiny")


class TestClipRanker(RankerConformance):
    @pytest.fixture
    def ranker(self, tiny_clip: Path) -> Any:
        from p2p_plugins.rank_clip import ClipParams, ClipRanker

        return ClipRanker(ClipParams(model=str(tiny_clip), render_size=48))
