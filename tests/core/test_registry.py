"""Plugin discovery through entry points, allow/deny lists, did-you-mean."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from p2p_core import registry
from p2p_core.errors import ConfigError, PluginNotFoundError

from p2p_test_support import run_cli

PLUGIN_PKG = Path(__file__).resolve().parents[1] / "plugin_pkg"


def test_unknown_name_lists_installed_names_and_suggests_the_closest():
    with pytest.raises(PluginNotFoundError) as info:
        registry.load_class("stability", "piqq")
    message = str(info.value)
    assert "no p2p.stability plugin named 'piqq'" in message
    assert "connectivity" in message and "did you mean 'piqp'?" in message


def test_deny_list_hides_a_plugin_and_says_so():
    with pytest.raises(PluginNotFoundError, match="excluded by the allow/deny lists"):
        registry.load_class("stability", "connectivity", deny=["connectivity"])
    names = {p.name for p in registry.installed("stability", allow=["connectivity"])}
    assert names == {"connectivity"}


def test_unknown_stage_is_a_config_error():
    with pytest.raises(ConfigError, match="unknown plugin stage"):
        registry.installed("painter")


def test_bad_params_name_the_key_path():
    class Plugin:
        from pydantic import BaseModel, ConfigDict

        class Params(BaseModel):
            model_config = {"extra": "forbid", "frozen": True}
            tolerance: float = 1e-7

    with pytest.raises(ConfigError, match=r"stability.params.tolerance"):
        registry.validate_params(Plugin, {"tolerance": "tiny"}, where="stability")
    with pytest.raises(ConfigError, match=r"stability.params.colour"):
        registry.validate_params(Plugin, {"colour": 1}, where="stability")


@pytest.fixture(scope="module")
def plugin_site(tmp_path_factory) -> Path:
    """The example plugin package installed (as a user would) into a private folder."""
    target = tmp_path_factory.mktemp("site")
    work = tmp_path_factory.mktemp("src") / "pkg"
    shutil.copytree(PLUGIN_PKG, work)
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation",
         "--disable-pip-version-check", "--target", str(target), str(work)],
        check=True, capture_output=True, timeout=300,
    )
    return target


def test_an_outside_package_is_discovered_through_its_entry_points(plugin_site):
    result = run_cli("plugins", "--json", env={"PYTHONPATH": str(plugin_site)})
    assert result.code == 0, result.stderr
    rows = {(p["group"], p["name"]): p for p in result.json()["plugins"]}
    example = rows[("p2p.stability", "always-stable-example")]
    assert example["distribution"] == "p2p-example-plugin"
    assert example["version"] == "0.3.0"
    assert ("p2p.stability", "piqp") in rows


def test_an_outside_plugin_is_chosen_in_config_and_validated(plugin_site, tmp_path):
    config = tmp_path / "c.yaml"
    config.write_text("stability:\n  name: always-stable-example\n  params: {margin: 0.5}\n")
    ok = run_cli("check-config", str(config), "--json", env={"PYTHONPATH": str(plugin_site)})
    assert ok.code == 0, ok.stderr
    assert ok.json()["stages"]["stability"] == "always-stable-example"
    bad = run_cli("check-config", str(config), "--set", "stability.params.margin=2",
                  env={"PYTHONPATH": str(plugin_site)})
    assert bad.code == 2
    assert "stability.params.margin" in bad.stderr


class _Entry:
    """An installed entry point whose class is given (no package needs installing)."""

    def __init__(self, name: str, cls: type) -> None:
        self.name, self.value, self.dist, self._cls = name, "x:y", None, cls

    def load(self) -> type:
        return self._cls


def test_a_plugin_without_its_stage_protocols_method_fails_when_it_loads(monkeypatch):
    class NotAChecker:
        name = "broken"

        def verify(self, design):  # the verb of StabilityChecker is ``check``
            return None

    monkeypatch.setattr(registry, "_entry_points", lambda group: [_Entry("broken", NotAChecker)])
    with pytest.raises(PluginNotFoundError) as info:
        registry.load_class("stability", "broken")
    message = str(info.value)
    assert "\n" not in message
    assert "p2p.stability plugin 'broken'" in message and "StabilityChecker" in message
    assert "no check method" in message


def test_a_robot_backend_names_every_method_it_lacks(monkeypatch):
    class HalfARobot:
        def world(self, design):
            return None

    monkeypatch.setattr(registry, "_entry_points", lambda group: [_Entry("half", HalfARobot)])
    with pytest.raises(PluginNotFoundError, match="no execute method"):
        registry.create("robot", "half")


def test_every_installed_plugin_satisfies_its_stage_protocol():
    for plugin in registry.installed():
        registry.load_class(plugin.group, plugin.name)  # raises for one that does not


def test_a_plugin_of_another_api_version_fails_to_load_and_says_both(monkeypatch):
    class Future:
        API_VERSION = 2

        def check(self, design, request=None):
            return None

    monkeypatch.setattr(registry, "_entry_points", lambda group: [_Entry("future", Future)])
    with pytest.raises(PluginNotFoundError, match="plugin API 2, this p2p has 1"):
        registry.load_class("stability", "future")


def test_a_constructor_that_takes_a_stage_gets_that_stages_plugin(monkeypatch):
    class Ranker:
        def __init__(self, params, *, stability=None):
            self.stability = stability

        def rank(self, prompt, candidates):
            return None

    class Plain:
        def __init__(self, params):
            pass

        def rank(self, prompt, candidates):
            return None

    built = []
    monkeypatch.setattr(registry, "_entry_points",
                        lambda group: [_Entry("takes", Ranker), _Entry("plain", Plain)])
    inject = {"stability": lambda: built.append(1) or "the run's checker"}
    assert registry.create("ranker", "takes", inject=inject).stability == "the run's checker"
    registry.create("ranker", "plain", inject=inject)
    assert built == [1]  # a constructor that does not take it never builds it
