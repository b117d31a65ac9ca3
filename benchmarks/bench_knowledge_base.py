"""Knowledge-base and evaluator micro-benchmarks (medians of repeated timed loops).

Prints, in microseconds per operation:
* add_fact / remove_fact (tuple and text forms, with and without a subscriber),
* a grounded 5-literal at-start condition (``GroundCondition.holds``), true and false,
* ``explain`` of the false case,
* the goal check (10 conjuncts) of a 200-object knowledge base,
* the same 5-literal condition with unified-planning's ``StateEvaluator`` on a
  ``UPState`` (baseline), measured side by side, and the ratio.

Usage: ``python benchmarks/bench_knowledge_base.py [--repeats 15]``
"""

from __future__ import annotations

import argparse
import statistics
import time

DOMAIN = """(define (domain bench)
  (:requirements :strips :typing :fluents :durative-actions :negative-preconditions)
  (:types robot room item)
  (:predicates (robot_at ?r - robot ?l - room) (connected ?a ?b - room) (door_open ?a ?b - room)
               (free ?r - robot) (item_at ?i - item ?l - room) (holding ?r - robot ?i - item))
  (:functions (battery ?r - robot))
  (:durative-action move
    :parameters (?r - robot ?a ?b - room)
    :duration (= ?duration 5)
    :condition (and (at start (robot_at ?r ?a)) (at start (connected ?a ?b)) (at start (door_open ?a ?b))
                    (at start (free ?r)) (at start (>= (battery ?r) 10)))
    :effect (and (at start (not (robot_at ?r ?a))) (at end (robot_at ?r ?b)))))"""


def timed(fn, n: int, repeats: int) -> float:
    """Median microseconds per call of ``fn`` over ``repeats`` loops of ``n`` calls."""
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        samples.append((time.perf_counter() - t0) / n * 1e6)
    return statistics.median(samples)


def build():
    from plansys.domain_expert import DomainExpert
    from plansys.problem_expert import ProblemExpert

    de = DomainExpert(DOMAIN)
    pe = ProblemExpert(de)
    with pe.transaction():
        for i in range(50):
            pe.add_instance(f"room{i}", "room")
        for i in range(10):
            pe.add_instance(f"robot{i}", "robot")
            pe.add_fact(("free", f"robot{i}"))
            pe.set_fluent(("battery", f"robot{i}"), 50)
            pe.add_fact(("robot_at", f"robot{i}", f"room{i}"))
        for i in range(140):
            pe.add_instance(f"item{i}", "item")
            pe.add_fact(("item_at", f"item{i}", f"room{i % 50}"))
        for i in range(49):
            for a, b in ((i, i + 1), (i + 1, i)):
                pe.add_fact(("connected", f"room{a}", f"room{b}"))
                pe.add_fact(("door_open", f"room{a}", f"room{b}"))
        pe.set_goal("(and " + " ".join(f"(item_at item{i} room{i % 50})" for i in range(10)) + ")")
    return de, pe


def up_baseline(pe, n: int, repeats: int) -> float:
    """UP's StateEvaluator on the same ground 5-literal condition (robot0 room0 -> room1)."""
    from fractions import Fraction

    import unified_planning.shortcuts as up
    from unified_planning.model.state import UPState
    from unified_planning.model.walkers.state_evaluator import StateEvaluator

    up.get_environment().credits_stream = None
    robot, room = up.UserType("robot"), up.UserType("room")
    pb = up.Problem("bench")
    fl = {
        "robot_at": up.Fluent("robot_at", up.BoolType(), r=robot, l=room),
        "connected": up.Fluent("connected", up.BoolType(), a=room, b=room),
        "door_open": up.Fluent("door_open", up.BoolType(), a=room, b=room),
        "free": up.Fluent("free", up.BoolType(), r=robot),
    }
    for f in fl.values():
        pb.add_fluent(f, default_initial_value=False)
    battery = up.Fluent("battery", up.RealType(), r=robot)
    pb.add_fluent(battery, default_initial_value=0)
    objs = {}
    for name, t in pe.instances().items():
        if t in ("robot", "room"):
            objs[name] = up.Object(name, robot if t == "robot" else room)
            pb.add_object(objs[name])
    values = {}
    for key in pe.facts():
        if key[0] in fl:
            values[fl[key[0]](*(objs[a] for a in key[1:]))] = up.TRUE()
    for key, v in pe.fluents().items():
        values[battery(objs[key[1]])] = up.Real(Fraction(v))
    state = UPState(values, pb)
    r, a, b = objs["robot0"], objs["room0"], objs["room1"]
    cond = up.And(
        fl["robot_at"](r, a),
        fl["connected"](a, b),
        fl["door_open"](a, b),
        fl["free"](r),
        up.GE(battery(r), 10),
    )
    se = StateEvaluator(pb)
    assert se.evaluate(cond, state).bool_constant_value()
    return timed(lambda: se.evaluate(cond, state), n, repeats)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15)
    args = ap.parse_args()
    R = args.repeats
    de, pe = build()
    key = ("item_at", "item0", "room7")
    text = "(item_at item0 room7)"

    def add_remove_tuple():
        pe.add_fact(key)
        pe.remove_fact(key)

    def add_remove_text():
        pe.add_fact(text)
        pe.remove_fact(text)

    rows = []
    rows.append(("add+remove fact (tuple), per op", timed(add_remove_tuple, 5000, R) / 2))
    rows.append(("add+remove fact (text), per op", timed(add_remove_text, 5000, R) / 2))
    unsub = pe.subscribe(lambda rec: None)
    rows.append(("add+remove fact (tuple, 1 subscriber), per op", timed(add_remove_tuple, 5000, R) / 2))
    unsub()

    ga = de.ground("move", ("robot0", "room0", "room1"))
    cond = ga.at_start
    s = pe.state
    assert cond.holds(s)
    rows.append(("5-literal ground condition, holds (true)", timed(lambda: cond.holds(s), 20000, R)))
    gb = de.ground("move", ("robot0", "room1", "room2"))  # first literal false
    assert not gb.at_start.holds(s)
    rows.append(
        ("5-literal ground condition, holds (false at 1st)", timed(lambda: gb.at_start.holds(s), 20000, R))
    )
    rows.append(
        ("5-literal ground condition, explain (false)", timed(lambda: gb.at_start.explain(s), 2000, R))
    )
    rows.append(
        ("ground('move', 3 args)", timed(lambda: de.ground("move", ("robot0", "room0", "room1")), 5000, R))
    )
    assert pe.is_goal_satisfied()
    rows.append(("goal check (10 conjuncts)", timed(pe.is_goal_satisfied, 20000, R)))
    ours = rows[3][1]
    base = up_baseline(pe, 500, R)
    rows.append(("UP StateEvaluator, same 5-literal condition (baseline)", base))

    width = max(len(r[0]) for r in rows)
    print(f"median of {R} loops, microseconds per operation")
    for name, us in rows:
        print(f"  {name:<{width}}  {us:9.2f} us")
    print(f"  {'speed-up of our condition over UP StateEvaluator':<{width}}  {base / ours:9.0f} x")


if __name__ == "__main__":
    main()
