"""Run experiment trials on a Dask distributed cluster (``--scheduler tcp://HOST:PORT``).

Why Dask: a sweep of thousands of trials outgrows two cores; ``dask.distributed`` ships
tasks to workers on any number of machines with a scheduler that survives worker loss.
Every trial is a pure function of its :class:`~plansys.apps.socialnav.experiments.Task`
(the world seed comes from (seed, trial index)), so where a trial runs does not change its
row, and rows are put back into task order: a cluster run gives the same results as a
local run with the same seed.

Optional dependency: ``pip install 'plansys[cluster]'`` (``dask[distributed]``). Every
worker machine needs the same plansys installed.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any


def client_for(scheduler: str) -> Any:
    try:
        from distributed import Client
    except ImportError:
        from plansys.errors import ConfigError

        raise ConfigError("--scheduler needs Dask distributed: pip install 'plansys[cluster]'") from None
    try:
        return Client(scheduler, timeout="3s")
    except OSError as exc:
        from plansys.errors import ConfigError

        raise ConfigError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None


def run_on_cluster(tasks: list, scheduler: str, run_task: Callable[[Any], dict], bar: Any) -> list[dict]:
    """Submit ``run_task(task)`` for every task to the scheduler; rows in task order.

    ``run_task`` and the progress ``bar`` (``advance()``, ``close()``) come from the
    experiment runner, so this module does not import it back (no import cycle)."""
    from distributed import as_completed

    client = client_for(scheduler)
    try:
        futures = client.map(run_task, tasks, pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        rows: list[dict | None] = [None] * len(tasks)
        try:
            for fut in as_completed(futures):
                rows[index[fut.key]] = fut.result()
                bar.advance()
        finally:
            bar.close()
        return [r for r in rows if r is not None]
    finally:
        client.close()
