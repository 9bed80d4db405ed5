"""What the Prefect UI shows of a run: task runs named for their head or candidate, a
ranking artifact whose pictures load there (inline, no relative paths), and deployment
parameters described from the flow docstrings."""

from __future__ import annotations

import base64
import io
import re

from PIL import Image

from p2p_core.artifacts import Ranking
from p2p_core.artifacts.ranking import RankedCandidate
from p2p_flows import tasks
from p2p_flows.design_flow import plan_design
from p2p_flows.eval_flow import p2p_eval
from p2p_flows.prompt_flow import prompt_to_product
from p2p_flows.thumbnails import thumbnail_data_uri
from p2p_flows.train_flow import p2p_train


def test_task_runs_are_named_for_their_head_or_candidate():
    assert tasks.named(tasks.generate, "head-3").task_run_name == "generate-head-3"
    sequence = tasks.named(tasks.sequence, "c5-")
    assert sequence.task_run_name == "sequence-c5"
    assert sequence.name == "sequence"  # the cache keys are made from the task's name
    assert sequence.cache_policy is tasks.sequence.cache_policy
    assert tasks.named(tasks.verify, "") is tasks.verify  # a design run: no candidates


def _png(size: int) -> bytes:
    out = io.BytesIO()
    Image.new("RGB", (size, size), (200, 30, 30)).save(out, format="PNG")
    return out.getvalue()


def test_the_ranking_artifact_carries_its_pictures_inline():
    ranking = Ranking(ranker="physical", prompt="a tower", entries=(
        RankedCandidate(candidate=1, score=0.9), RankedCandidate(candidate=0, score=0.5),
    )).with_renders({0: "candidates/0.png", 1: "candidates/1.png"})
    uri = thumbnail_data_uri(_png(512))
    assert uri.startswith("data:image/png;base64,")
    with Image.open(io.BytesIO(base64.b64decode(uri.split(",", 1)[1]))) as small:
        assert max(small.size) <= 128
    page = ranking.to_markdown(image_urls={0: uri, 1: uri})
    assert "candidates/" not in page  # the UI cannot reach the run folder
    assert len(re.findall(r"!\[candidate \d \(rank \d\)\]\(data:image/png;base64,", page)) == 2
    assert thumbnail_data_uri(b"not a picture") == ""
    assert "(candidates/1.png)" in ranking.to_markdown()  # a page beside the files


def test_deployment_parameters_are_described_from_the_docstrings():
    for flow in (prompt_to_product, plan_design, p2p_train, p2p_eval):
        properties = flow.parameters.properties
        missing = [name for name, schema in properties.items() if not schema.get("description")]
        assert not missing, (flow.name, missing)
    prompt = prompt_to_product.parameters.properties["prompt"]["description"]
    assert prompt.startswith("What to build, in words")
