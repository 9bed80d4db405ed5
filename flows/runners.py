"""The task runner chosen in the config (``run.task_runner``)."""

from __future__ import annotations

from typing import Any

from p2p_core.config import TaskRunnerSettings
from p2p_core.errors import ConfigError


def make_task_runner(settings: TaskRunnerSettings) -> Any:
    if settings.kind == "threads":
        from prefect.task_runners import ThreadPoolTaskRunner

        return ThreadPoolTaskRunner(max_workers=settings.max_workers)
    if settings.kind == "processes":
        from prefect.task_runners import ProcessPoolTaskRunner

        return ProcessPoolTaskRunner(max_workers=settings.max_workers)
    try:
        from prefect_dask.task_runners import DaskTaskRunner
    except ImportError:
        raise ConfigError(
            "run.task_runner.kind=dask needs prefect-dask: pip install -e '.[dask]'"
        ) from None
    if settings.dask_address:
        return DaskTaskRunner(address=settings.dask_address)
    return DaskTaskRunner(cluster_kwargs={
        "n_workers": settings.max_workers, "threads_per_worker": 1, "processes": False,
        "dashboard_address": None,
    })
