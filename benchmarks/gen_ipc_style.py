"""Seeded generator of the IPC-style temporal set (``benchmarks/problems/ipc/<family>/``).

Why: issue 9's IPC figures (23 domains, 69 instances) were measured on held-out files we do
not have. This set is our own of the same kind: temporal domains (numeric where the IPC
originals are) written in the style of the IPC 2002-2011 temporal tracks, three to four
instances of growing size per family, every instance solvable by construction. The domain
files are hand-written (``domain.pddl`` per family); this script writes the problems.

Three families carry the reader quirks of real IPC files (``quirk``): ``zenotravel-fuel``
(a 0-ary function used without parentheses), ``storage`` (a type under two parents) and
``tms`` (objects declared with two types). Three need concurrent actions
(``required_concurrency``): ``tms``, ``turnandopen``, ``matchcellar``. One needs an action
to overlap itself (``self_overlap``): ``relay``, which Kairos alone cannot solve.

Usage: ``python benchmarks/gen_ipc_style.py [--out DIR] [--seed N] [--check]``: writes
``pNN.pddl`` next to each domain (default: the committed folder, seed 1); ``--check``
exits 1 if the files on disk differ from what the seed produces.
"""

from __future__ import annotations

import argparse
import random
import sys
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

IPC_DIR = Path(__file__).resolve().parent / "problems" / "ipc"
DEFAULT_SEED = 1


@dataclass(frozen=True)
class Family:
    """One domain family: its generator, the size parameter of each instance, its marks."""

    name: str
    generate: Callable[[int, random.Random], str]
    sizes: tuple[int, ...]
    quirk: str | None = None
    required_concurrency: bool = False
    self_overlap: bool = False  # a plan needs one ground durative action to overlap itself


def _problem(name: str, domain: str, objects: dict[str, list[str]], init: list[str], goal: list[str]) -> str:
    """PDDL problem text; ``objects`` maps a type to its objects (one line per type)."""
    objs = "\n".join(f"    {' '.join(names)} - {t}" for t, names in objects.items() if names)
    facts = "\n".join(f"    {f}" for f in init)
    goals = "\n".join(f"      {g}" for g in goal)
    return (
        f"(define (problem {name})\n  (:domain {domain})\n  (:objects\n{objs})\n"
        f"  (:init\n{facts})\n  (:goal (and\n{goals}))\n  (:metric minimize (total-time)))\n"
    )


def _connected_graph(n: int, extra: int, rng: random.Random) -> list[tuple[int, int]]:
    """Undirected edges of a random connected graph on ``n`` nodes: a random tree + extras."""
    edges = set()
    for i in range(1, n):
        j = rng.randrange(i)
        edges.add((j, i))
    for _ in range(extra):
        a, b = rng.sample(range(n), 2) if n > 1 else (0, 0)
        if a != b:
            edges.add((min(a, b), max(a, b)))
    return sorted(edges)


# --- zenotravel (and the quirk variant) -------------------------------------------------


