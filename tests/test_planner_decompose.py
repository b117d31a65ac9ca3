"""Planning at scale: the lifted passes and the decomposition strategy, on small instances of
each technique (the scale runs are in benchmarks/bench_planning_suite.py --sets scale)."""

from __future__ import annotations

import json
import random
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

from plansys.pddl import parse_domain, parse_problem, read_domain, read_problem
from plansys.planner.passes.decompose import decompose, refusal
from plansys.planner.passes.estimate import ground_actions
from plansys.planner.passes.paths import expand, movement, shortest_path
from plansys.planner.passes.roles import roles, universe_of
from plansys.planner.passes.statics import statics
from plansys.planner.strategies.base import Task
from plansys.planner.strategies.decompose import DecomposeStrategy
from plansys.planner.validation import PlanCheck
from plansys.semantics.validate import validate_plan
from tests.corpus import corpus_file

ROOT = Path(__file__).resolve().parent.parent
DATA = Path(__file__).parent / "data" / "planner"
sys.path.insert(0, str(ROOT / "benchmarks"))
from factory_problems import plansys2_factory_problem_text  # noqa: E402
from gen_scaled import gen_simple_grid, problem_text, scale_domain  # noqa: E402

FACTORY = "plansys2_domain_expert__test__pddl__factory.pddl"


def _models(domain_text: str, problem_text: str):
    d = parse_domain(domain_text)
    return d, parse_problem(problem_text, domain=d)


def _decompose(d, p, limit: float = 30.0):
    t0 = time.monotonic()
    task = Task(d, p, t0, t0 + limit, PlanCheck(d, p))
    return DecomposeStrategy(2048).solve(task)


def _kairos_accepts(domain_text: str, problem_text: str, plan) -> bool:
    import kairos

    kp = kairos.parse_problem(problem_text, kairos.parse_domain(domain_text))
    return bool(kairos.validate(kp, kairos.parse_plan(plan.to_text())).valid)


def test_the_decomposition_analysis_says_why_it_refuses():
    d = read_domain(DATA / "clobber_domain.pddl")
    base = "(define (problem q) (:domain clobber) (:objects r1 r2 - robot c1 c2 - cup) (:init (free r1))"

    def why(goal: str, init_extra: str = "") -> str | None:
        text = base[:-1] + init_extra + ") " + goal + ")" if init_extra else base + " " + goal + ")"
        return refusal(d, parse_problem(text, domain=d))

    assert "not a conjunction" in why("(:goal (or (dry c1) (wet c1)))")
    assert "not a conjunction" in why("(:goal (and (dry c1) (not (wet c2))))")
    assert "fewer than two" in why("(:goal (and (dry c1)))")
    assert "fewer than two" in why("(:goal (and (dry c1) (free r1)))")  # (free r1) already holds
    assert "timed initial literals" in why("(:goal (and (dry c1) (wet c2)))", " (at 5 (free r2))")
    assert why("(:goal (and (dry c1) (wet c2)))") is None
    derived = read_domain(corpus_file("plansys2_domain_expert__test__pddl__domain_simple_derived.pddl"))
    goal = "(:goal (and (robot_near_person leia jack) (robot_near_person lema john)))"
    p = parse_problem(f"(define (problem q) (:domain plansys2) (:init) {goal})", domain=derived)
    assert "derived predicates" in refusal(derived, p)


def test_the_roles_of_plansys2s_domains():
    d, p = _models((corpus_file(FACTORY)).read_text(), plansys2_factory_problem_text(cars=4, robots=2))
    r = roles(d, p, statics(d))
    assert r.agent_type == "robot" and r.agents == ["robot1", "robot2"] and "zone" in r.small and not r.graphs
    grid = gen_simple_grid(4, 2, random.Random(1))
    d, p = _models(scale_domain("simple"), grid)
    r = roles(d, p, statics(d))
    assert r.agent_type == "robot" and r.location == "robot_at"
    assert (
        set(r.graphs) == {"room"}
        and r.graphs["room"].symmetric
        and r.markers["room"] == {"charging_point_at"}
    )


