"""One pool for every part of a run (TrialQueue): the same rows as one worker, parts first.

``plansys experiment all`` submits every part's trials ahead to one queue, so workers do
not wait while a part's last trials finish or while the parent summarises a part. A part
asking for its rows moves its trials to the front. Rows are handed back by task: the same
rows (and the same ``reused`` flags through the shared cache) as running each part alone.
"""

from __future__ import annotations

import time

import pytest

from plansys.apps.socialnav.experiments import MEASURED, make_tasks, run_task, run_tasks
from plansys.apps.socialnav.settings import StudySettings
from plansys.apps.socialnav.trial_queue import TrialQueue

FAST = StudySettings(dwb_grid="12x24", deliberation="zero-cost")


def _results(rows: list[dict]) -> list[dict]:
    return [{k: v for k, v in r.items() if k not in MEASURED and not k.startswith("reaction_")} for r in rows]


def _parts() -> list[list]:
    a = make_tasks("approach", [{"mission": "bt", "controller": "teb"}], 2, 3, FAST)
    b = make_tasks("approach", [{"mission": "pddl", "controller": "dwb"}], 1, 3, FAST, labels={"part": "b"})
    return [a, b + a[:1]]  # the second part asks for one trial of the first again (reused)


def test_rows_through_the_queue_equal_one_worker_run_part_by_part():
    parts = _parts()
    cache1: dict = {}
    alone = [run_tasks(p, 1, False, cache=cache1) for p in parts]
    cache2: dict = {}
    with TrialQueue(2, run_task) as queue:
        queue.submit([t for p in parts for t in p])  # ahead, as experiment all does
        shared = [run_tasks(p, 2, False, cache=cache2, queue=queue) for p in parts]
    assert [_results(r) for r in shared] == [_results(r) for r in alone]
    assert [r["reused"] for r in shared[1]] == [False, True]


def _sleepy(task) -> dict:
    start = time.monotonic()
    if task.index < 0:
        raise ValueError(f"trial {task.index} failed")
    time.sleep(0.05)
    return {"index": task.index, "start": start}


def test_what_a_part_asks_for_goes_before_what_was_submitted_ahead():
    ahead = make_tasks("approach", [{"mission": "bt", "controller": "teb"}], 12, 0)
    mine = make_tasks("approach", [{"mission": "pddl", "controller": "teb"}], 2, 0)
    with TrialQueue(2, _sleepy) as queue:
        queue.submit(ahead)
        got = queue.rows(mine)
        later = queue.rows(ahead)
    assert [r["index"] for r in got] == [0, 1] and [r["index"] for r in later] == list(range(12))
    # at most jobs + 1 trials were handed out before the part asked; the rest waited for it
    assert sum(r["start"] < max(g["start"] for g in got) for r in later) <= 3


def test_a_failed_trial_raises_in_the_part_that_asks_for_it():
    bad = make_tasks("approach", [{"mission": "bt", "controller": "teb"}], 1, 0, first=-1)
    with TrialQueue(2, _sleepy) as queue, pytest.raises(ValueError, match="trial -1 failed"):
        queue.rows(bad)
