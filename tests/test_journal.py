"""The mission's journal: every change recorded before it takes effect, checked, replayed, resumed.

``plansys run --journal FILE`` writes a SQLite journal (WAL); ``plansys journal show`` prints
it, ``plansys journal check`` verifies it (effects at most once and none lost, legal
transitions, the replayed knowledge base equal to the mission's), ``plansys resume FILE``
continues a mission whose process died.
"""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import pytest

from plansys.cli.main import main
from tests.journal_support import counters, write_mission


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def mission(tmp_path: Path) -> tuple[Path, Path, Path]:
    return write_mission(tmp_path, length=10, duration=1.0)


def _state(capsys, journal: Path) -> dict[str, float]:
    code, out, _ = _run(capsys, "journal", "show", str(journal), "--state")
    assert code == 0
    return counters(out)


def test_a_run_journals_every_change_plan_and_state_and_the_journal_checks_out(capsys, mission, tmp_path):
    d, p, plan = mission
    j = tmp_path / "m.journal"
    code, _, err = _run(capsys, "run", str(d), str(p), "--plan", str(plan), "--dry-run", "--journal", str(j))
    assert code == 0, err
    code, out, _ = _run(capsys, "journal", "show", str(j))
    assert code == 0
    assert "plan revision 1: 20 actions" in out
    assert "[0] (work a0 a1 ca) at-start effects: +(started a1) (starts ca)=1" in out
    assert "[0] (work a0 a1 ca) at-end effects: +(done a1) (ends ca)=1" in out
    assert out.count(" succeeded") >= 20 and "mission ended: succeeded" in out
    code, out, _ = _run(capsys, "journal", "check", str(j))
    assert code == 0 and "consistent: " in out and "the mission ended: succeeded" in out
    assert _state(capsys, j) == {"starts ca": 10, "starts cb": 10, "ends ca": 10, "ends cb": 10}
    code, out, _ = _run(capsys, "journal", "show", str(j), "--json")
    records = json.loads(out)["records"]
    assert records[0]["kind"] == "mission" and "(define (domain chains)" in records[0]["data"]["domain"]
    kinds = [r["kind"] for r in records]
    assert kinds.count("state") == 60 and kinds.count("kb") == 40 and kinds[-1] == "end"
    assert {r["info"] for r in records if r["kind"] == "kb"} == {"start", "end"}


def _logical(path: Path) -> list[tuple]:
    from plansys.journal.store import read_records

    return [tuple(r) for r in read_records(path)][1:]  # the mission record has the pid and the time


def test_a_packed_journal_reads_back_the_same_records_as_one_row_per_record(
    capsys, mission, tmp_path, monkeypatch
):
    import plansys.journal.store as store

    d, p, plan = mission
    run = ("run", str(d), str(p), "--plan", str(plan), "--dry-run", "--journal")
    packed, plain = tmp_path / "packed.journal", tmp_path / "plain.journal"
    assert _run(capsys, *run, str(packed))[0] == 0
    monkeypatch.setattr(store, "FORMAT", 1)  # what plansys wrote before format 2
    assert _run(capsys, *run, str(plain))[0] == 0
    rows = {}
    for j in (packed, plain):
        con = sqlite3.connect(j)
        rows[j] = con.execute("select count(*) from records").fetchone()[0]
        fmt = con.execute("select value from meta where key = 'format'").fetchone()[0]
        con.close()
        assert fmt == ("2" if j == packed else "1")
    logical = _logical(plain)
    assert _logical(packed) == logical and rows[plain] == len(logical) + 1
    assert rows[packed] == rows[plain] - 60  # 20 actions: 5 rows each -> 2
    for j in (packed, plain):
        code, out, _ = _run(capsys, "journal", "check", str(j))
        assert code == 0 and "the mission ended: succeeded" in out


def test_a_journal_of_format_1_resumes_in_its_own_format(capsys, mission, tmp_path, monkeypatch):
    import plansys.journal.store as store

    d, p, plan = mission
    j = tmp_path / "old.journal"
    monkeypatch.setattr(store, "FORMAT", 1)
    _cut_short(d, p, plan, j, succeeded=7)
    monkeypatch.undo()
    code, _, err = _run(capsys, "resume", str(j))
    assert code == 0, err
    con = sqlite3.connect(j)
    assert con.execute("select value from meta where key = 'format'").fetchone()[0] == "1"
    assert con.execute("select count(*) from records where kind in ('run', 'done')").fetchone()[0] == 0
    con.close()
    code, out, _ = _run(capsys, "journal", "check", str(j))
    assert code == 0 and "the mission ended: succeeded" in out
    assert _state(capsys, j) == {"starts ca": 10, "starts cb": 10, "ends ca": 10, "ends cb": 10}


def test_a_journal_of_an_unknown_format_is_refused_naming_the_file_and_formats(capsys, mission, tmp_path):
    d, p, plan = mission
    j = tmp_path / "future.journal"
    assert _run(capsys, "run", str(d), str(p), "--plan", str(plan), "--dry-run", "--journal", str(j))[0] == 0
    con = sqlite3.connect(j)
    con.execute("update meta set value = '3' where key = 'format'")
    con.commit()
    con.close()
    for argv in (("journal", "check", str(j)), ("journal", "show", str(j)), ("resume", str(j))):
        code, _, err = _run(capsys, *argv)
        assert code == 2 and f"{j}: journal format 3, this plansys reads formats 1, 2" in err, err


