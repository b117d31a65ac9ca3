"""The LAMA partner of a slow Kairos first-plan search joins only where memory is cheap: a
second grounding beside the first is refused when it would add more than 20 % (or 64 MB) to
the process (issue 26: plansys adds at most 20 % to the engine's peak memory)."""

from __future__ import annotations

from pathlib import Path

import pytest

from plansys.pddl import read_domain, read_problem
from plansys.planner import Planner
from plansys.planner.memory_use import heap_in_use_mb, in_use_mb, resident_mb
from plansys.planner.strategies import kairos as strategy

IPC = Path(__file__).resolve().parent.parent / "benchmarks" / "problems" / "ipc"


def test_a_small_grounding_keeps_its_partner():
    # IPC-style depots p03: ~15-25 MB of heap beside a ~45-80 MB process
    assert strategy.partner_refusal(21.0, 44.0, 2048) is None
    assert strategy.partner_refusal(strategy.PARTNER_FREE_MB, 70.0, 2048) is None


def test_a_grounding_that_would_double_the_peak_gets_no_partner():
    # simple 32 x 32 grid: the first search holds ~960 MB of a ~990 MB process
    why = strategy.partner_refusal(963.0, 988.0, 8192)
    assert why is not None and "963 MB" in why and "20%" in why


def test_the_share_of_a_big_process_is_room_too():
    # a process that already holds much (a big knowledge base): 20 % of it is room
    assert strategy.partner_refusal(150.0, 1000.0, 2048) is None
    assert strategy.partner_refusal(250.0, 1000.0, 2048) is not None


def test_a_partner_that_would_pass_its_own_limit_is_refused():
    # the partner gets half the search's limit: a grounding bigger than that would stop it
    why = strategy.partner_refusal(600.0, 4000.0, 1024)
    assert why is not None and "512 MB limit" in why


def test_without_a_measure_the_partner_joins_as_before():
    assert strategy.partner_refusal(None, None, 2048) is None


def test_the_process_memory_is_measured():
    rss, heap = resident_mb(), heap_in_use_mb()
    assert rss is not None and 5.0 < rss < 100_000.0
    if heap is not None:  # glibc
        block = bytearray(64 * 2**20)  # (mmapped by malloc: counted at once)
        assert heap_in_use_mb() - heap > 60.0
        del block
    assert in_use_mb() is not None


def _searches_started(monkeypatch) -> list:
    made = []
    start = strategy.KairosSearch.__init__

    def recorded(self, kproblem, *args, **kwargs):
        made.append(kwargs.get("search") or "default")
        start(self, kproblem, *args, **kwargs)

    monkeypatch.setattr(strategy.KairosSearch, "__init__", recorded)
    return made


@pytest.mark.parametrize(
    "free_mb, share, partner",
    [(strategy.PARTNER_FREE_MB, strategy.PARTNER_MEMORY_SHARE, "lama"), (0.0, 0.0, "refused")],
)
def test_a_slow_search_gets_its_partner_only_within_the_bound(monkeypatch, free_mb, share, partner):
    # IPC-style floortile p03: Kairos has no plan within 1.5 s and its search holds a few MB
    # of heap (> 0) when the partner is decided: kept by the default bound, refused by none
    made = _searches_started(monkeypatch)
    monkeypatch.setattr(strategy, "PARTNER_FREE_MB", free_mb)
    monkeypatch.setattr(strategy, "PARTNER_MEMORY_SHARE", share)
    d = read_domain(IPC / "floortile" / "domain.pddl")
    p = read_problem(IPC / "floortile" / "p03.pddl", d)
    with Planner(timeout=1.5) as planner:
        res = planner.solve(d, p, planner="kairos")
    stats = res.attempts[0].stats
    assert stats["partner"] == partner
    assert made == (["default", "lama"] if partner == "lama" else ["default"])
    said = [line for line in res.explain if "LAMA partner" in line]
    assert len(said) == 1 and ("no LAMA partner" in said[0]) == (partner == "refused")
    assert "MB" in said[0]