def _zenotravel(size: int, rng: random.Random, domain: str) -> str:
    cities = [f"city{i}" for i in range(size + 2)]
    planes = [f"plane{i}" for i in range(max(1, size // 2))]
    people = [f"person{i}" for i in range(size * 2)]
    init = ["(= (boarding-time) 0.3)", "(= (debarking-time) 0.6)"]
    if domain == "zenotravel-fuel":
        init.append("(= (total-fuel-used) 0)")
    for a in cities:
        for b in cities:
            if a != b:
                init.append(f"(= (distance {a} {b}) {rng.randint(300, 900)})")
    for p in planes:
        cap = rng.randint(3000, 6000)
        init += [
            f"(at {p} {rng.choice(cities)})",
            f"(= (capacity {p}) {cap})",
            f"(= (fuel {p}) {rng.randint(cap // 3, cap)})",
            f"(= (slow-speed {p}) {rng.randint(150, 220)})",
            f"(= (fast-speed {p}) {rng.randint(300, 420)})",
            f"(= (slow-burn {p}) {rng.randint(2, 4)})",
            f"(= (fast-burn {p}) {rng.randint(5, 8)})",
            f"(= (refuel-rate {p}) {rng.randint(400, 900)})",
            f"(= (onboard {p}) 0)",
            f"(= (zoom-limit {p}) {rng.randint(2, 6)})",
        ]
    goal = []
    for person in people:
        start = rng.choice(cities)
        init.append(f"(at {person} {start})")
        goal.append(f"(at {person} {rng.choice([c for c in cities if c != start])})")
    goal.append(f"(at {planes[0]} {rng.choice(cities)})")
    objects = {"aircraft": planes, "person": people, "city": cities}
    return _problem(f"{domain}-{size}", domain, objects, init, goal)


def gen_zenotravel(size: int, rng: random.Random) -> str:
    return _zenotravel(size, rng, "zenotravel")


def gen_zenotravel_fuel(size: int, rng: random.Random) -> str:
    return _zenotravel(size, rng, "zenotravel-fuel")


# --- driverlog ----------------------------------------------------------------------------


def gen_driverlog(size: int, rng: random.Random) -> str:
    locs = [f"s{i}" for i in range(size + 2)]
    drivers = [f"driver{i}" for i in range(max(1, size // 2))]
    trucks = [f"truck{i}" for i in range(max(1, size // 2))]
    packages = [f"package{i}" for i in range(size + 1)]
    init = []
    for a, b in _connected_graph(len(locs), size // 2, rng):
        t = rng.randint(10, 90)
        for x, y in ((a, b), (b, a)):
            init += [f"(link {locs[x]} {locs[y]})", f"(= (time-to-drive {locs[x]} {locs[y]}) {t})"]
    # walking: a path node between the two ends of every edge of a connected walking graph
    paths = []
    for a, b in _connected_graph(len(locs), 0, rng):
        p = f"p{len(paths)}"
        paths.append(p)
        for x in (locs[a], locs[b]):
            t = rng.randint(5, 60)
            init += [
                f"(path {x} {p})",
                f"(path {p} {x})",
                f"(= (time-to-walk {x} {p}) {t})",
                f"(= (time-to-walk {p} {x}) {t})",
            ]
    goal = []
    for d in drivers:
        init.append(f"(at {d} {rng.choice(locs)})")
        goal.append(f"(at {d} {rng.choice(locs)})")
    for t in trucks:
        init += [f"(at {t} {rng.choice(locs)})", f"(empty {t})"]
    goal.append(f"(at {trucks[0]} {rng.choice(locs)})")
    for p in packages:
        start = rng.choice(locs)
        init.append(f"(at {p} {start})")
        goal.append(f"(at {p} {rng.choice([x for x in locs if x != start])})")
    objects = {"driver": drivers, "truck": trucks, "obj": packages, "location": locs + paths}
    return _problem(f"driverlog-{size}", "driverlog", objects, init, goal)


# --- depots -------------------------------------------------------------------------------


def gen_depots(size: int, rng: random.Random) -> str:
    depots = [f"depot{i}" for i in range(max(1, size // 2))]
    distributors = [f"distributor{i}" for i in range(max(1, size // 2))]
    places = depots + distributors
    trucks = [f"truck{i}" for i in range(max(1, size // 2))]
    pallets = [f"pallet{i}" for i in range(len(places) + size // 2)]
    hoists = [f"hoist{i}" for i in range(len(places))]
    crates = [f"crate{i}" for i in range(size * 2)]
    init = []
    for a in places:
        for b in places:
            if a != b:
                init.append(f"(= (distance {a} {b}) {rng.randint(1, 10)})")
    for t in trucks:
        init += [f"(at {t} {rng.choice(places)})", f"(= (speed {t}) {rng.randint(5, 10)})"]
    for h, p in zip(hoists, places):
        init += [f"(at {h} {p})", f"(available {h})", f"(= (power {h}) {rng.randint(5, 10)})"]
    pallet_place = {pl: places[i] if i < len(places) else rng.choice(places) for i, pl in enumerate(pallets)}

    def towers(items: list[str]) -> dict[str, list[str]]:
        stacks: dict[str, list[str]] = {pl: [] for pl in pallets}
        for c in items:
            stacks[rng.choice(pallets)].append(c)
        return stacks

    for pl, stack in towers(crates).items():
        init.append(f"(at {pl} {pallet_place[pl]})")
        below = pl
        for c in stack:
            init += [f"(at {c} {pallet_place[pl]})", f"(on {c} {below})"]
            below = c
        init.append(f"(clear {below})")
    for c in crates:
        init.append(f"(= (weight {c}) {rng.randint(5, 40)})")
    goal = []
    moved = rng.sample(crates, max(1, (len(crates) * 2) // 3))
    for pl, stack in towers(moved).items():
        below = pl
        for c in stack:
            goal.append(f"(on {c} {below})")
            below = c
    objects = {
        "depot": depots,
        "distributor": distributors,
        "truck": trucks,
        "pallet": pallets,
        "hoist": hoists,
        "crate": crates,
    }
    return _problem(f"depots-{size}", "depots", objects, init, goal)


# --- rovers -------------------------------------------------------------------------------


def gen_rovers(size: int, rng: random.Random) -> str:
    wps = [f"waypoint{i}" for i in range(size + 3)]
    rovers = [f"rover{i}" for i in range(max(1, size // 2))]
    stores = [f"rover{i}store" for i in range(len(rovers))]
    cameras = [f"camera{i}" for i in range(len(rovers))]
    modes = ["colour", "high_res", "low_res"]
    objectives = [f"objective{i}" for i in range(max(1, size // 2 + 1))]
    init = ["(at_lander general waypoint0)", "(channel_free general)", "(in_sun waypoint0)"]
    edges = _connected_graph(len(wps), size, rng)
    for a, b in edges:
        init += [f"(visible {wps[a]} {wps[b]})", f"(visible {wps[b]} {wps[a]})"]
    for w in wps[1:]:
        if rng.random() < 0.4:
            init.append(f"(in_sun {w})")
    for r, s, c in zip(rovers, stores, cameras):
        init += [
            f"(at {r} {rng.choice(wps)})",
            f"(available {r})",
            f"(store_of {s} {r})",
            f"(empty {s})",
            f"(= (energy {r}) {rng.randint(30, 60)})",
            f"(= (recharge-rate {r}) {rng.randint(5, 12)})",
            f"(on_board {c} {r})",
            f"(calibration_target {c} {rng.choice(objectives)})",
        ]
        init += [f"(supports {c} {m})" for m in modes]
        for a, b in edges:
            init += [f"(can_traverse {r} {wps[a]} {wps[b]})", f"(can_traverse {r} {wps[b]} {wps[a]})"]
    for o in objectives:
        for w in rng.sample(wps, min(len(wps), 2)):
            init.append(f"(visible_from {o} {w})")
    goal = []
    for w in rng.sample(wps[1:], min(len(wps) - 1, max(1, size // 2 + 1))):
        init.append(f"(at_soil_sample {w})")
        goal.append(f"(communicated_soil_data {w})")
    for w in rng.sample(wps[1:], min(len(wps) - 1, max(1, size // 2))):
        init.append(f"(at_rock_sample {w})")
        goal.append(f"(communicated_rock_data {w})")
    for o in rng.sample(objectives, max(1, len(objectives) // 2)):
        goal.append(f"(communicated_image_data {o} {rng.choice(modes)})")
    objects = {
        "rover": rovers,
        "waypoint": wps,
        "store": stores,
        "camera": cameras,
        "mode": modes,
        "lander": ["general"],
        "objective": objectives,
    }
    return _problem(f"rovers-{size}", "rovers", objects, init, goal)


# --- satellite ----------------------------------------------------------------------------


def gen_satellite(size: int, rng: random.Random) -> str:
    sats = [f"satellite{i}" for i in range(max(1, size // 2))]
    modes = [f"mode{i}" for i in range(3)]
    dirs = [f"star{i}" for i in range(size + 2)] + [f"planet{i}" for i in range(size * 2)]
    instruments: list[str] = []
    init = []
    for a in dirs:
        for b in dirs:
            if a != b:
                init.append(f"(= (slew_time {a} {b}) {rng.randint(5, 90)}.{rng.randint(0, 9)})")
    for s in sats:
        init += [f"(pointing {s} {rng.choice(dirs)})", f"(power_avail {s})"]
        for _ in range(rng.randint(1, 2)):
            i = f"instrument{len(instruments)}"
            instruments.append(i)
            target = rng.choice(dirs[: size + 2])
            init += [
                f"(on_board {i} {s})",
                f"(calibration_target {i} {target})",
                f"(= (calibration_time {i} {target}) {rng.randint(5, 40)}.{rng.randint(0, 9)})",
            ]
            init += [f"(supports {i} {m})" for m in rng.sample(modes, rng.randint(1, 3))]
    supported = sorted({f.split()[2][:-1] for f in init if f.startswith("(supports")})
    goal = [f"(have_image {d} {rng.choice(supported)})" for d in dirs[size + 2 :]]
    goal.append(f"(pointing {sats[0]} {rng.choice(dirs)})")
    objects = {"satellite": sats, "instrument": instruments, "mode": modes, "direction": dirs}
    return _problem(f"satellite-{size}", "satellite", objects, init, goal)


# --- storage (type under two parents) ---------------------------------------------------


def gen_storage(size: int, rng: random.Random) -> str:
    rows, cols = max(2, size), 3
    depot_areas = [[f"depot0-{r}-{c}" for c in range(cols)] for r in range(rows)]
    flat = [a for row in depot_areas for a in row]
    crates = [f"crate{i}" for i in range(size + 1)]
    container_areas = [f"container-0-{i}" for i in range(len(crates))]
    hoists = [f"hoist{i}" for i in range(max(1, (size + 1) // 2))]
    init = []
    for r in range(rows):
        for c in range(cols):
            for dr, dc in ((0, 1), (1, 0)):
                if r + dr < rows and c + dc < cols:
                    a, b = depot_areas[r][c], depot_areas[r + dr][c + dc]
                    init += [f"(connected {a} {b})", f"(connected {b} {a})"]
    for a in flat:
        init.append(f"(in {a} depot0)")
    for a in container_areas:
        init += [f"(in {a} container0)", f"(connected {a} loadarea)", f"(connected loadarea {a})"]
    init += [f"(connected loadarea {depot_areas[0][0]})", f"(connected {depot_areas[0][0]} loadarea)"]
    for crate, area in zip(crates, container_areas):
        init += [f"(on {crate} {area})", f"(in {crate} container0)"]
    hoist_areas = rng.sample(flat[1:], len(hoists))
    for h, a in zip(hoists, hoist_areas):
        init += [f"(at {h} {a})", f"(available {h})"]
    init += [f"(clear {a})" for a in flat if a not in hoist_areas]
    goal = [f"(in {c} depot0)" for c in crates]
    objects = {
        "storearea": flat + container_areas,
        "transitarea": ["loadarea"],
        "hoist": hoists,
        "crate": crates,
        "container": ["container0"],
        "depot": ["depot0"],
    }
    return _problem(f"storage-{size}", "storage", objects, init, goal)


# --- temporal machine shop (objects with two types) ---------------------------------------


def gen_tms(size: int, rng: random.Random) -> str:
    pieces = [f"piece{i}" for i in range(size * 2)]
    both = [f"kiln{i}" for i in range(max(1, size // 2))]
    only8 = [f"kilnx{i}" for i in range(max(1, size // 2))]
    init = [f"(ready {k})" for k in both + only8]
    init += [f"(= (bake-time {p}) {rng.randint(2, 7)})" for p in pieces]
    order = pieces[:]
    rng.shuffle(order)
    goal = []
    for a, b in zip(order[0::2], order[1::2]):
        init.append(f"(pair {a} {b})")
        goal.append(f"(baked-structure {a} {b})")
    objs = "\n".join(
        [
            f"    {' '.join(pieces)} - piece",
            f"    {' '.join(both + only8)} - kiln8",
            f"    {' '.join(both)} - kiln20",
        ]
    )
    facts = "\n".join(f"    {f}" for f in init)
    goals = "\n".join(f"      {g}" for g in goal)
    return (
        f"(define (problem tms-{size})\n  (:domain tms)\n  (:objects\n{objs})\n"
        f"  (:init\n{facts})\n  (:goal (and\n{goals}))\n  (:metric minimize (total-time)))\n"
    )


# --- elevators ----------------------------------------------------------------------------


def gen_elevators(size: int, rng: random.Random) -> str:
    block = 4
    nfloors = block * max(1, size // 2) + 1
    floors = [f"n{i}" for i in range(nfloors)]
    blocks = (nfloors - 1) // block
    slow = [f"slow{i}" for i in range(blocks)]
    fast = [f"fast{i}" for i in range(max(1, blocks // 2))]
    passengers = [f"p{i}" for i in range(size * 2)]
    init = []
    for i in range(nfloors):
        for j in range(i + 1, nfloors):
            init += [
                f"(above {floors[i]} {floors[j]})",
                f"(= (travel-slow {floors[i]} {floors[j]}) {6 + 2 * (j - i)})",
                f"(= (travel-fast {floors[i]} {floors[j]}) {7 + (j - i)})",
            ]
    for b, lift in enumerate(slow):
        reach = floors[b * block : (b + 1) * block + 1]
        init += [f"(reachable-floor {lift} {f})" for f in reach]
        init += [
            f"(lift-at {lift} {rng.choice(reach)})",
            f"(= (passengers {lift}) 0)",
            f"(= (capacity {lift}) {rng.randint(2, 3)})",
        ]
    for lift in fast:
        reach = floors[0::2]
        init += [f"(reachable-floor {lift} {f})" for f in reach]
        init += [
            f"(lift-at {lift} {rng.choice(reach)})",
            f"(= (passengers {lift}) 0)",
            f"(= (capacity {lift}) {rng.randint(3, 5)})",
        ]
    goal = []
    for p in passengers:
        a, b = rng.sample(floors, 2)
        init.append(f"(passenger-at {p} {a})")
        goal.append(f"(passenger-at {p} {b})")
    objects = {"slow-elevator": slow, "fast-elevator": fast, "passenger": passengers, "floor": floors}
    return _problem(f"elevators-{size}", "elevators", objects, init, goal)


# --- crew planning ------------------------------------------------------------------------


def gen_crewplanning(size: int, rng: random.Random) -> str:
    crew = [f"c{i}" for i in range(max(1, size // 2))]
    days = [f"d{i}" for i in range(size + 1)]
    filters = [f"f{i}" for i in range(size)]
    payloads = [f"pa{i}" for i in range(size + 1)]
    equipment = ["e0"] + (["e1"] if size > 2 else [])
    init = [f"(next {a} {b})" for a, b in zip(days, days[1:])]
    init += [f"(done_sleep {c} d0)" for c in crew] + [f"(unused {e})" for e in equipment]
    goal = [f"(done_sleep {c} {days[-1]})" for c in crew]
    for f in filters:
        d = rng.choice(days[1:])
        init.append(f"(filter_due {f} {d})")
        goal.append(f"(changed {f} {d})")
    goal += [f"(payload_done {p})" for p in payloads]
    objects = {
        "crewmember": crew,
        "day": days,
        "filter": filters,
        "payload": payloads,
        "equipment": equipment,
    }
    return _problem(f"crewplanning-{size}", "crewplanning", objects, init, goal)


# --- parking ------------------------------------------------------------------------------


def _parking_layout(cars: list[str], curbs: list[str], rng: random.Random) -> list[str]:
    """Facts of a random legal layout: each car at a curb or beside a car that is at one."""
    order = cars[:]
    rng.shuffle(order)
    free_curbs = curbs[:]
    rng.shuffle(free_curbs)
    facts, fronts = [], []
    for car in order:
        if fronts and (not free_curbs or rng.random() < 0.5):
            front = fronts.pop(rng.randrange(len(fronts)))
            facts.append(f"(behind-car {car} {front})")
        else:
            facts += [f"(at-curb {car})", f"(at-curb-num {car} {free_curbs.pop()})"]
            fronts.append(car)
    return facts


def gen_parking(size: int, rng: random.Random) -> str:
    curbs = [f"curb_{i}" for i in range(size + 2)]
    cars = [f"car_{i}" for i in range(2 * size)]
    init = _parking_layout(cars, curbs, rng)
    used_curbs = {f.split()[2][:-1] for f in init if f.startswith("(at-curb-num")}
    covered = {f.split()[2][:-1] for f in init if f.startswith("(behind-car")}
    init += [f"(curb-clear {k})" for k in curbs if k not in used_curbs]
    init += [f"(car-clear {c})" for c in cars if c not in covered]
    goal = [f for f in _parking_layout(cars, curbs, rng) if not f.startswith("(at-curb ")]
    objects = {"car": cars, "curb": curbs}
    return _problem(f"parking-{size}", "parking", objects, init, goal)


# --- turn and open (required concurrency) -------------------------------------------------


def gen_turnandopen(size: int, rng: random.Random) -> str:
    rooms = [f"room{i}" for i in range(size + 2)]
    doors: list[str] = []
    robots = [f"robot{i}" for i in range(max(1, size // 2))]
    grippers = ["rgripper", "lgripper"]
    balls = [f"ball{i}" for i in range(size * 2)]
    init = []
    for a, b in _connected_graph(len(rooms), size // 2, rng):
        d = f"door{len(doors)}"
        doors.append(d)
        init += [
            f"(connected {rooms[a]} {rooms[b]} {d})",
            f"(connected {rooms[b]} {rooms[a]} {d})",
            f"(closed {d})",
        ]
    for r in robots:
        init.append(f"(at-robby {r} {rng.choice(rooms)})")
        init += [f"(free {r} {g})" for g in grippers]
    goal = []
    for ball in balls:
        a, b = rng.sample(rooms, 2)
        init.append(f"(at {ball} {a})")
        goal.append(f"(at {ball} {b})")
    objects = {"robot": robots, "room": rooms, "door": doors, "obj": balls, "gripper": grippers}
    return _problem(f"turnandopen-{size}", "turnandopen", objects, init, goal)


# --- match cellar (required concurrency) --------------------------------------------------


def gen_matchcellar(size: int, rng: random.Random) -> str:
    n = size * 2
    matches = [f"match{i}" for i in range(n + rng.randint(0, 1))]
    fuses = [f"fuse{i}" for i in range(n)]
    people = [f"electrician{i}" for i in range(max(1, size // 2))]
    init = [f"(unused {m})" for m in matches] + [f"(handfree {e})" for e in people]
    goal = [f"(mended {f})" for f in fuses]
    objects = {"match": matches, "fuse": fuses, "electrician": people}
    return _problem(f"matchcellar-{size}", "matchcellar", objects, init, goal)


# --- openstacks ---------------------------------------------------------------------------


def gen_openstacks(size: int, rng: random.Random) -> str:
    orders = [f"o{i}" for i in range(size + 2)]
    products = [f"p{i}" for i in range(size + 2)]
    counts = [f"n{i}" for i in range(len(orders) + 1)]
    init = ["(stacks-avail n0)", "(machine-free)"]
    init += [f"(next-count {a} {b})" for a, b in zip(counts, counts[1:])]
    includes = set()
    for o in orders:
        for p in rng.sample(products, rng.randint(1, min(3, len(products)))):
            includes.add((o, p))
    for p in products:
        if not any(q == p for _, q in includes):
            includes.add((rng.choice(orders), p))
    init += [f"(includes {o} {p})" for o, p in sorted(includes)]
    init += [f"(waiting {o})" for o in orders] + [f"(not-made {p})" for p in products]
    init += [f"(= (make-time {p}) {rng.randint(1, 10)})" for p in products]
    goal = [f"(shipped {o})" for o in orders]
    objects = {"order": orders, "product": products, "count": counts}
    return _problem(f"openstacks-{size}", "openstacks", objects, init, goal)


# --- floor tile ---------------------------------------------------------------------------


def gen_floortile(size: int, rng: random.Random) -> str:
    rows, cols = size + 1, 3 if size < 3 else 4
    tiles = [[f"tile_{r}-{c}" for c in range(cols)] for r in range(rows)]
    robots = [f"robot{i}" for i in range(2)]
    init = ["(available-color white)", "(available-color black)"]
    for r in range(rows):
        for c in range(cols):
            if r + 1 < rows:
                init += [f"(up {tiles[r + 1][c]} {tiles[r][c]})", f"(down {tiles[r][c]} {tiles[r + 1][c]})"]
            if c + 1 < cols:
                init += [
                    f"(right {tiles[r][c + 1]} {tiles[r][c]})",
                    f"(left {tiles[r][c]} {tiles[r][c + 1]})",
                ]
    starts = rng.sample([t for row in tiles for t in row], len(robots))
    for robot, t in zip(robots, starts):
        init += [f"(robot-at {robot} {t})", f"(robot-has {robot} {rng.choice(['white', 'black'])})"]
    init += [f"(clear {t})" for row in tiles for t in row if t not in starts]
    goal = [
        f"(painted {tiles[r][c]} {'white' if (r + c) % 2 else 'black'})"
        for r in range(1, rows)
        for c in range(cols)
    ]
    objects = {"robot": robots, "tile": [t for row in tiles for t in row], "color": ["white", "black"]}
    return _problem(f"floortile-{size}", "floortile", objects, init, goal)


# --- peg solitaire ------------------------------------------------------------------------


def gen_pegsol(size: int, rng: random.Random) -> str:
    """English cross board; the start is ``size`` reverse jumps from one peg in the centre."""
    cells = [(r, c) for r in range(7) for c in range(7) if (2 <= r <= 4) or (2 <= c <= 4)]
    cellset = set(cells)
    name = {rc: f"pos-{rc[0]}-{rc[1]}" for rc in cells}
    lines = []
    for r, c in cells:
        for dr, dc in ((0, 1), (1, 0), (0, -1), (-1, 0)):
            over, to = (r + dr, c + dc), (r + 2 * dr, c + 2 * dc)
            if over in cellset and to in cellset:
                lines.append(((r, c), over, to))
    occupied = {(3, 3)}
    for _ in range(size):
        moves = [(a, b, t) for a, b, t in lines if t in occupied and a not in occupied and b not in occupied]
        if not moves:
            break
        a, b, t = rng.choice(moves)
        occupied -= {t}
        occupied |= {a, b}
    init = [f"(in-line {name[a]} {name[b]} {name[t]})" for a, b, t in lines]
    init += [f"(occupied {name[x]})" if x in occupied else f"(free {name[x]})" for x in cells]
    goal = [f"(occupied {name[(3, 3)]})"] + [f"(free {name[x]})" for x in cells if x != (3, 3)]
    return _problem(f"pegsol-{size}", "pegsol", {"location": [name[x] for x in cells]}, init, goal)


def gen_relay(size: int, rng: random.Random) -> str:
    """``size`` stations; a quarter of them (at random) have relayed already; the goal is
    every station relayed: two overlapping pulses of each of the others."""
    stations = [f"s{k}" for k in range(1, size + 1)]
    done = sorted(rng.sample(range(size), size // 4))
    init = [f"(relayed {stations[k]})" for k in done]
    goal = [f"(relayed {s})" for s in stations]
    return _problem(f"relay-{size}", "relay", {"station": stations}, init, goal)


FAMILIES: tuple[Family, ...] = (
    Family("zenotravel", gen_zenotravel, (2, 4, 7)),
    Family("zenotravel-fuel", gen_zenotravel_fuel, (2, 4, 7), quirk="zeroary-function-without-parens"),
    Family("driverlog", gen_driverlog, (2, 4, 7)),
    Family("depots", gen_depots, (2, 3, 5)),
    Family("rovers", gen_rovers, (2, 4, 7)),
    Family("satellite", gen_satellite, (2, 4, 7)),
    Family("storage", gen_storage, (2, 4, 6), quirk="type-with-two-parents"),
    Family("tms", gen_tms, (2, 4, 7), quirk="object-with-two-types", required_concurrency=True),
    Family("elevators", gen_elevators, (2, 4, 7)),
    Family("crewplanning", gen_crewplanning, (2, 3, 5)),
    Family("parking", gen_parking, (2, 4, 6)),
    Family("turnandopen", gen_turnandopen, (2, 4, 6), required_concurrency=True),
    Family("matchcellar", gen_matchcellar, (2, 4, 8), required_concurrency=True),
    Family("openstacks", gen_openstacks, (2, 5, 9)),
    Family("floortile", gen_floortile, (2, 3, 4)),
    Family("pegsol", gen_pegsol, (4, 8, 14)),
    Family("relay", gen_relay, (3, 6, 12), self_overlap=True),
)


def family(name: str) -> Family:
    for f in FAMILIES:
        if f.name == name:
            return f
    raise KeyError(name)


def instance_seed(base_seed: int, family_name: str, index: int) -> int:
    """A seed per instance that does not depend on Python's hash randomisation."""
    return base_seed * 1_000_003 + zlib.crc32(family_name.encode()) + index


def generate(fam: Family, index: int, seed: int = DEFAULT_SEED) -> str:
    """Problem text of instance ``index`` (0-based) of ``fam``."""
    return fam.generate(fam.sizes[index], random.Random(instance_seed(seed, fam.name, index)))


def problem_name(index: int) -> str:
    return f"p{index + 1:02d}.pddl"


def write_all(out: Path = IPC_DIR, seed: int = DEFAULT_SEED) -> list[Path]:
    """Write every instance of every family under ``out/<family>/`` (domains copied if elsewhere)."""
    written = []
    for fam in FAMILIES:
        folder = out / fam.name
        folder.mkdir(parents=True, exist_ok=True)
        if out != IPC_DIR:
            (folder / "domain.pddl").write_text((IPC_DIR / fam.name / "domain.pddl").read_text())
        for i in range(len(fam.sizes)):
            path = folder / problem_name(i)
            path.write_text(generate(fam, i, seed))
            written.append(path)
    return written


def instances(root: Path = IPC_DIR) -> list[tuple[Family, Path, Path]]:
    """``(family, domain path, problem path)`` of every committed instance, in suite order."""
    out = []
    for fam in FAMILIES:
        for i in range(len(fam.sizes)):
            out.append((fam, root / fam.name / "domain.pddl", root / fam.name / problem_name(i)))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=IPC_DIR)
    ap.add_argument("--seed", type=int, default=DEFAULT_SEED)
    ap.add_argument("--check", action="store_true", help="compare with the files on disk, write nothing")
    args = ap.parse_args(argv)
    if args.check:
        stale = [
            str(p)
            for fam, _, p in instances(args.out)
            if not p.is_file() or p.read_text() != generate(fam, int(p.stem[1:]) - 1, args.seed)
        ]
        print("\n".join(stale) if stale else f"{len(instances(args.out))} instances up to date")
        return 1 if stale else 0
    paths = write_all(args.out, args.seed)
    print(f"wrote {len(paths)} problems of {len(FAMILIES)} families to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