def test_a_road_trips_cars_end_each_subplan_at_a_gas_station():
    # refuel sets a car's fuel and needs the car at a gas station: each subproblem's car must
    # end at one (a car left between two stations without fuel would be stranded)
    dt, pt = scale_domain("road_trip"), problem_text("road_trip", 300)
    d, p = _models(dt, pt)
    r = roles(d, p, statics(d))
    assert r.replenish == {"gas_station"} and r.markers["city"] == {"gas_station"}
    out = _decompose(d, p)
    assert out.status == "solved", out.message
    assert validate_plan(d, p, out.plan).ok and _kairos_accepts(dt, pt, out.plan)
    # Kairos judged the merged plan on the objects it and the goal name (the full problem's
    # verdict, above, is the same)
    merged = next(x for x in out.explain if x.startswith("merged:"))
    kept = int(re.search(r"the problem on the (\d+) objects the plan and the goal name", merged).group(1))
    assert kept < 0.8 * len(p.objects)
    # ... and without the static facts and fluents none of the plan's actions reads
    assert int(re.search(r"without the (\d+) static facts and fluents no action", merged).group(1)) > 0


def test_a_plans_static_reads_are_the_roads_it_drives_and_their_distances():
    from plansys.planner.passes.relevant import static_reads
    from plansys.planner.plan import parse_plan_text

    d, p = _models(scale_domain("road_trip"), problem_text("road_trip", 300))
    st = statics(d)
    road = next(g for g in sorted(p.init_facts, key=lambda g: g.key()) if g.predicate == "road")
    car = next(n for n, o in sorted(p.objects.items()) if "car" in o.types)
    plan = parse_plan_text(f"0: (drive {car} {road.args[0]} {road.args[1]}) [1]")
    reads = static_reads(d, st, plan.items)
    assert reads.facts == {("road", *road.args)}
    assert reads.fluents == {("distance", *road.args), ("speed", car)}
    assert not reads.whole_predicates and not reads.whole_functions
    assert not reads.keeps_fact(next(g.key() for g in p.init_facts if g.predicate == "road" and g != road))


def test_a_quantified_static_condition_keeps_its_predicate_whole():
    from plansys.planner.passes.relevant import static_reads
    from plansys.planner.plan import parse_plan_text

    d, _ = _models(
        """(define (domain q) (:requirements :typing :quantified-preconditions)
  (:types spot) (:predicates (near ?a ?b - spot) (at ?a - spot) (safe ?a - spot))
  (:action go :parameters (?a ?b - spot)
    :precondition (and (at ?a) (safe ?b) (forall (?c - spot) (not (near ?b ?c))))
    :effect (and (not (at ?a)) (at ?b))))""",
        """(define (problem q1) (:domain q) (:objects s1 s2 s3 - spot)
  (:init (at s1) (safe s2) (near s1 s3)) (:goal (at s2)))""",
    )
    reads = static_reads(d, statics(d), parse_plan_text("0: (go s1 s2)").items)
    assert reads.facts == {("safe", "s2")} and reads.whole_predicates == {"near"}
    assert reads.keeps_fact(("near", "s1", "s3")) and not reads.keeps_fact(("safe", "s3"))


def test_the_movement_analysis_finds_pure_moves_only():
    d, p = _models(scale_domain("patrol"), problem_text("patrol", 20))
    st = statics(d)
    mv = movement(d, roles(d, p, st), st)
    assert mv is not None and mv.action == "move" and mv.duration == 5.0
    # the charging domain's move spends charge (a numeric effect): not a pure move
    d = read_domain(corpus_file("plansys2_executor__test__pddl__domain_charging.pddl"))
    p = parse_problem(
        "(define (problem q) (:domain charging) (:objects r - robot a b c - waypoint)"
        " (:init (robot_at r a) (connected a b) (connected b a) (connected b c) (connected c b))"
        " (:goal (and (patrolled b) (patrolled c))))",
        domain=d,
    )
    st = statics(d)
    assert movement(d, roles(d, p, st), st) is None


