"""Config YAML: what no config may hold is one ConfigError naming the file, line and key."""

from __future__ import annotations

import os
import re
import time

import pytest

from p2p_core.batch import load_batch_job
from p2p_core.config import load_config
from p2p_core.errors import ConfigError

from p2p_test_support import REPO

CORPUS = REPO / "tests" / "data" / "fuzz_configs"


def test_an_alias_bomb_is_refused_at_once():
    start = time.perf_counter()
    with pytest.raises(ConfigError, match=r"alias_bomb.yaml:\d+: \w: aliases expand to more"):
        load_config(CORPUS / "alias_bomb.yaml")
    assert time.perf_counter() - start < 1.0


@pytest.mark.parametrize(("name", "says"), [
    ("binary_tag.yaml", r":2: run.seed: the tag !!binary is not allowed"),
    ("set_tag.yaml", r":1: run: the tag !!set is not allowed"),
    ("python_tag.yaml", r":2: run.seed: the tag !!python/object/apply:os.system"),
    ("self_alias.yaml", r":1: run.x: an alias that contains itself"),
    ("deep_nesting.yaml", r":1: nested deeper than 64 levels"),
    ("huge_integer.yaml", r":2: run.seed: an integer of 107 characters"),
    ("date_seed.yaml", r": run.seed: Input should be a valid integer"),
    ("newline_key.yaml", r': run."seed\\nheads": unknown key'),
    ("bad_explicit_tags.yaml", r":2: run.seed: 'x' is not a valid !!int"),
])
def test_what_no_config_may_hold_names_file_line_and_key(name, says):
    with pytest.raises(ConfigError) as caught:
        load_config(CORPUS / name)
    message = str(caught.value)
    assert message.startswith(str(CORPUS / name)) and "\n" not in message
    assert re.search(re.escape(name) + says, message), message


def test_dates_stay_strings_and_merge_keys_work():
    config = load_config(CORPUS / "ok_merge_and_date_string.yaml")
    assert config.run.out_dir == "2024-01-01"
    assert config.ranker is not None and config.ranker.name == "physical"


@pytest.mark.parametrize("special", ["/dev/zero", "fifo", "folder"])
def test_special_files_are_refused_without_reading_them(tmp_path, special):
    path = tmp_path / special
    if special == "fifo":
        os.mkfifo(path)
    elif special == "folder":
        path.mkdir()
    else:
        path = tmp_path / "zero.yaml"
        path.symlink_to("/dev/zero")
    with pytest.raises(ConfigError, match=r"cannot read config \((not a regular file|a folder)"):
        load_config(path)


def test_a_batch_job_is_read_with_the_same_bounds(tmp_path):
    job = tmp_path / "job.yaml"
    job.write_text((CORPUS / "alias_bomb.yaml").read_text().replace("i: &i", "items: &i"))
    with pytest.raises(ConfigError, match=r"job.yaml:\d+: .*aliases expand to more"):
        load_batch_job(job)
