"""The CLIP ranker, on a tiny random CLIP built and loaded here through the real code path."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from p2p_core.artifacts import Candidate
from p2p_core.bricks import Brick, BrickDesign
from p2p_core.errors import ConfigError
from p2p_core.protocols import Ranker
from p2p_plugins.rank_clip import ClipParams, ClipRanker, missing_files
from p2p_plugins.rank_clip.tiny import save_tiny_clip

pytestmark = pytest.mark.slow  # builds a model: transformers' import alone takes seconds

TOWER = BrickDesign(bricks=(Brick(h=2, w=4, x=0, y=0, z=0), Brick(h=2, w=2, x=0, y=0, z=1)))
WALL = BrickDesign(bricks=tuple(Brick(h=1, w=4, x=k, y=0, z=0) for k in range(6)))


@pytest.fixture(scope="module")
def tiny_clip(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return save_tiny_clip(tmp_path_factory.mktemp("clip") / "tiny")


def _ranker(folder: Path, **params: object) -> ClipRanker:
    return ClipRanker(ClipParams(model=str(folder), render_size=48, **params))  # type: ignore[arg-type]


def _candidates() -> list[Candidate]:
    return [Candidate(prompt="a tower", design=d, generator="test", seed=k, stable=True)
            for k, d in enumerate((TOWER, WALL))]


def test_scores_are_the_mean_similarity_over_views(tiny_clip: Path) -> None:
    ranker = _ranker(tiny_clip, views=("iso", "top", "90:20"))
    assert isinstance(ranker, Ranker)
    ranking = ranker.rank("a tower", _candidates())
    assert ranking.ranker == "clip" and ranking.views == ("iso", "top", "90:20")
    assert ranking.entries[0].score >= ranking.entries[1].score
    for entry in ranking.entries:
        per_view = [entry.terms[f"clip[{v}]"] for v in ("iso", "top", "90:20")]
        assert all(-1.0 <= s <= 1.0 for s in per_view)
        assert entry.terms["clip"] == pytest.approx(sum(per_view) / 3)
        assert entry.score == pytest.approx(entry.terms["clip"])
    assert ranker.rank("a tower", _candidates()).entries[0].score == ranking.entries[0].score


def test_unstable_and_empty_candidates_go_last(tiny_clip: Path) -> None:
    shaky = Candidate(prompt="a tower", design=TOWER, generator="test", seed=5, stable=False)
    empty = Candidate(prompt="a tower", design=BrickDesign(), generator="test", seed=6)
    ranking = _ranker(tiny_clip, views=("iso",)).rank("a tower", [shaky, empty, *_candidates()])
    assert [e.candidate for e in ranking.entries][-2:] == [1, 0]
    assert ranking.entries[-1].terms["unstable_penalty"] == -2.0


def test_an_incomplete_model_folder_names_the_missing_file(
    tiny_clip: Path, tmp_path: Path
) -> None:
    broken = tmp_path / "broken"
    shutil.copytree(tiny_clip, broken)
    (broken / "tokenizer.json").unlink()
    assert missing_files(broken) == ["tokenizer (tokenizer.json or vocab.json + merges.txt)"]
    with pytest.raises(ConfigError, match=r"incomplete: missing tokenizer \(tokenizer\.json"):
        _ranker(broken).rank("a tower", _candidates())
    (broken / "model.safetensors").unlink()
    with pytest.raises(ConfigError, match=r"model\.safetensors"):
        _ranker(broken).rank("a tower", _candidates())


def test_a_missing_folder_or_uncached_hub_id_is_a_config_error(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="does not exist"):
        _ranker(tmp_path / "nowhere").rank("a tower", _candidates())
    offline = ClipRanker(ClipParams(model="p2p-test/no-such-clip-model", local_files_only=True))
    with pytest.raises(ConfigError, match="no-such-clip-model"):
        offline.rank("a tower", _candidates())


def test_bad_params_fail_when_the_ranker_is_built() -> None:
    with pytest.raises(Exception, match="unknown view"):
        ClipRanker(ClipParams(views=("sideways",)))
    with pytest.raises(ConfigError, match="prompt_template"):
        ClipRanker(ClipParams(prompt_template="no placeholder"))


def test_a_model_folder_with_pickled_weights_only_is_refused(tiny_clip: Path,
                                                              tmp_path: Path) -> None:
    import shutil

    from p2p_core.errors import ConfigError
    from p2p_plugins.rank_clip.model import load_clip

    pickled = tmp_path / "pickled"
    shutil.copytree(tiny_clip, pickled)
    (pickled / "model.safetensors").rename(pickled / "pytorch_model.bin")
    with pytest.raises(ConfigError, match=r"pytorch_model\.bin is a pickle.*safetensors"):
        load_clip(str(pickled), local_files_only=True)
