"""PlanSys2-style factory problems: robots move between zones, transport pieces, assemble cars.

Why a generator: the planner's benchmarks and the hard-timeout test need temporal
problems of controllable size where the engines differ a lot (PlanSys2's 3-car factory:
Fast Downward on the timed-to-sequential compilation solves it in a fraction of a second,
aries takes seconds, tamer does not finish in a minute). The domain follows PlanSys2's
``factory.pddl`` (move / transport / assemble, ``robot_available`` as a mutex); a plan
for ``n`` cars has about ``7 n`` actions (3 cars: 20+).

``factory_domain_text()``, ``factory_problem_text(cars, robots)`` (robots start at the
recharge zone), ``plansys2_factory_problem_text(cars, robots)`` (PlanSys2's own setting, for
its ``factory.pddl`` in the corpus: four zones, robots start at the assembly zone; 3 cars and
3 robots is the issue's benchmark problem: 21 actions, best first plan makespan 45.008), and
``factory(cars, robots) -> (Domain, Problem)`` (needs the plansys reader).
Run as a script to write ``factory_<cars>cars_<robots>robots.pddl`` files.
"""

from __future__ import annotations

import sys
from pathlib import Path

DOMAIN = """\
(define (domain factory)
  (:requirements :strips :typing :durative-actions)
  (:types robot zone piece car - object)
  (:predicates
    (robot_available ?r - robot)
    (robot_at ?r - robot ?z - zone)
    (piece_at ?p - piece ?z - zone)
    (piece_is_wheel ?p - piece)
    (piece_is_body_car ?p - piece)
    (piece_is_steering_wheel ?p - piece)
    (piece_not_used ?p - piece)
    (is_assembly_zone ?z - zone)
    (car_assembled ?c - car))
  (:durative-action move
    :parameters (?r - robot ?z1 - zone ?z2 - zone)
    :duration (= ?duration 5)
    :condition (and (at start (robot_available ?r)) (at start (robot_at ?r ?z1)))
    :effect (and (at start (not (robot_at ?r ?z1))) (at start (not (robot_available ?r)))
                 (at end (robot_at ?r ?z2)) (at end (robot_available ?r))))
  (:durative-action transport
    :parameters (?r - robot ?p - piece ?z1 - zone ?z2 - zone)
    :duration (= ?duration 5)
    :condition (and (at start (robot_available ?r)) (at start (robot_at ?r ?z1))
                    (at start (piece_at ?p ?z1)))
    :effect (and (at start (not (robot_at ?r ?z1))) (at start (not (piece_at ?p ?z1)))
                 (at start (not (robot_available ?r)))
                 (at end (robot_at ?r ?z2)) (at end (piece_at ?p ?z2)) (at end (robot_available ?r))))
  (:durative-action assemble
    :parameters (?r - robot ?z - zone ?w - piece ?b - piece ?s - piece ?c - car)
    :duration (= ?duration 5)
    :condition (and (at start (robot_available ?r)) (at start (is_assembly_zone ?z))
                    (at start (robot_at ?r ?z))
                    (at start (piece_at ?w ?z)) (at start (piece_at ?b ?z)) (at start (piece_at ?s ?z))
                    (at start (piece_not_used ?w)) (at start (piece_not_used ?b)) (at start (piece_not_used ?s))
                    (at start (piece_is_wheel ?w)) (at start (piece_is_body_car ?b))
                    (at start (piece_is_steering_wheel ?s)))
    :effect (and (at start (not (piece_not_used ?w))) (at start (not (piece_not_used ?b)))
                 (at start (not (piece_not_used ?s))) (at start (not (robot_available ?r)))
                 (at end (car_assembled ?c)) (at end (robot_available ?r))))
)
"""

ZONES = ("assembly_zone", "body_car_zone", "steering_wheels_zone", "wheels_zone", "recharge_zone")


def factory_domain_text() -> str:
    return DOMAIN


def factory_problem_text(
    cars: int = 3, robots: int = 3, zones: tuple[str, ...] = ZONES, start: str = "recharge_zone"
) -> str:
    """``cars`` cars to assemble from pieces spread over three zones, ``robots`` robots at ``start``."""
    rs = [f"robot{i + 1}" for i in range(robots)]
    wheels = [f"wheel_{i + 1}" for i in range(cars)]
    bodies = [f"body_car_{i + 1}" for i in range(cars)]
    steer = [f"steering_wheel_{i + 1}" for i in range(cars)]
    cs = [f"car_{i + 1}" for i in range(cars)]
    init = [f"(robot_available {r})" for r in rs]
    init += [f"(robot_at {r} {start})" for r in rs]
    init += ["(is_assembly_zone assembly_zone)"]
    for w, b, s in zip(wheels, bodies, steer):
        init += [
            f"(piece_at {w} wheels_zone)",
            f"(piece_at {b} body_car_zone)",
            f"(piece_at {s} steering_wheels_zone)",
        ]
        init += [f"(piece_is_wheel {w})", f"(piece_is_body_car {b})", f"(piece_is_steering_wheel {s})"]
        init += [f"(piece_not_used {w})", f"(piece_not_used {b})", f"(piece_not_used {s})"]
    goal = " ".join(f"(car_assembled {c})" for c in cs)
    return f"""(define (problem factory_{cars}cars_{robots}robots_{start})
  (:domain factory)
  (:objects
    {" ".join(rs)} - robot
    {" ".join(zones)} - zone
    {" ".join(wheels + bodies + steer)} - piece
    {" ".join(cs)} - car)
  (:init
    {chr(10).join("    " + x for x in init).strip()})
  (:goal (and {goal}))
)
"""


def plansys2_factory_problem_text(cars: int = 3, robots: int = 3) -> str:
    """PlanSys2's factory example: pieces in their zones, every robot at the assembly zone."""
    return factory_problem_text(cars, robots, zones=ZONES[:4], start="assembly_zone")


def factory(cars: int = 3, robots: int = 3):
    """``(Domain, Problem)`` parsed by the plansys reader."""
    from plansys.pddl import parse_domain, parse_problem

    d = parse_domain(DOMAIN, file="factory_domain.pddl")
    p = parse_problem(factory_problem_text(cars, robots), file=f"factory_{cars}cars.pddl", domain=d)
    return d, p


if __name__ == "__main__":  # pragma: no cover
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(".")
    out.mkdir(parents=True, exist_ok=True)
    (out / "factory_domain.pddl").write_text(DOMAIN)
    for n in (1, 2, 3):
        (out / f"factory_{n}cars_3robots.pddl").write_text(factory_problem_text(n, 3))
    print(f"wrote factory domain and problems to {out}")
