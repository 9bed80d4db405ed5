"""Fixtures shared by every test folder; plain helpers live in p2p_test_support."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from p2p_test_support import STRUCTURES, run_cli

# Under pytest-xdist each worker is its own process: give it its own Prefect home (the
# ephemeral server's database), so two workers never share one SQLite file.
if os.environ.get("PYTEST_XDIST_WORKER") and os.environ.get("PREFECT_HOME"):
    _home = Path(os.environ["PREFECT_HOME"]) / os.environ["PYTEST_XDIST_WORKER"]
    _home.mkdir(parents=True, exist_ok=True)
    os.environ["PREFECT_HOME"] = str(_home)


@pytest.fixture(scope="session")
def structures_dir() -> Path:
    if not STRUCTURES.is_dir():
        pytest.skip(f"shared structures not found at {STRUCTURES}")
    return STRUCTURES


@pytest.fixture
def cli():  # type: ignore[no-untyped-def]
    return run_cli


@pytest.fixture(scope="session")
def prefect_api_url():  # type: ignore[no-untyped-def]
    """One Prefect test server for the whole session (starting one costs seconds); CLI
    subprocesses given its URL skip their own server start."""
    from prefect.settings import PREFECT_API_URL
    from prefect.testing.utilities import prefect_test_harness

    with prefect_test_harness(server_startup_timeout=120):
        yield PREFECT_API_URL.value()


# The longest test files (minutes each, mostly waiting on subprocesses and Prefect
# servers), started first: each runs whole on one of the two workers (scripts/test.sh,
# --dist loadfile), and started last one of them would run on alone at the end.
LONGEST_FILES = (
    "learning/test_learning_cli.py",
    "flows/test_flow_prompt.py",
    "flows/test_flow_runners.py",
    "motion/test_motion_acceptance.py",
)


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    def rank(item: pytest.Item) -> int:
        path = item.path.as_posix()
        return next((k for k, name in enumerate(LONGEST_FILES) if path.endswith(name)),
                    len(LONGEST_FILES))

    items.sort(key=rank)  # stable: every other test keeps its collection order
