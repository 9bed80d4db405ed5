"""pyproject's package-data names only files that exist, so a wheel ships what the code reads."""

from __future__ import annotations

import tomllib

from p2p_test_support import REPO


def test_every_package_data_pattern_matches_a_file():
    project = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))
    setuptools = project["tool"]["setuptools"]
    folders = setuptools["package-dir"]
    for package, patterns in setuptools["package-data"].items():
        top, *inner = package.split(".")
        folder = REPO / folders.get(top, top) / "/".join(inner)
        for pattern in patterns:
            found = [p for p in folder.glob(pattern) if p.is_file()]
            assert found, f"package-data of {package}: {pattern!r} matches no file in {folder}"
