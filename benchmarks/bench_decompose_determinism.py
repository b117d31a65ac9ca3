"""Does the decomposition's plan depend on the machine's load? Runs ``plansys plan --timeout T
--json --explain`` several times on the scale suite's problems the decomposition solves
(road trip over 441 waypoints and 1,000 objects, patrol 1,000, a factory of 40 robots and 400
cars) and prints, per run, the plan's hash, makespan, actions, wall time and the load; then,
per problem, how many different plans the runs gave. One plan per problem is the target.

    python benchmarks/bench_decompose_determinism.py [--runs 4] [--timeout 60]
        [--base DIR]   # a checkout of the baseline (e.g. `git archive main`): rounds alternate
        [--only road_trip/441]

With ``--base``, each round runs the baseline (``PYTHONPATH=DIR``) and this tree one after the
other, so both see the same load.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from gen_scaled import SCALE_CASES, scale_domain, scale_problem_text  # noqa: E402

CASES = (("road_trip", "441 waypoints"), ("road_trip", "1000 objects"), ("patrol", "1000 objects"))
FACTORY = ("factory", "40 robots 400 cars")


def _files(out: Path, only: str | None) -> list[tuple[str, Path, Path]]:
    made = []
    for case in SCALE_CASES:
        if (case.family, case.label) not in (*CASES, FACTORY):
            continue
        name = f"{case.family}/{case.label.split()[0]}"
        if only and only != name:
            continue
        folder = out / case.family
        folder.mkdir(parents=True, exist_ok=True)
        domain = folder / "domain.pddl"
        domain.write_text(scale_domain(case.family))
        problem = folder / f"{case.label.replace(' ', '_')}.pddl"
        problem.write_text(scale_problem_text(case))
        made.append((name, domain, problem))
    return made


def _run(tree: Path | None, domain: Path, problem: Path, timeout: float) -> dict:
    env = dict(os.environ)
    if tree is not None:
        env["PYTHONPATH"] = str(tree)
    code = "import sys; from plansys.cli.main import main; sys.exit(main())"
    load = os.getloadavg()[0]
    t = time.monotonic()
    got = subprocess.run(
        [
            sys.executable,
            "-c",
            code,
            "plan",
            "--timeout",
            str(timeout),
            "--json",
            "--explain",
            str(domain),
            str(problem),
        ],
        capture_output=True,
        text=True,
        env=env,
        cwd=tempfile.gettempdir(),
    )
    wall = time.monotonic() - t
    try:
        doc = json.loads(got.stdout)
    except json.JSONDecodeError:
        return {"wall": wall, "load": load, "status": f"no JSON (exit {got.returncode})", "hash": "-"}
    plan = doc.get("actions") or []
    text = json.dumps(plan, sort_keys=True)
    makespan = max((a["start"] + a["duration"] for a in plan), default=0.0)
    cut = [line for line in doc.get("explain", []) if "this plan depends on" in line]
    return {
        "wall": wall,
        "load": load,
        "status": doc.get("status"),
        "hash": hashlib.sha1(text.encode()).hexdigest()[:10],
        "makespan": makespan,
        "actions": len(plan),
        "cut": bool(cut),
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=4)
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--base", type=Path, default=None)
    ap.add_argument("--only", default=None)
    args = ap.parse_args()
    out = Path(tempfile.mkdtemp(prefix="bench_det_"))
    trees = [("base", args.base), ("this", None)] if args.base else [("this", None)]
    seen: dict[tuple[str, str], list[dict]] = {}
    for name, domain, problem in _files(out, args.only):
        for r in range(args.runs):
            for label, tree in trees:
                got = _run(tree, domain, problem, args.timeout)
                seen.setdefault((name, label), []).append(got)
                ms = f"{got['makespan']:.3f}" if "makespan" in got else "-"
                print(
                    f"{name:18} {label:4} run {r + 1}: {got['status']:8} plan {got['hash']} makespan {ms:>9} "
                    f"actions {got.get('actions', '-'):>5} {got['wall']:6.2f} s load {got['load']:.2f}"
                    f"{' (a pass cut by the time limit)' if got.get('cut') else ''}",
                    flush=True,
                )
    print()
    for (name, label), runs in seen.items():
        walls = sorted(r["wall"] for r in runs)
        plans = {r["hash"] for r in runs}
        print(
            f"{name:18} {label:4}: {len(plans)} plan(s) in {len(runs)} runs, median {walls[len(walls) // 2]:.2f} s "
            f"(spread {walls[0]:.2f}-{walls[-1]:.2f}), load {min(r['load'] for r in runs):.1f}-{max(r['load'] for r in runs):.1f}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
