"""The LAMA partner of a slow Kairos first-plan search joins only where memory is cheap: a
second grounding beside the first is refused when it would add more than 20 % (or 64 MB) to
the process (issue 26: plansys adds at most 20 % to the engine's peak memory)."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from plansys.pddl import read_domain, read_problem
from plansys.planner import Planner, memory_use
from plansys.planner.kairos_engine import wait_abandoned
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


def test_without_the_floor_a_small_grounding_is_held_to_the_share():
    # IPC-style zenotravel p03: 13 MB of heap in a 39 MB process: the floor lets it in,
    # issue 26's bound alone (planner="kairos") does not
    assert strategy.partner_refusal(13.0, 39.0, 2048) is None
    why = strategy.partner_refusal(13.0, 39.0, 2048, floor_mb=0.0)
    assert why is not None and "20%" in why and "64 MB" not in why
    assert strategy.partner_refusal(7.0, 39.0, 2048, floor_mb=0.0) is None


def _searches_started(monkeypatch) -> list:
    made = []
    start = strategy.KairosSearch.__init__

    def recorded(self, kproblem, *args, **kwargs):
        made.append((kwargs.get("search") or "default", kwargs.get("memory_limit_mb")))
        start(self, kproblem, *args, **kwargs)

    monkeypatch.setattr(strategy.KairosSearch, "__init__", recorded)
    return made


def _floortile_p03(planner: str, monkeypatch=None, resident_mb: float | None = None):
    # earlier tests' abandoned searches end first (their memory, freed while this search
    # grows, would hide its growth from the process-wide measure)
    wait_abandoned(time.monotonic() + 30.0)
    if resident_mb is not None:  # the process's size as the decision sees it
        monkeypatch.setattr(memory_use, "resident_mb", lambda: resident_mb)
    d = read_domain(IPC / "floortile" / "domain.pddl")
    p = read_problem(IPC / "floortile" / "p03.pddl", d)
    with Planner(timeout=1.5) as engine:
        return engine.solve(d, p, planner=planner)


def test_kairos_through_plansys_keeps_to_the_bound(monkeypatch):
    # IPC-style floortile p03: Kairos has no plan within 1.5 s; its search holds ~10 MB of
    # heap by then, in a process the size of the benchmark's (~30 MB): planner="kairos"
    # (Kairos alone has no partner) refuses the partner the 64 MB floor let in (295 against
    # Kairos alone's 175 MB at a 10 s limit)
    made = _searches_started(monkeypatch)
    res = _floortile_p03("kairos", monkeypatch, resident_mb=30.0)
    assert res.attempts[0].stats["partner"] == "refused"
    assert [kind for kind, _ in made] == ["default"]
    said = [line for line in res.explain if "LAMA partner" in line]
    assert len(said) == 1 and "no LAMA partner" in said[0] and "64 MB" not in said[0]


def test_a_bounded_partner_gets_the_share_as_its_memory_limit(monkeypatch):
    # in a process with room (a big one: 20 % of 400 MB), the partner of planner="kairos"
    # joins, its Kairos memory limit that share (it stops at it rather than pass the bound)
    made = _searches_started(monkeypatch)
    res = _floortile_p03("kairos", monkeypatch, resident_mb=400.0)
    assert res.attempts[0].stats["partner"] == "lama"
    (kind, limit_mb), (partner, partner_mb) = made
    assert (kind, partner) == ("default", "lama") and partner_mb < limit_mb // 2
    said = [line for line in res.explain if "LAMA partner" in line]
    assert partner_mb == 80 and len(said) == 1 and "its memory limit 80 MB" in said[0]


@pytest.mark.parametrize(
    "free_mb, share, partner",
    [(strategy.PARTNER_FREE_MB, strategy.PARTNER_MEMORY_SHARE, "lama"), (0.0, 0.0, "refused")],
)
def test_a_slow_search_gets_its_partner_only_within_the_bound(monkeypatch, free_mb, share, partner):
    # the same problem, the strategy as auto's Kairos phase has it (the floor, half the
    # search's limit for the partner): its search holds a few MB of heap (> 0) when the
    # partner is decided: kept by the default bound, refused by none
    made = _searches_started(monkeypatch)
    monkeypatch.setattr(strategy, "PARTNER_FREE_MB", free_mb)
    monkeypatch.setattr(strategy, "PARTNER_MEMORY_SHARE", share)
    made_strategy = strategy.KairosStrategy.__init__

    def floored(self, *args, **kwargs):
        made_strategy(self, *args, **{**kwargs, "bounded_partner": False})

    monkeypatch.setattr(strategy.KairosStrategy, "__init__", floored)
    res = _floortile_p03("kairos")
    stats = res.attempts[0].stats
    assert stats["partner"] == partner
    assert [kind for kind, _ in made] == (["default", "lama"] if partner == "lama" else ["default"])
    said = [line for line in res.explain if "LAMA partner" in line]
    assert len(said) == 1 and ("no LAMA partner" in said[0]) == (partner == "refused")
    assert "MB" in said[0]
