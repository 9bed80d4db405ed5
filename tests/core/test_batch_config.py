"""A batch item's config: --config, the job's config:, P2P__ variables, --set, the item's
set: and seed, in that order; each problem blamed on the layer that set it."""

from __future__ import annotations

import pytest

from p2p_core.batch import BatchJob
from p2p_core.batch_config import CommandLayers, batch_config
from p2p_core.errors import ConfigError


def two_items(config: object = None) -> BatchJob:
    return BatchJob.model_validate({"config": config, "items": [
        {"id": "plain", "prompt": "a mug"},
        {"id": "own", "prompt": "a mug", "seed": 9, "set": {"run.heads": 5}},
    ]})


def test_the_layers_stack_lowest_first(tmp_path):
    cli = tmp_path / "cli.yaml"
    cli.write_text("run: {seed: 1, heads: 3, max_candidates_tried: 2}\nranker: null\n")
    job = two_items({"run": {"seed": 2, "heads": 7}})
    layers = CommandLayers(str(cli), ("run.heads=4",))
    plain, _ = batch_config(job, tmp_path, layers, {}, job.items[0])
    assert plain.ranker is None and plain.run.max_candidates_tried == 2  # --config
    assert plain.run.seed == 2  # the job's config: beats the file it is run with
    assert plain.run.heads == 4  # --set beats every file
    own, _ = batch_config(job, tmp_path, layers, {}, job.items[1])
    assert (own.run.seed, own.run.heads) == (9, 5)  # the item's own seed and set: win
    env = {"P2P__RUN__HEADS": "6"}
    assert batch_config(job, tmp_path, CommandLayers(str(cli)), env, job.items[0])[0].run.heads == 6
    assert batch_config(job, tmp_path, layers, env, job.items[0])[0].run.heads == 4


def test_without_command_line_layers_the_job_config_is_the_base(tmp_path):
    (tmp_path / "job-config.yaml").write_text("run: {seed: 11}\n")
    job = two_items("job-config.yaml")
    config, _ = batch_config(job, tmp_path, CommandLayers(), {}, job.items[0])
    assert config.run.seed == 11


@pytest.mark.parametrize(("cli_text", "job_config", "overrides", "item_set", "blamed"), [
    ("run: {heads: 0}\n", None, (), {}, "cli.yaml: run.heads"),
    ("run: {seed: 1}\n", {"run": {"heads": 0}}, (), {}, "config: run.heads"),
    (None, None, ("run.heads=0",), {}, "--set run.heads=0: run.heads"),
    ("run: {heads: 0}\n", None, ("run.heads=0",), {}, "--set run.heads=0: run.heads"),
    (None, {"run": {"heads": 2}}, (), {"run.heads": 0}, "set run.heads=0: run.heads"),
])
def test_a_bad_value_is_blamed_on_its_layer(tmp_path, cli_text, job_config, overrides,
                                            item_set, blamed):
    cli = None
    if cli_text is not None:
        cli = tmp_path / "cli.yaml"
        cli.write_text(cli_text)
    job = BatchJob.model_validate({"config": job_config,
                                   "items": [{"prompt": "a mug", "set": item_set}]})
    layers = CommandLayers(str(cli) if cli else None, overrides)
    with pytest.raises(ConfigError, match=blamed.replace(".", r"\.")) as caught:
        batch_config(job, tmp_path, layers, {}, job.items[0])
    assert "\n" not in str(caught.value)


def test_a_plugin_chosen_by_the_job_is_blamed_on_the_job(tmp_path):
    cli = tmp_path / "cli.yaml"
    cli.write_text("run: {seed: 1}\n")
    job = two_items({"generator": {"name": "procedural", "params": {"layouts": 0}}})
    _, sources = batch_config(job, tmp_path, CommandLayers(str(cli), ("ranker=null",)), {},
                              job.items[0])
    assert sources.of("generator", "params") == "config"
    assert sources.of("ranker") == "--set ranker=null"
    assert sources.of("stability") == str(cli)
