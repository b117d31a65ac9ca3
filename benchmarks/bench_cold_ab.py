"""Cold ``plansys plan --json`` on every problem set on disk, this tree against a git revision.

Why: a change to the default policy (issue 26: ``auto`` waits for the canonical text's first
plan within the time limit) has a cost in cold command time that only an A/B run on one
machine under one load shows. The base revision's ``plansys`` package is extracted with
``git archive`` to a temporary folder and put first on ``PYTHONPATH``; both sides run the same
interpreter from a neutral folder, interleaved (ABBA), and the medians are printed side by
side with the makespans and the load.

Usage: ``python benchmarks/bench_cold_ab.py [--base REV] [--rounds 3] [--timeout 10] [--match RE]``.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from bench_planner import problem_files  # noqa: E402


def run(
    pythonpath: str | None, domain: Path, problem: Path, timeout: float, cwd: str
) -> tuple[float, str, float | None]:
    """(wall s, status, makespan) of one cold ``plansys plan``."""
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    if pythonpath:
        env["PYTHONPATH"] = pythonpath
    cmd = [sys.executable, "-m", "plansys.cli.main", "plan", str(domain), str(problem), "--json"]
    t = time.perf_counter()
    got = subprocess.run([*cmd, "--timeout", str(timeout)], capture_output=True, text=True, cwd=cwd, env=env)
    wall = time.perf_counter() - t
    try:
        doc = json.loads(got.stdout)
        return wall, str(doc.get("status")), doc.get("makespan")
    except json.JSONDecodeError:
        return wall, f"exit {got.returncode}", None


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--base", default="main", help="git revision to compare with (default main)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--timeout", type=float, default=10.0)
    ap.add_argument("--match", default="", help="only problems whose name matches this regex")
    args = ap.parse_args()
    tmp = tempfile.TemporaryDirectory(prefix="plansys-cold-ab-")
    base = Path(tmp.name) / "base"
    base.mkdir()
    archive = subprocess.run(
        ["git", "-C", str(HERE.parent), "archive", args.base, "plansys"], capture_output=True, check=True
    )
    subprocess.run(["tar", "-x", "-C", str(base)], input=archive.stdout, check=True)
    cases = [c for c in problem_files([]) if re.search(args.match, c[0])]
    print(
        f"# cold plansys plan --timeout {args.timeout:g}: this tree vs {args.base}, {args.rounds} rounds ABBA; "
        f"load {' '.join(f'{x:.2f}' for x in os.getloadavg())}"
    )
    sums = {"base": 0.0, "new": 0.0}
    ratios = []
    for name, domain, problem in cases:
        got: dict[str, list] = {"base": [], "new": []}
        for i in range(args.rounds):
            for side in ("base", "new") if i % 2 == 0 else ("new", "base"):
                got[side].append(
                    run(str(base) if side == "base" else None, domain, problem, args.timeout, tmp.name)
                )
        med = {s: statistics.median(x[0] for x in got[s]) for s in got}
        spans = {s: sorted({x[2] for x in got[s]}, key=str) for s in got}
        sums["base"] += med["base"]
        sums["new"] += med["new"]
        ratios.append(med["new"] / med["base"])
        print(
            f"  {name:40s} base {med['base'] * 1000:7.0f} ms  new {med['new'] * 1000:7.0f} ms  x{ratios[-1]:5.2f}  "
            f"{got['new'][0][1]:10s} makespans {spans['base']} / {spans['new']}"
            f"{'' if spans['base'] == spans['new'] else '  (differ)'}  load {os.getloadavg()[0]:.2f}",
            flush=True,
        )
    print(
        f"sum of medians: base {sums['base']:.2f} s, new {sums['new']:.2f} s ({sums['new'] / sums['base'] - 1:+.1%}); "
        f"median ratio {statistics.median(ratios):.3f}; load {' '.join(f'{x:.2f}' for x in os.getloadavg())}"
    )
    tmp.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
