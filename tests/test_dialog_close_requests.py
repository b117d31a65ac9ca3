"""The dialog mission when the person's requests come close together.

The study's person speaks every 15 s, time enough for each answer. A user's person may
not wait: with requests 4 s apart two or three of them wait at once while the robot
still answers an earlier one. Every request is still answered, one navigation at a time
(the navigation skill has one goal at a time) and in the order the person made them
(domains/social_nav.pddl's two rules). A domain without the first rule lets a plan
overlap two navigation actions; the second one is refused, naming why, instead of
silently preempting the first.
"""

from __future__ import annotations

import re
from pathlib import Path

from plansys.journal.history import load

ROOT = Path(__file__).resolve().parents[1]
DOMAIN = ROOT / "domains/social_nav.pddl"
DIALOG = ROOT / "problems/dialog.pddl"
SEED = "3"  # requests at 16.2, 20.2, 24.2, 28.2 and 32.2 s; the 2nd answer lasts until 30.5 s


def _run_dialog(monkeypatch, capsys, spacing: float, *args: str, domain: Path = DOMAIN) -> tuple[int, str]:
    """``plansys run DOMAIN problems/dialog.pddl --seed 3 ARGS`` with the person's requests
    ``spacing`` s apart (the study's script, closer together); (exit code, output)."""
    import plansys.skills.dialog as dialog
    from plansys.cli.main import main

    study = dialog.study_script
    monkeypatch.setattr(dialog, "study_script", lambda: study(spacing=spacing))
    code = main(["run", str(domain), str(DIALOG), "--seed", SEED, *args])
    out = capsys.readouterr()
    return code, out.out + out.err


def _answers(journal: Path) -> list[tuple[str, float, float]]:
    """(request, started, ended) of every answer that succeeded, in the order they started."""
    h = load(str(journal))
    at = {r.seq: r.t for r in h.records}
    out = []
    for ex in h.executions.values():
        for a in ex.actions.values():
            if a.name in ("move_away", "get_close") and a.state == "succeeded":
                times = {state: at[seq] for seq, state in a.states}
                out.append((a.args[2], times["running"], times["succeeded"]))
    return sorted(out, key=lambda x: x[1])


def test_requests_four_seconds_apart_are_all_answered_in_order_one_at_a_time(monkeypatch, capsys, tmp_path):
    j = tmp_path / "dialog.journal"
    code, out = _run_dialog(monkeypatch, capsys, 4.0, "--journal", str(j))
    assert code == 0, out
    assert "plansys: succeeded" in out
    answers = _answers(j)
    assert [q for q, _, _ in answers] == ["req1", "req2", "req3", "req4", "req5"], out  # as asked
    for (_, _, ended), (_, started, _) in zip(answers, answers[1:]):
        assert started >= ended  # never two navigations at once
    heard = [line for line in _show(j).splitlines() if "world update:" in line]
    shown = [q for line in heard for q in re.findall(r"\+\(pending_\w+ person1 (\w+)\)", line)]
    assert shown == ["req1", "req2", "req3", "req4", "req5"]  # each heard once
    assert sum("+(ahead req3 req4)" in line for line in heard) == 1  # req4 came while req3 waited


def _show(j: Path) -> str:
    from plansys.journal.show import lines

    return "\n".join(lines(load(str(j))))


def test_requests_waiting_together_are_planned_in_the_order_heard():
    """Three requests wait at once, the latest first in the object list: the plan answers
    req3, req4, then req5, each after the previous one ended."""
    from plansys.pddl import parse_domain, parse_problem
    from plansys.planner.portfolio import plan_problem

    domain = parse_domain(DOMAIN.read_text(), str(DOMAIN))
    problem = parse_problem(
        """(define (problem three_waiting) (:domain social_nav)
         (:objects tiago - robot person1 - person req5 req4 req3 - request)
         (:init (attending tiago person1) (approached tiago person1)
                (pending_move_away person1 req5) (pending_get_close person1 req4)
                (pending_get_close person1 req3)
                (ahead req3 req4) (ahead req3 req5) (ahead req4 req5))
         (:goal (and (answered req5) (answered req4) (answered req3))))""",
        domain=domain,
    )
    res = plan_problem(domain, problem)
    assert res.status == "solved", res
    items = sorted(res.plan.items, key=lambda i: i.start)
    assert [i.args[2] for i in items] == ["req3", "req4", "req5"]
    for a, b in zip(items, items[1:]):
        assert b.start >= a.start + a.duration  # one navigation at a time


# The social_nav domain as it was before its two rules: move_away / get_close may overlap.
DOMAIN_WITHOUT_THE_RULE = """
(define (domain social_nav)
  (:requirements :strips :typing :durative-actions)
  (:types robot person waypoint request - object)
  (:predicates (robot_at ?r - robot ?w - waypoint) (attending ?r - robot ?p - person)
    (approached ?r - robot ?p - person) (pending_move_away ?p - person ?q - request)
    (pending_get_close ?p - person ?q - request) (answered ?q - request))
  (:durative-action approach
    :parameters (?r - robot ?from - waypoint ?p - person)
    :duration (= ?duration 15)
    :condition (and (at start (robot_at ?r ?from)))
    :effect (and (at start (not (robot_at ?r ?from))) (at end (attending ?r ?p))
                 (at end (approached ?r ?p))))
  (:durative-action move_away
    :parameters (?r - robot ?p - person ?q - request)
    :duration (= ?duration 4)
    :condition (and (at start (pending_move_away ?p ?q)) (over all (attending ?r ?p)))
    :effect (and (at start (not (pending_move_away ?p ?q))) (at end (answered ?q))))
  (:durative-action get_close
    :parameters (?r - robot ?p - person ?q - request)
    :duration (= ?duration 4)
    :condition (and (at start (pending_get_close ?p ?q)) (over all (attending ?r ?p)))
    :effect (and (at start (not (pending_get_close ?p ?q))) (at end (answered ?q))))
  (:durative-action return
    :parameters (?r - robot ?p - person ?to - waypoint)
    :duration (= ?duration 15)
    :condition (and (at start (attending ?r ?p)))
    :effect (and (at start (not (attending ?r ?p))) (at end (robot_at ?r ?to)))))
"""


def test_a_second_navigation_action_of_the_robot_is_refused_naming_why(monkeypatch, capsys, tmp_path):
    """With a domain that lets two answers overlap, the plan starts two at once; the second
    does not preempt the first's navigation goal (which then failed anonymously): it is
    refused, and the mission's failure says what the plan did wrong."""
    domain = tmp_path / "social_nav.pddl"
    domain.write_text(DOMAIN_WITHOUT_THE_RULE)
    code, out = _run_dialog(monkeypatch, capsys, 4.0, domain=domain)
    assert code == 1
    assert "refused: the robot is still navigating for another action" in out
    assert "must not overlap two navigation actions of one robot" in out