def test_the_grounding_estimate_sees_the_factorys_wall():
    d, p = _models((corpus_file(FACTORY)).read_text(), plansys2_factory_problem_text(cars=40, robots=4))
    st = statics(d)
    big = ground_actions(d, p, st, universe_of(d, p))
    d2, p2 = _models((corpus_file(FACTORY)).read_text(), plansys2_factory_problem_text(cars=3, robots=3))
    small = ground_actions(d2, p2, st, universe_of(d2, p2))
    assert big > 1e7 > 1e3 > small  # assemble: robots x wheels x bodies x steering wheels x cars


def test_a_factory_decomposes_into_subproblems_of_two_cars_and_its_plan_passes_both_validators():
    dt, pt = corpus_file(FACTORY).read_text(), plansys2_factory_problem_text(cars=12, robots=4)
    d, p = _models(dt, pt)
    out = _decompose(d, p)
    assert out.status == "solved", out.message
    assert validate_plan(d, p, out.plan).ok and _kairos_accepts(dt, pt, out.plan)
    assert "kairos" in out.validated_by and out.peak_concurrency > 1  # robots work at once
    assert any(
        "12 subgoals" in line and "8 subproblems" in line for line in out.explain
    )  # 3 cars a robot: 2 + 1
    assert {i.args[0] for i in out.plan.items} == {"robot1", "robot2", "robot3", "robot4"}


def test_a_subproblem_that_is_a_copy_of_one_planned_before_gets_its_plan_renamed():
    from plansys.planner.passes.shapes import abstract_plan, concrete_plan, shape_of

    # 20 cars (more than roles.SMALL: not kept whole), 5 a robot: subproblems of 2, 2 and 1
    dt, pt = corpus_file(FACTORY).read_text(), plansys2_factory_problem_text(cars=20, robots=4)
    d, p = _models(dt, pt)
    out = _decompose(d, p)
    assert out.status == "solved", out.message
    line = next(x for x in out.explain if x.startswith("subproblems: 12,"))
    reused = int(re.search(r"(\d+) of them copies of one planned before", line).group(1))
    assert 8 <= reused < 12  # two cars or one, the same pieces brought the same way
    assert validate_plan(d, p, out.plan).ok and _kairos_accepts(dt, pt, out.plan)
    # a shape ignores names and nothing else: renamed objects give the same shape, and a plan
    # renamed from one to the other names the other's objects; a fact moved gives another shape
    small = plansys2_factory_problem_text(cars=2, robots=1)
    renamed = small.replace("robot1", "robot_z").replace("car_1", "car_q")
    moved = small.replace("(piece_at wheel_1 wheels_zone)", "(piece_at wheel_1 body_car_zone)")
    assert renamed != small != moved
    a, b = shape_of(_models(dt, small)[1]), shape_of(_models(dt, renamed)[1])
    assert a.key == b.key and a.names != b.names
    assert shape_of(_models(dt, moved)[1]).key != a.key
    plan = _decompose(*_models(dt, small)).plan
    back = concrete_plan(abstract_plan(plan, a), b)
    rename = dict(zip(a.names, b.names))
    assert [i.args for i in back.items] == [[rename.get(x, x) for x in i.args] for i in plan.items]
    assert any("robot_z" in i.args for i in back.items)


