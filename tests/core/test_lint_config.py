"""The lint step's configuration: mypy sees every package under its installed name, and
pre-commit runs the same steps as CI with local tools only."""

from __future__ import annotations

import subprocess
import tomllib

import yaml

from p2p_test_support import REPO

PYPROJECT = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))


def test_mypy_finds_each_package_in_the_folder_setuptools_installs_it_from():
    mypy, folders = PYPROJECT["tool"]["mypy"], PYPROJECT["tool"]["setuptools"]["package-dir"]
    assert set(mypy["packages"]) == set(folders)
    for package, folder in folders.items():
        seen_at = REPO / package
        if not seen_at.is_dir():  # a folder named otherwise: a link on mypy's path
            seen_at = REPO / mypy["mypy_path"] / package
        assert seen_at.resolve() == (REPO / folder).resolve(), package


def test_pre_commit_runs_ci_lint_steps_with_local_tools():
    config = yaml.safe_load((REPO / ".pre-commit-config.yaml").read_text(encoding="utf-8"))
    hooks = [hook for repo in config["repos"] for hook in repo["hooks"]]
    assert {repo["repo"] for repo in config["repos"]} == {"local"}  # nothing to download
    assert [hook["entry"] for hook in hooks] == [
        "scripts/lint.sh ruff", "scripts/lint.sh mypy", "scripts/lint.sh imports"]
    assert "bash scripts/lint.sh" in (REPO / "scripts" / "test.sh").read_text(encoding="utf-8")


def test_the_lint_script_refuses_an_unknown_step_in_one_line():
    result = subprocess.run(["bash", str(REPO / "scripts" / "lint.sh"), "pylint"],
                            capture_output=True, text=True, timeout=30)
    assert result.returncode == 2
    assert result.stderr == "scripts/lint.sh: unknown step 'pylint' (ruff, mypy, imports)\n"
