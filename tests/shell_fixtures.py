"""A small domain for the shell tests: types with a subtype, a constant, a function, a
derived predicate, one durative and one instantaneous action; and a session helper."""

from __future__ import annotations

import io
from pathlib import Path

DOMAIN = """(define (domain house)
(:requirements :strips :typing :fluents :durative-actions :derived-predicates)
(:types robot room - object kitchen - room)
(:constants dock - room)
(:predicates (robot_at ?r - robot ?ro - room) (connected ?a ?b - room) (charged ?r - robot)
             (somewhere ?r - robot))
(:functions (battery ?r - robot))
(:derived (somewhere ?r - robot) (exists (?x - room) (robot_at ?r ?x)))
(:durative-action move
  :parameters (?r - robot ?a ?b - room)
  :duration (= ?duration 5)
  :condition (and (at start (robot_at ?r ?a)) (at start (connected ?a ?b)) (over all (charged ?r)))
  :effect (and (at start (not (robot_at ?r ?a))) (at end (robot_at ?r ?b))
               (at end (decrease (battery ?r) 10))))
(:action charge
  :parameters (?r - robot ?ro - room)
  :precondition (robot_at ?r ?ro)
  :effect (and (charged ?r) (assign (battery ?r) 100))))
"""

SETUP = """set instance r2d2 robot
set instance hall room
set instance cook kitchen
set predicate (robot_at r2d2 hall)
set predicate (connected hall cook)
set predicate (connected cook hall)
set function (= (battery r2d2) 50)
set goal (and (robot_at r2d2 cook))
""".splitlines()


class Shell:
    """A session with captured output; ``shell("line")`` returns ``(ok, out, err)``."""

    def __init__(self, tmp_path: Path, problem: str | None = None, **settings) -> None:
        from plansys.shell.session import Session, Settings

        dom = tmp_path / "house.pddl"
        dom.write_text(DOMAIN)
        self.out, self.err = io.StringIO(), io.StringIO()
        st = Settings(planner="native", timeout=5.0, **settings)
        self.session = Session([str(dom)], problem, settings=st, out=self.out, err=self.err)

    @property
    def pe(self):
        return self.session.pe

    def __call__(self, line: str) -> tuple[bool, str, str]:
        from plansys.shell.commands import execute_line

        o, e = self.out.tell(), self.err.tell()
        ok = execute_line(self.session, line)
        return ok, self.out.getvalue()[o:], self.err.getvalue()[e:]

    def setup(self) -> None:
        for line in SETUP:
            ok, _, err = self(line)
            assert ok, (line, err)

    def close(self) -> None:
        self.session.close()