def test_the_journal_costs_at_most_a_kilobyte_per_action(capsys, tmp_path):
    d, p, plan = write_mission(tmp_path, length=250, duration=1.0)
    j = tmp_path / "m.journal"
    assert _run(capsys, "run", str(d), str(p), "--plan", str(plan), "--dry-run", "--journal", str(j))[0] == 0
    mission_bytes = len(sqlite3.connect(j).execute("select data from records where seq = 1").fetchone()[0])
    assert (j.stat().st_size - mission_bytes) / 500 <= 1024


def test_a_finished_mission_resumes_to_already_finished_and_a_journal_is_never_overwritten(
    capsys, mission, tmp_path
):
    d, p, plan = mission
    j = tmp_path / "m.journal"
    assert _run(capsys, "run", str(d), str(p), "--plan", str(plan), "--dry-run", "--journal", str(j))[0] == 0
    size = j.stat().st_size
    code, _, err = _run(capsys, "resume", str(j))
    assert code == 0 and "already finished: succeeded" in err
    code, _, err = _run(capsys, "run", str(d), str(p), "--plan", str(plan), "--dry-run", "--journal", str(j))
    assert code == 2 and "a journal is already there" in err and "plansys resume" in err
    assert j.stat().st_size == size


def _cut_short(d: Path, p: Path, plan: Path, j: Path, succeeded: int, lose_tail: bool = True) -> None:
    """Run the mission in this process until ``succeeded`` actions succeeded, commit, go on a
    little, then drop what was not committed, as a killed process would."""
    from plansys.cli.run_cmd import _plan_file
    from plansys.domain_expert import DomainExpert
    from plansys.mission import MissionSpec, build_mission
    from plansys.problem_expert import ProblemExpert

    de = DomainExpert(str(d))
    pe = ProblemExpert(de)
    pe.load_problem(str(p))

    class Args:
        pass

    a = Args()
    a.plan = str(plan)
    the_plan = _plan_file(a, de, pe)
    mission = build_mission(MissionSpec(dry_run=True, journal=str(j)), de, pe, the_plan)
    ex = mission.executor(the_plan)
    ex.start()
    done = lambda: sum(r.state == "succeeded" for r in ex.records)  # noqa: E731
    mission.clock.run_until(lambda: done() >= succeeded)
    mission.journal.commit()
    if lose_tail:
        mission.clock.run_until(lambda: done() >= succeeded + 3)
    mission.journal.writer.abandon()  # the process dies: the uncommitted tail is gone


def test_a_mission_cut_short_resumes_from_its_journal_and_applies_no_effect_twice(capsys, mission, tmp_path):
    d, p, plan = mission
    j = tmp_path / "m.journal"
    _cut_short(d, p, plan, j, succeeded=7)
    code, out, _ = _run(capsys, "journal", "check", str(j))
    assert code == 0 and "did not end" in out
    code, _, err = _run(capsys, "resume", str(j))
    assert code == 0, err
    assert "cancelled and its at-start effects rolled back" in err  # the actions that were running
    assert "still works" in err  # the rest of the plan, validated, no planner needed
    code, out, err = _run(capsys, "journal", "check", str(j))
    assert code == 0, err
    assert "2 session(s), 2 execution(s)" in out and "the mission ended: succeeded" in out
    assert _state(capsys, j) == {"starts ca": 10, "starts cb": 10, "ends ca": 10, "ends cb": 10}
    code, out, _ = _run(capsys, "journal", "show", str(j))
    assert "session 2: resumed" in out and "rollback: -(started" in out


def test_journal_check_names_the_first_inconsistency(capsys, mission, tmp_path):
    d, p, plan = mission
    good = tmp_path / "good.journal"
    assert (
        _run(capsys, "run", str(d), str(p), "--plan", str(plan), "--dry-run", "--journal", str(good))[0] == 0
    )

    def broken(name: str, *sql: str) -> Path:
        path = tmp_path / f"{name}.journal"
        path.write_bytes(good.read_bytes())
        con = sqlite3.connect(path)
        for q in sql:
            con.execute(q)
        con.commit()
        con.close()
        return path

    # (format 2: a ``run`` row is dispatching + start effects + running, a ``done`` row the end
    # effects + succeeded)
    twice = broken(  # the end effects (and success) of action 3 once more, before the mission's end
        "twice",
        "update records set seq = seq + 100 where kind = 'end'",
        "insert into records select (select max(seq) from records where kind != 'end') + 1, session, ex, kind,"
        " action, t, info, data from records where kind = 'done' and action = 3",
    )
    lost = broken("lost", "update records set data = null where kind = 'run' and action = 5")
    illegal = broken(  # dispatching and its effects gone: waiting -> running
        "illegal",
        "update records set kind = 'state', info = 'running', data = null where kind = 'run' and action = 2",
    )
    for path, words in (
        (twice, "are recorded twice"),
        (lost, "runs without its at-start effects recorded (lost)"),
        (illegal, "goes waiting -> running, which is not legal"),
    ):
        code, _, err = _run(capsys, "journal", "check", str(path))
        assert code == 1 and "inconsistent: record " in err and words in err, err
    code, out, _ = _run(capsys, "journal", "check", str(good), "--json")
    assert code == 0 and json.loads(out)["ok"] is True


