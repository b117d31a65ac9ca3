"""The canonical text's search after the files' first plan, on problems above the concurrent
partner's size (``strategies.kairos.ORDER_PARTNER_MAX_SIZE``), against the files alone and
against both searches at once: time to the answer, makespan, peak RSS, with the load.

Why: issue 26 asks for a first plan at least as good as the better of the files' and the
canonical text's at every size, and for plansys to add at most 20 % to the engine's peak
memory; two groundings at once nearly double it, one after the other costs time instead.

Each run is a child process (its own peak RSS, sampled every 20 ms); rounds interleave the
modes. ``files`` / ``after``: ``Planner("auto")`` with Kairos first on the whole problem
(``portfolio.GROUNDING_LIMIT`` raised: no decomposition first), the canonical search off /
on. ``both``: two Kairos searches at once, the files' and the canonical text's, each to its
first plan (what the concurrent partner would cost at that size).

Usage::

    python benchmarks/bench_canonical_after.py                 # patrol 1,000 and road trip 441, 2 rounds
    python benchmarks/bench_canonical_after.py --rounds 3 --limit 30 --both
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))


def _child(mode: str, domain: str, problem: str, limit: float) -> None:
    import psutil

    proc, peak = psutil.Process(), [0]

    def sample() -> None:
        while True:
            peak[0] = max(peak[0], proc.memory_info().rss)
            time.sleep(0.02)

    threading.Thread(target=sample, daemon=True).start()
    from plansys.pddl.reader import read_domain, read_problem

    d = read_domain(domain)
    p = read_problem(problem, d)
    t = time.perf_counter()
    if mode == "both":
        from plansys.planner.kairos_engine import KairosSearch, kairos_problem, source_texts

        searches = [
            KairosSearch(kairos_problem(d, p, texts), timeout=limit, memory_limit_mb=8192)
            for texts in (source_texts(d, p), None)
        ]
        plans = [s.first(limit + 0.5) for s in searches]
        makespans = [None if k is None else round(k.makespan(), 3) for k in plans]
        out = {"status": "solved" if all(plans) else "no plan", "makespan": makespans}
    else:
        import plansys.planner.portfolio as portfolio
        from plansys.planner import Planner
        from plansys.planner.strategies import kairos as kairos_strategy

        portfolio.GROUNDING_LIMIT = float("inf")  # Kairos first on the whole problem
        if mode == "files":
            kairos_strategy.KairosStrategy._canonical_search = lambda self, task, kp: None
        planner = Planner(planner="auto", timeout=limit)
        res = planner.solve(d, p, timeout=limit)
        stats = res.attempts[0].stats if res.attempts else {}
        out = {"status": res.status, "makespan": res.makespan, "canonical": stats.get("canonical_order")}
    out.update(wall_s=time.perf_counter() - t, peak_mb=peak[0] / 2**20, load=os.getloadavg()[0])
    print("RESULT " + json.dumps(out), flush=True)
    os._exit(0)  # (Kairos's abandoned searches end with the process)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "--child":
        _child(argv[1], argv[2], argv[3], float(argv[4]))
        return 0
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--limit", type=float, default=30.0)
    ap.add_argument("--both", action="store_true", help="also two searches at once")
    args = ap.parse_args(argv)
    from gen_scaled import write_scale_suite

    tmp = tempfile.TemporaryDirectory(prefix="plansys-canon-")
    chosen = [
        p
        for p in write_scale_suite(Path(tmp.name), families=("patrol", "road_trip"))
        if (p.family, p.size) in {("patrol", 1000), ("road_trip", 448)}
    ]
    modes = ["files", "after"] + (["both"] if args.both else [])
    print(f"# canonical text after the files' first plan; limit {args.limit:g} s, {args.rounds} rounds")
    for p in chosen:
        for r in range(args.rounds):
            for mode in modes if r % 2 == 0 else modes[::-1]:
                cmd = [
                    sys.executable,
                    __file__,
                    "--child",
                    mode,
                    str(p.domain),
                    str(p.problem),
                    str(args.limit),
                ]
                run = subprocess.run(cmd, capture_output=True, text=True, timeout=args.limit * 3 + 30)
                got = [ln for ln in run.stdout.splitlines() if ln.startswith("RESULT ")]
                res = json.loads(got[0][7:]) if got else {"status": "error", "stderr": run.stderr[-200:]}
                print(f"{p.problem.name} round {r + 1} {mode}: {json.dumps(res)}", flush=True)
    tmp.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