def test_subproblems_on_a_grid_plan_abstract_steps_expanded_to_real_walks():
    dt, pt = scale_domain("cooking"), problem_text("cooking", 120)
    d, p = _models(dt, pt)
    out = _decompose(d, p)
    assert out.status == "solved", out.message
    assert validate_plan(d, p, out.plan).ok and _kairos_accepts(dt, pt, out.plan)
    line = next(x for x in out.explain if x.startswith("subproblems:"))
    planned = int(re.match(r"subproblems: (\d+)", line).group(1))
    abstract = int(re.search(r"(\d+) planned on abstract paths", line).group(1))
    assert abstract == planned > 0  # each dish: its robot, ingredients, pantries and stoves only
    assert int(line.split("largest ")[1].split()[0]) < 20  # of 120 objects
    # every walk between two things a robot does is a shortest one (no hops through places
    # where it does nothing)
    adjacent: dict[str, list[str]] = {}
    for f in p.init_facts:
        if f.predicate == "connected":
            adjacent.setdefault(f.args[0], []).append(f.args[1])
    walks: dict[str, list] = {}
    for it in sorted(out.plan.items, key=lambda i: i.start):
        walk = walks.setdefault(it.args[0], [])
        if it.name == "move":
            walk.append(it)
        elif walk:
            assert len(shortest_path(walk[0].args[1], walk[-1].args[2], adjacent)) == len(walk) + 1
            walk.clear()


def test_an_abstract_tour_expands_to_the_shortest_walks_between_where_the_agent_acts():
    from plansys.planner.plan import Plan, PlanItem

    d, p = _models(scale_domain("cooking"), problem_text("cooking", 120))
    st = statics(d)
    mv = movement(d, roles(d, p, st), st)
    # a line a - b - c - d; the abstract tour hops a -> d -> b (nothing done at d), picks, and
    # goes b -> c -> b (back where it was) before adding
    line = {"a": ["b"], "b": ["a", "c"], "c": ["b", "d"], "d": ["c"]}
    steps = [
        ("move", ["r", "a", "d"], 4.0),
        ("move", ["r", "d", "b"], 4.0),
        ("pick", ["r", "i", "b"], 1.0),
        ("move", ["r", "b", "c"], 4.0),
        ("move", ["r", "c", "b"], 4.0),
        ("add_ingredient", ["r", "i", "x", "b"], 2.0),
    ]
    abstract = Plan.of([PlanItem.of(5.0 * k, n, a, dur) for k, (n, a, dur) in enumerate(steps)])
    got = expand(abstract, mv, line, {}, 0.001)
    assert [(i.name, i.args) for i in got.items] == [
        ("move", ["r", "a", "b"]),
        ("pick", ["r", "i", "b"]),
        ("add_ingredient", ["r", "i", "x", "b"]),
    ]
    assert [i.start for i in got.items] == pytest.approx([0.0, 4.001, 5.002])


def test_a_robot_that_can_teleport_to_a_charger_gets_the_one_near_its_goal():
    # PlanSys2's simple domain: askcharge takes a robot to any charging point; the subproblem
    # keeps the chargers nearest to the goal room and their ways to it, so the plan teleports
    # there instead of walking the grid (no path abstraction: askcharge also moves)
    dt, pt = scale_domain("simple"), gen_simple_grid(16, 4, random.Random(2))
    d, p = _models(dt, pt)
    out = _decompose(d, p)
    assert out.status == "solved", out.message
    assert validate_plan(d, p, out.plan).ok and _kairos_accepts(dt, pt, out.plan)
    assert not any("paths:" in line for line in out.explain)
    assert out.plan.makespan < 5 * 16  # walking across the grid would take 5 s a room


def test_a_subgoal_a_later_subproblem_undid_is_planned_again():
    d = read_domain(DATA / "clobber_domain.pddl")
    p = read_problem(DATA / "clobber_problem.pddl", d)
    out = _decompose(d, p)
    assert out.status == "solved", out.message
    # the agenda planned blow, soak (which undid it), blow again; the first blow is then
    # not needed and is left out of the merged plan
    assert [i.name for i in out.plan.items] == ["soak", "blow"]
    assert validate_plan(d, p, out.plan).ok
    assert any("1 subgoals planned again" in line for line in out.explain)
    assert any("without the 1 actions it does not need" in line for line in out.explain)


