"""Fuzzing the commands that read a config: the committed corpus of hostile configs
(``tests/data/fuzz_configs``) and Hypothesis documents, files, ``--set`` values and ``P2P__``
variables, through ``p2p check-config``, the up-front checks of ``p2p run --config`` and
``p2p batch`` (job files and their ``config:``).

The contract (DESIGN.md, command line): exit 0, or exit 2 with exactly one line on stderr and
no traceback; never a hang. Each run is in this process (the CLI's ``main``), in a worker
thread that must return within :data:`HANG_S`. ``p2p run`` and ``p2p batch`` never get to
run the pipeline: where they would start Prefect's server a tripwire stops them, and that
counts as the config accepted (exit 0).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from p2p_flows import temporary_server
from p2p_flows.cli.commands import batch as batch_command
from p2p_flows.cli.commands import run as run_command

from p2p_test_support import REPO, main_within

HANG_S = 30.0
CORPUS_DIR = REPO / "tests" / "data" / "fuzz_configs"
CORPUS = sorted(CORPUS_DIR.glob("*.yaml"))
ACCEPTED = {"ok_empty.yaml", "ok_merge_and_date_string.yaml"}


class Ran(BaseException):
    """Raised where the pipeline would start; not an Exception, so main lets it through."""


@pytest.fixture
def tripwire(monkeypatch: pytest.MonkeyPatch) -> None:
    def stop(*args: object, **kwargs: object) -> None:
        raise Ran

    monkeypatch.setattr(temporary_server, "start_temporary_server", stop)
    for command in (run_command, batch_command):  # no Prefect settings left in os.environ
        monkeypatch.setattr(command, "prefect_defaults", lambda **kwargs: None)
        # A server started ahead of the checks is none: the checks then run, and the
        # tripwire above is where the server would start.
        monkeypatch.setattr(command, "start_server_early", lambda: None, raising=False)


def p2p(capsys: pytest.CaptureFixture[str], *args: str | Path) -> tuple[int, str]:
    """``p2p ARGS`` in this process: (exit code, stderr); a tripwire reached is exit 0."""
    return main_within(args, HANG_S, success=(Ran,)), capsys.readouterr().err


def assert_contract(code: int, stderr: str, command: str) -> None:
    assert code in (0, 2), (code, stderr)
    assert "Traceback" not in stderr, stderr
    if code == 2:
        assert stderr.count("\n") == 1 and stderr.endswith("\n"), stderr
        assert stderr.startswith(f"p2p {command}: error: "), stderr
        assert "internal error" not in stderr, stderr


def config_commands(config: Path, tmp: Path) -> dict[str, list[str | Path]]:
    """Every command that reads a config file, with what it needs to get to the reading."""
    job = tmp / "job.yaml"
    job.write_text(json.dumps({"config": str(config), "items": [{"prompt": "a mug"}]}))
    return {
        "check-config": ["check-config", config],
        "run": ["run", "a small table", "--config", config, "--out", tmp / "runs"],
        "batch-config": ["batch", job, "--out", tmp / "runs"],  # the job's config: file
        "batch-job": ["batch", config, "--out", tmp / "runs"],  # the file as the job itself
    }


def check_all(capsys: pytest.CaptureFixture[str], config: Path, tmp: Path) -> list[int]:
    codes = []
    for name, argv in config_commands(config, tmp).items():
        code, err = p2p(capsys, *argv)
        assert_contract(code, err, str(argv[0]))
        if code == 2 and name != "batch-job":
            assert str(config) in err or "job.yaml" in err, err  # names the file
        codes.append(code)
    return codes


@pytest.mark.parametrize("path", CORPUS, ids=[p.name for p in CORPUS])
def test_every_corpus_config_keeps_the_contract(path, capsys, tmp_path, tripwire):
    started = time.perf_counter()
    codes = check_all(capsys, path, tmp_path)
    if path.name in ACCEPTED:
        assert codes[:3] == [0, 0, 0]
    else:
        assert codes[:3] == [2, 2, 2]
    assert path.name != "alias_bomb.yaml" or time.perf_counter() - started < 20


# YAML made of the pieces hostile configs use: real and wrong keys, odd scalars, tags,
# anchors and aliases, flow and block collections.
KEYS = st.sampled_from(["run", "seed", "heads", "generator", "name", "params", "world", "x",
                        "inventory", "plugins", "allow", "task_runner", "kind", "out_dir",
                        "items", "prompt", "config", "set", "<<", "a.b", "ränker", ""])
SCALARS = st.sampled_from([
    "0", "-1", "3", "64", "65", "1e400", ".nan", ".inf", "2024-01-01", "2001-12-14t21:59:43Z",
    "null", "~", "true", "no", "=", "'x'", '"\\u0000"', '"a\\nb"', "9" * 120, "0x1F", "0o17",
    "!!binary aGk=", "!!str 3", "!!int x", "!custom 1", "!!python/name:os.system", "*a",
    "[]", "{}", "[1, [2, [3]]]", "{name: procedural}", "&a [lol, lol]", "[*a, *a, *a]",
    "!!set {a, b}", "!!omap [a: 1]", "!!timestamp 2024-01-01", "|\n  block", "procedural",
])


@st.composite
def yaml_documents(draw: st.DrawFn, depth: int = 0) -> str:
    lines = []
    for _ in range(draw(st.integers(1, 4))):
        key = draw(KEYS)
        if depth < 2 and draw(st.booleans()):
            anchor = draw(st.sampled_from(["", "&a ", "&b "]))
            inner = draw(yaml_documents(depth + 1)).replace("\n", "\n  ")
            lines.append(f"{key}: {anchor}\n  {inner}")
        else:
            lines.append(f"{key}: {draw(SCALARS)}")
    return "\n".join(lines)


MUTATIONS = st.lists(st.tuples(st.integers(0, 10_000), st.sampled_from(
    ["", " ", "\n", ":", "-", "[", "{", "&a ", "*a", "!!set ", "\t", "'", "#", "\x00"])),
    max_size=4)


def mutated_default(cuts: list[tuple[int, str]]) -> str:
    text = (REPO / "configs" / "default.yaml").read_text()
    for position, piece in cuts:
        position %= len(text) + 1
        text = text[:position] + piece + text[position + 1:]
    return text


SETTINGS = settings(max_examples=25, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.function_scoped_fixture,
                                           HealthCheck.too_slow])


@SETTINGS
@given(text=st.one_of(yaml_documents(), MUTATIONS.map(mutated_default)))
def test_hypothesis_configs_keep_the_contract(text, capsys, tmp_path, tripwire):
    path = tmp_path / "fuzzed.yaml"
    path.write_text(text, encoding="utf-8")
    check_all(capsys, path, tmp_path)


@SETTINGS
@given(key=KEYS, subkey=KEYS, value=SCALARS, via=st.sampled_from(["set", "env"]))
def test_hypothesis_overrides_are_blamed_on_their_layer(key, subkey, value, via, capsys,
                                                        tmp_path, tripwire):
    config = CORPUS_DIR / "ok_empty.yaml"
    with pytest.MonkeyPatch.context() as patch:
        if via == "env":
            name = f"P2P__{key.upper()}__{subkey.upper()}"
            patch.setenv(name, value.replace("\x00", ""))
            extra: list[str] = []
            source = f"environment {name}"
        else:
            extra = ["--set", f"{key}.{subkey}={value}"]
            source = "--set "
        for argv in (["check-config", config, *extra],
                     ["run", "a small table", "--config", config, "--out", tmp_path, *extra]):
            code, err = p2p(capsys, *argv)
            assert_contract(code, err, str(argv[0]))
            assert str(config) not in err, err  # the file is valid: never to blame
            if code == 2:
                assert source in err, err


@pytest.mark.parametrize(("setting", "blamed"), [
    ([], "{file}: generator.params.x: unknown key"),
    (["--set", "generator.params.y=2"], "{file}: generator.params.x: unknown key; "
     "--set generator.params.y=2: generator.params.y: unknown key"),
    (["--set", "ranker.name=physcal"], "--set ranker.name=physcal: no p2p.rankers plugin"),
])
def test_a_plugin_problem_is_blamed_on_the_layer_that_chose_it(setting, blamed, capsys,
                                                               tmp_path, tripwire):
    path = tmp_path / "c.yaml"
    path.write_text("generator: {name: procedural, params: {x: 1}}\n")
    for argv in (["check-config", path], ["run", "a mug", "--config", path]):
        code, err = p2p(capsys, *argv, *setting)
        assert code == 2 and err.count("\n") == 1
        assert blamed.format(file=path) in err, err
