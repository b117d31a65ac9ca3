"""CPU seconds of a fixed set of study trials, this tree against a git revision (A/B, one run).

Why: ``plansys experiment all`` is ~8,000 trials, so its time on 2 cores is its CPU time over
two; a change to the simulation's hot paths is judged by the CPU of the same trials on both
sides, under the same load, and must leave every trial's row unchanged. The base revision's
tree is extracted with ``git archive`` into a temporary folder, laid out as the installed
package (skills/ -> plansys.skills, ...: setup.py's mapping) and put first on ``PYTHONPATH``;
both sides run the same interpreter in fresh processes, each warmed up before its clock
starts. In each round the two sides run at the same time (one process each, so they share
whatever load the machine has: on a shared machine the CPU time of the same work moves by
±30 % between minutes, far more than the change measured); ``--sequential`` runs them one
after the other instead (ABBA). Printed per round: CPU s per trial of each configuration and
side, the total and the ratio, the load; then the medians and the median of the per-round
ratios, and whether the rows (every column but the machine's measurements and wall-clock
reaction times) hash equal on both sides. The trials go through ``run_tasks`` with one worker
(this process), as the experiments run them, so what it sets up around the trials (e.g. the
BLAS thread limit) is measured too; the CPU clock counts every thread of the process.

Usage: ``python benchmarks/bench_trial_cpu.py [--base REV] [--new REV] [--trials 10] [--rounds 5]
[--sequential]`` (``--new``: a revision in place of this working tree).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
CONFIGS = ("pddl+dwb", "bt+dwb", "pddl+teb", "bt+teb")
# setup.py's MAPPED: installed package -> folder of the tree
MAPPED = {"plansys": "plansys", "skills": "plansys/skills", "executors": "plansys/executors"}
MAPPED |= {"apps": "plansys/apps", "domains": "plansys/domains", "problems": "plansys/problems"}

CHILD = r"""
import hashlib, json, os, sys, time
import plansys
from plansys.apps.socialnav import scenarios
from plansys.apps.socialnav.experiments import make_tasks, run_tasks
scenarios.warm_up()
trials, configs = int(sys.argv[1]), sys.argv[2].split(",")
machine = ("cpu_s", "cpu_user_s", "cpu_system_s", "wall_s", "peak_rss_mb")
out = {"file": plansys.__file__, "cpu": {}, "rows": {}}
for cfg in configs:
    mission, controller = cfg.split("+")
    tasks = make_tasks("approach", [{"mission": mission, "controller": controller}], trials, 0)
    t0 = time.process_time()
    rows = run_tasks(tasks, 1, False)  # as the experiments run them (one worker: this process)
    out["cpu"][cfg] = time.process_time() - t0
    kept = [{k: v for k, v in r.items() if k not in machine and not k.startswith("reaction_")} for r in rows]
    text = json.dumps(kept, sort_keys=True, default=str)
    out["rows"][cfg] = hashlib.sha256(text.encode()).hexdigest()[:16]
print(json.dumps(out))
"""


def extract(rev: str, into: Path) -> Path:
    """The tree of ``rev`` laid out as the installed package, under ``into``."""
    into.mkdir()
    src = into / "src"
    src.mkdir()
    archive = subprocess.run(
        ["git", "-C", str(HERE.parent), "archive", rev, *MAPPED], capture_output=True, check=True
    )
    subprocess.run(["tar", "-x", "-C", str(src)], input=archive.stdout, check=True)
    root = into / "base"
    root.mkdir()
    for folder, target in MAPPED.items():
        (src / folder).rename(root / target)
    return root


def start_side(pythonpath: str | None, trials: int, cwd: str) -> subprocess.Popen:
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    if pythonpath:
        env["PYTHONPATH"] = pythonpath
    cmd = [sys.executable, "-c", CHILD, str(trials), ",".join(CONFIGS)]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True, cwd=cwd, env=env)


def finish_side(proc: subprocess.Popen) -> dict:
    out, _ = proc.communicate()
    if proc.returncode:
        raise SystemExit(f"a side failed with exit code {proc.returncode}")
    return json.loads(out.strip().splitlines()[-1])


def _load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--base", default="main", help="git revision to compare with (default main)")
    ap.add_argument("--new", default=None, help="git revision to measure (default: this working tree)")
    ap.add_argument("--trials", type=int, default=10, help="trials per configuration (default 10)")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--sequential", action="store_true", help="run the sides one after the other (ABBA)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="plansys-trial-cpu-") as tmp:
        base = extract(args.base, Path(tmp) / "a")
        paths = {"base": str(base), "new": str(extract(args.new, Path(tmp) / "b")) if args.new else None}
        how = "one after the other (ABBA)" if args.sequential else "side by side"
        print(
            f"# {args.trials} approach trials of each of {', '.join(CONFIGS)} (seed 0): CPU s, "
            f"{args.new or 'this tree'} vs {args.base}, {args.rounds} rounds, sides {how}; load {_load()}",
            flush=True,
        )
        runs: dict[str, list[dict]] = {"base": [], "new": []}
        ratios = []
        for i in range(args.rounds):
            order = ("base", "new") if i % 2 == 0 else ("new", "base")
            got: dict[str, dict] = {}
            if args.sequential:
                for side in order:
                    got[side] = finish_side(
                        start_side(str(base) if side == "base" else paths["new"], args.trials, tmp)
                    )
            else:
                procs = {
                    side: start_side(str(base) if side == "base" else paths["new"], args.trials, tmp)
                    for side in order
                }
                got = {side: finish_side(p) for side, p in procs.items()}
            for side in order:
                want = paths[side] or str(HERE.parent)
                if not got[side]["file"].startswith(want):
                    raise SystemExit(f"side {side} imported plansys from {got[side]['file']}")
                runs[side].append(got[side])
            totals = {side: sum(got[side]["cpu"].values()) for side in got}
            ratios.append(totals["new"] / totals["base"])
            for side in ("base", "new"):
                per = "  ".join(f"{c} {got[side]['cpu'][c] / args.trials:.3f}" for c in CONFIGS)
                print(f"  round {i + 1} {side:4s}  {per}  total {totals[side]:6.1f} s", flush=True)
            print(f"  round {i + 1} new / base {ratios[-1]:.3f}  load {_load()}", flush=True)
        print("medians (CPU s per trial; total CPU s):")
        for c in (*CONFIGS, "total"):
            vals = {
                s: statistics.median(
                    (sum(r["cpu"].values()) if c == "total" else r["cpu"][c] / args.trials) for r in runs[s]
                )
                for s in runs
            }
            print(
                f"  {c:9s} base {vals['base']:8.3f}  new {vals['new']:8.3f}  {vals['new'] / vals['base'] - 1:+.1%}"
            )
        print(
            f"per-round ratio new / base: median {statistics.median(ratios):.3f}, "
            f"range {min(ratios):.3f}-{max(ratios):.3f}"
        )
        same = all(r["rows"] == runs["base"][0]["rows"] for s in runs for r in runs[s])
        print(f"rows identical on both sides and in every round: {'yes' if same else 'NO'}; load {_load()}")
        return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