def test_patrol_goals_are_shared_out_evenly_between_robots():
    d, p = _models(scale_domain("patrol"), problem_text("patrol", 120))
    r = roles(d, p, statics(d))
    dec = decompose(p, r, 2, 16)
    per_robot: dict[str, int] = {}
    for sub in dec.subtasks:
        per_robot[sub.agent] = per_robot.get(sub.agent, 0) + len(sub.goals)
    counts = sorted(per_robot.values())
    assert len(counts) == len(r.agents) and counts[-1] <= 1.3 * counts[0]


def test_each_patrol_robot_walks_its_whole_region_in_one_subproblem():
    # one tour per robot (up to PLACE_CHUNK places): fewer, larger tours were faster and
    # shorter than tours of 16 (patrol at 1,000 objects: 67 subproblems -> 11)
    d, p = _models(scale_domain("patrol"), problem_text("patrol", 120))
    out = _decompose(d, p)
    assert out.solved and out.stats["subproblems"] == len(roles(d, p, statics(d)).agents) == 4
    assert validate_plan(d, p, out.plan).ok


def test_plan_explain_says_a_large_factory_was_decomposed(tmp_path):
    (tmp_path / "domain.pddl").write_text(corpus_file(FACTORY).read_text())
    (tmp_path / "problem.pddl").write_text(plansys2_factory_problem_text(cars=75, robots=10))
    cmd = [sys.executable, "-m", "plansys.cli.main", "plan", "--explain", "--json", "--timeout", "60"]
    got = subprocess.run(
        [*cmd, str(tmp_path / "domain.pddl"), str(tmp_path / "problem.pddl")], capture_output=True, text=True
    )
    assert got.returncode == 0, got.stderr
    doc = json.loads(got.stdout)
    assert doc["status"] == "solved" and doc["engine"] == "decompose"
    assert any("decomposed first" in line for line in doc["explain"])
    assert any(
        line.startswith("merged:") and "validated by plansys and Kairos" in line for line in doc["explain"]
    )


@pytest.mark.parametrize("seed", [1])
def test_a_decomposed_plan_does_not_depend_on_the_order_of_the_knowledge_base(seed):
    from tests.insertion_orders import filled_in_random_order

    d, p = _models((corpus_file(FACTORY)).read_text(), plansys2_factory_problem_text(cars=8, robots=3))
    plans = set()
    for k in range(3):
        pe = filled_in_random_order(d, p, seed + k)
        out = _decompose(d, pe.to_problem())
        assert out.status == "solved", out.message
        plans.add(out.plan.to_text())
    assert len(plans) == 1


def test_a_road_trip_over_441_waypoints_is_decomposed_first_and_about_as_short_as_kairos_alone():
    # about 1.3e4 ground actions: above GROUNDING_LIMIT, so the decomposition plans it (33 MB
    # against Kairos's 106 on the whole); its merged plan, without the refuels and drives it
    # does not need, is within a few per cent of Kairos's (290.5 against 278.2 on a quiet
    # machine; the leaving out is time-bound, hence the margin)
    import kairos
    from gen_scaled import SCALE_CASES, scale_problem_text

    from plansys.planner import Planner

    case = next(c for c in SCALE_CASES if c.label == "441 waypoints")
    dt, pt = scale_domain("road_trip"), scale_problem_text(case)
    d, p = _models(dt, pt)
    with Planner(timeout=60.0) as planner:
        res = planner.solve(d, p)
    assert res.solved and res.engine == "decompose", res.message
    assert any("decomposed first" in line for line in res.explain)
    assert any("actions it does not need" in line for line in res.explain)
    assert validate_plan(d, p, res.plan).ok and _kairos_accepts(dt, pt, res.plan)
    kp = kairos.parse_problem(pt, kairos.parse_domain(dt))
    alone = kairos.Planner().solve(kp, timeout=60.0, anytime=False, threads=1)
    assert res.plan.makespan <= 1.08 * alone.plan.makespan()