def test_a_change_that_bypasses_the_journal_is_found_by_the_fingerprints(capsys, mission, tmp_path):
    from plansys.domain_expert import DomainExpert
    from plansys.execution.dryrun import dry_run_registry
    from plansys.mission import MissionSpec, build_mission
    from plansys.planner.plan import parse_plan_text
    from plansys.problem_expert import ProblemExpert

    d, p, plan = mission
    j = tmp_path / "m.journal"
    de = DomainExpert(str(d))
    pe = ProblemExpert(de)
    pe.load_problem(str(p))
    the_plan = parse_plan_text(plan.read_text())
    m = build_mission(
        MissionSpec(dry_run=True, journal=str(j)), de, pe, the_plan, registry=dry_run_registry()
    )
    ex = m.executor(the_plan)
    ex.start()
    m.clock.run_until(lambda: sum(r.state == "succeeded" for r in ex.records) >= 4)
    pe.state.add_fact(("done", "a9"))  # under the knowledge base's API: nobody is told
    m.clock.run_until(lambda: ex.done)
    m.end(ex.result)
    code, _, err = _run(capsys, "journal", "check", str(j))
    assert code == 1 and "a change was not journaled" in err


def test_what_is_not_a_journal_is_refused_as_bad_input(capsys, tmp_path):
    text = tmp_path / "notes.txt"
    text.write_text("not a database\n" * 100)
    for argv in (("journal", "check", str(text)), ("journal", "show", str(text)), ("resume", str(text))):
        code, _, err = _run(capsys, *argv)
        assert code == 2 and str(text) in err and "Traceback" not in err
    code, _, err = _run(capsys, "resume", str(tmp_path / "missing.journal"))
    assert code == 2 and "no such journal" in err


def test_a_timed_literal_is_journaled_with_its_cause(capsys, tmp_path):
    d, p, plan = write_mission(tmp_path, length=3, duration=1.0)
    p.write_text(p.read_text().replace("(:init ", "(:init (at 1.5 (started b3)) "))
    j = tmp_path / "m.journal"
    assert _run(capsys, "run", str(d), str(p), "--plan", str(plan), "--dry-run", "--journal", str(j))[0] == 0
    code, out, _ = _run(capsys, "journal", "show", str(j))
    assert "timed literal: +(started b3)" in out
    assert _run(capsys, "journal", "check", str(j))[0] == 0


def test_an_effect_record_is_the_json_of_its_change_and_what_it_overwrote():
    import random

    from plansys.compact_json import dumps
    from plansys.journal.recorder import _prior, change_data, effect_text
    from plansys.problem_expert import ChangeRecord

    rng = random.Random(7)
    names = ["a", 'b"q', "c\\d", "é", "x-1", "robot_at"]

    def key() -> tuple:
        return tuple(rng.choice(names) for _ in range(rng.randint(1, 4)))

    for _ in range(500):
        rec = ChangeRecord(
            "apply_changes",
            frozenset(key() for _ in range(rng.randint(0, 3))),
            frozenset(key() for _ in range(rng.randint(0, 3))),
            {key(): rng.choice([1.5, None, -3.25, 1e300]) for _ in range(rng.randint(0, 2))},
        )
        prior = None
        if rng.random() < 0.7:
            prior = ({key(): rng.random() < 0.5 for _ in range(3)}, {key(): rng.choice([0.5, None])})
        d = change_data(rec, None)
        if prior is not None:
            d["prior"] = _prior(prior)
        assert effect_text(rec, prior) == dumps(d)


def test_a_run_leaves_one_closed_journal_file_though_it_closes_it_while_printing(capsys, mission, tmp_path):
    d, p, plan = mission
    j = tmp_path / "m.journal"
    code, _, err = _run(capsys, "run", str(d), str(p), "--plan", str(plan), "--dry-run", "--journal", str(j))
    assert code == 0, err
    assert sorted(f.name for f in tmp_path.iterdir() if f.name.startswith("m.journal")) == ["m.journal"]
    code, out, _ = _run(capsys, "journal", "check", str(j))
    assert code == 0 and "the mission ended: succeeded" in out


def test_a_mission_that_never_starts_leaves_no_journal(capsys, mission, tmp_path):
    d, p, _ = mission
    bad = tmp_path / "bad_plan.txt"
    bad.write_text("0.000: (no_such_action a0) [1.000]\n")
    j = tmp_path / "m.journal"
    code, _, err = _run(capsys, "run", str(d), str(p), "--plan", str(bad), "--dry-run", "--journal", str(j))
    assert code == 2 and "Traceback" not in err
    assert not [f for f in tmp_path.iterdir() if f.name.startswith("m.journal")]
