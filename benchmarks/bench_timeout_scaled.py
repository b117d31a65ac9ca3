"""Timeout and memory at every size: ``plansys plan --timeout T`` and ``Planner.solve(timeout=T)``
on the scaled PlanSys2-style set (``gen_scaled.py``: factory, simple, road_trip, patrol,
cooking; ~10 to ~20,000 objects).

Why: issue 9's target is that the whole call returns within T + 0.5 s at every size, that
no process survives it, and that memory grows in proportion. Each row is one cold child
process, watched from here every 10 ms with psutil: the elapsed time from spawn to exit
(CLI: interpreter start, imports, reading, grounding, planning, printing and exit; library:
the ``solve`` call alone, timed inside the child, after the files were read), the peak RSS
of the child's whole process tree (UP workers and Kairos threads included), and survivors:
every descendant seen during the run that is still alive 0.3 s after the child exited
(orphans re-parented to init are caught too: their pids were recorded while they ran).

"Phase" is where the run ended: ``solved`` / ``unsolvable`` / ..., or for a timeout the
function the command's main thread was in when the watchdog fired (``plan_cmd`` reports it),
or the engine the library's result names.

Usage: ``python benchmarks/bench_timeout_scaled.py [--timeout 5] [--sizes 10,...]
[--families f,..] [--modes cli,library] [--out DIR]``. Bounded: at most
len(sizes) x len(families) x len(modes) runs of about T + 1 s each.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import psutil

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

from gen_scaled import DEFAULT_SIZES, FAMILIES, write_suite  # noqa: E402

PLANSYS = str(Path(sys.executable).with_name("plansys"))

LIBRARY_CHILD = r"""
import json, sys, time
from plansys.pddl import read_domain, read_problem
from plansys.planner import Planner
dom, prob, limit = sys.argv[1], sys.argv[2], float(sys.argv[3])
t = time.monotonic()
d = read_domain(dom); p = read_problem(prob, d)
read_s = time.monotonic() - t
with Planner(timeout=limit) as planner:
    t = time.monotonic()
    r = planner.solve(d, p, timeout=limit)
    call_s = time.monotonic() - t
print(json.dumps({"status": r.status, "engine": r.engine, "message": r.message[:160],
                  "read_s": read_s, "call_s": call_s}), flush=True)
"""


def _tree(proc: psutil.Process) -> list[psutil.Process]:
    try:
        return [proc, *proc.children(recursive=True)]
    except psutil.Error:
        return [proc]


def watch(cmd: list[str]) -> dict:
    """Run ``cmd``; wall time, peak tree RSS (MB), descendants still alive after its exit, output."""
    out_f, err_f = tempfile.TemporaryFile(), tempfile.TemporaryFile()
    t0 = time.monotonic()
    proc = psutil.Popen(cmd, stdout=out_f, stderr=err_f)
    seen: dict[int, psutil.Process] = {}
    peak = 0
    while proc.poll() is None:
        rss = 0
        for p in _tree(proc):
            try:
                rss += p.memory_info().rss
                if p.pid != proc.pid:
                    seen.setdefault(p.pid, p)
            except psutil.Error:
                pass
        peak = max(peak, rss)
        time.sleep(0.01)
    wall = time.monotonic() - t0
    time.sleep(0.3)
    left = []
    for pid, p in seen.items():
        try:
            if p.is_running() and p.status() != psutil.STATUS_ZOMBIE:
                left.append(pid)
        except psutil.Error:
            pass
    for pid in left:  # never leave them behind the benchmark either
        try:
            psutil.Process(pid).kill()
        except psutil.Error:
            pass
    out_f.seek(0)
    err_f.seek(0)
    return {
        "wall": wall,
        "code": proc.returncode,
        "peak_mb": peak / 2**20,
        "left": left,
        "out": out_f.read().decode(errors="replace"),
        "err": err_f.read().decode(errors="replace"),
    }


def _phase_cli(run: dict) -> tuple[str, str]:
    text = run["out"].strip()
    try:  # the result's JSON (indented), or the watchdog's one line
        res = json.loads(text) if text.startswith("{") and text.endswith("}") else {}
    except json.JSONDecodeError:
        res = {}
    try:
        res = res or json.loads(text.splitlines()[-1])
    except (json.JSONDecodeError, IndexError):
        last = run["err"].strip().splitlines()[-1] if run["err"].strip() else ""
        return f"exit {run['code']}", last[-40:]
    status, msg = res.get("status", "?"), res.get("message", "")
    if "stopped in " in msg:
        return status, msg.split("stopped in ", 1)[1][:40]
    return status, (res.get("engine") or "")[:40]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--timeout", type=float, default=5.0)
    ap.add_argument("--sizes", default=",".join(map(str, DEFAULT_SIZES)))
    ap.add_argument("--families", default=",".join(FAMILIES))
    ap.add_argument("--modes", default="cli,library")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument(
        "--out", type=Path, default=None, help="folder for the generated problems (default: temp)"
    )
    args = ap.parse_args(argv)
    sizes = tuple(int(x) for x in args.sizes.split(","))
    out = args.out or Path(tempfile.mkdtemp(prefix="plansys-scaled-"))
    problems = write_suite(out, sizes, tuple(args.families.split(",")), (args.seed,))
    limit = args.timeout
    modes = args.modes.split(",")
    print(
        f"timeout {limit:g} s, {len(problems)} problems x {modes}, load average "
        + " ".join(f"{x:.2f}" for x in os.getloadavg())
    )
    print(
        f"{'family':10s} {'size':>6s} {'MB':>5s} {'mode':8s} {'status':>10s} {'phase':40s} "
        f"{'elapsed-T':>9s} {'peak RSS MB':>11s} {'left':>4s}"
    )
    worst: dict[str, float] = {}
    rows_over = 0
    for sp in problems:
        for mode in modes:
            if mode == "cli":
                run = watch(
                    [PLANSYS, "plan", str(sp.domain), str(sp.problem), "--timeout", str(limit), "--json"]
                )
                status, phase = _phase_cli(run)
                elapsed = run["wall"]
            else:
                run = watch(
                    [sys.executable, "-c", LIBRARY_CHILD, str(sp.domain), str(sp.problem), str(limit)]
                )
                try:
                    res = json.loads(run["out"].strip().splitlines()[-1])
                    status, phase, elapsed = (
                        res["status"],
                        f"{res['engine']}: {res['message']}",
                        res["call_s"],
                    )
                except (json.JSONDecodeError, IndexError, KeyError):
                    status, phase, elapsed = f"exit {run['code']}", run["err"].strip()[-40:], run["wall"]
            over = elapsed - limit
            worst[mode] = max(worst.get(mode, -1e9), over)
            rows_over += over > 0.5 or bool(run["left"])
            print(
                f"{sp.family:10s} {sp.size:6d} {sp.problem.stat().st_size / 1e6:5.2f} {mode:8s} {status:>10s} "
                f"{phase[:40]:40s} {over:+9.3f} {run['peak_mb']:11.0f} {len(run['left']):4d}",
                flush=True,
            )
    print(
        "worst elapsed-T: "
        + ", ".join(f"{m} {v:+.3f} s" for m, v in worst.items())
        + f"; rows over T+0.5 s or with survivors: {rows_over} (load average "
        + " ".join(f"{x:.2f}" for x in os.getloadavg())
        + ")"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