def test_a_subproblem_that_takes_far_longer_than_the_others_is_split_early():
    from types import SimpleNamespace

    from plansys.planner.strategies import decompose as dc

    agenda = SimpleNamespace(planned_s=[0.01, 0.02, 0.05, 0.01, 0.02])
    assert dc._Agenda._limit(agenda, 0, 4) == dc.SPLIT_AFTER_MIN_S  # 20 x 0.02 s, at least 0.5 s
    agenda.planned_s = [0.1] * 5
    assert dc._Agenda._limit(agenda, 0, 4) == 2.0
    assert dc._Agenda._limit(agenda, 0, 1) == dc.SUBPROBLEM_LIMIT_S[0]  # one subgoal: no halves
    assert dc._Agenda._limit(agenda, 1, 4) == dc.SUBPROBLEM_LIMIT_S[1]  # a wider selection: its own
    assert dc._Agenda._limit(SimpleNamespace(planned_s=[0.01]), 0, 4) == dc.SUBPROBLEM_LIMIT_S[0]


def test_walks_from_a_place_asked_again_come_from_its_kept_tree_and_are_the_shortest_paths():
    from plansys.planner.passes.paths import Walks

    rng = random.Random(3)
    nodes = [f"z{k}" for k in range(60)]
    adjacent: dict[str, list[str]] = {n: [] for n in nodes}
    for k in range(1, 60):  # a random connected graph with cycles
        for other in {nodes[rng.randrange(k)], nodes[rng.randrange(k)]}:
            adjacent[nodes[k]].append(other)
            adjacent[other].append(nodes[k])
    walks = Walks(adjacent)
    for a in ("z0", "z7"):
        for b in nodes:
            assert walks.path(a, b) == shortest_path(a, b, adjacent)
    assert set(walks.trees) == {"z0", "z7"}  # each asked more than once: its whole tree kept
    assert walks.path("z5", "z9") == shortest_path("z5", "z9", adjacent) and "z5" not in walks.trees


class _SlowedSearch:
    """A stand-in KairosSearch that gets ``share`` of a core (a loaded machine) and finds its
    plan after ``plan_at_cpu`` CPU seconds; ``measured=False``: no per-thread CPU clock."""

    def __init__(self, share: float, plan_at_cpu: float, measured: bool = True) -> None:
        self.share, self.plan_at_cpu, self.measured = share, plan_at_cpu, measured
        self.cpu = 0.0

    def cpu_s(self):
        return self.cpu if self.measured else None

    def first(self, timeout: float):
        import time

        time.sleep(timeout)
        self.cpu += self.share * timeout
        return "plan" if self.cpu >= self.plan_at_cpu else None

    def running(self) -> bool:
        return True


def test_a_subproblem_search_slowed_by_the_load_keeps_its_cpu_budget_and_is_not_split():
    from plansys.planner.strategies import decompose as dc

    # a quarter of a core: the plan needs 0.08 s of CPU (~0.32 s of wall), the budget is 0.1 s:
    # by the wall clock it would have been cut at 0.1 s and the subproblem split
    plan, out_of_budget = dc._first_within(_SlowedSearch(0.25, 0.08), 0.1, 2.0)
    assert plan == "plan" and not out_of_budget


def test_a_subproblem_search_that_spends_its_cpu_budget_without_a_plan_is_cut_for_splitting():
    import time

    from plansys.planner.strategies import decompose as dc

    t = time.monotonic()
    plan, out_of_budget = dc._first_within(_SlowedSearch(0.5, 5.0), 0.1, 2.0)
    assert plan is None and out_of_budget
    assert time.monotonic() - t < 1.0  # cut at ~0.2 s of wall (0.1 s of CPU), not the 2 s limit


def test_without_a_cpu_clock_the_split_budget_is_wall_seconds():
    import time

    from plansys.planner.strategies import decompose as dc

    t = time.monotonic()
    plan, out_of_budget = dc._first_within(_SlowedSearch(1.0, 5.0, measured=False), 0.1, 2.0)
    assert plan is None and out_of_budget and time.monotonic() - t < 1.0
