"""How long the workers of a reduced ``plansys experiment all`` sit without a trial, this tree
against a git revision (A/B, rounds ABBA).

Why: on 2 cores the full run's wall is its trials' time over the workers plus the time a
worker waits: for the last trials of a part, for the parent summarising, plotting and
writing a part, for the serial machine measurements. Per side and round: the wall, the sum
of the run trials' wall and CPU, the worker time without a trial (jobs × wall − Σ trial
wall; under load a trial's wall includes the time it was descheduled, so this is time
with no trial given to a worker, whatever the load), the same without the serial
resources and Table 3 parts, and the load. Then whether every part's summary.json is
byte-identical on both sides (table1_measured charges measured time and is listed apart).

Usage: ``python benchmarks/bench_experiment_idle.py [--base REV] [--rounds 2] [--trials 8]
[--knobs loc_noise,dispatch_delay] [--seeds 1] [--jobs 2]``.
"""

from __future__ import annotations

import argparse
import csv
import gzip
import io
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from bench_trial_cpu import extract  # noqa: E402  (the base tree laid out as the installed package)

RUN = "import sys; from plansys.cli.main import main; sys.exit(main(['experiment', 'all', *sys.argv[1:]]))"
SERIAL = ("resources", "table3")  # machine measurements, run by the parent alone on both sides


def _load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def run_side(pythonpath: str | None, out: Path, args: argparse.Namespace) -> dict:
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    if pythonpath:
        env["PYTHONPATH"] = pythonpath
    argv = ["--trials", str(args.trials), "--knobs", args.knobs, "--seeds", str(args.seeds)]
    argv += ["--jobs", str(args.jobs), "--no-plots", "--quiet", "--out", str(out)]
    subprocess.run(
        [sys.executable, "-c", RUN, *argv], env=env, cwd=out.parent, check=True, capture_output=True
    )
    return measure(out)


def measure(out: Path) -> dict:
    machine = json.loads((out / "machine.json").read_text())
    wall_sum = cpu_sum = 0.0
    for f in [*out.rglob("trials.csv"), *out.rglob("trials.csv.gz")]:
        if "resources" in f.parts:
            continue
        fh = io.TextIOWrapper(gzip.open(f), "utf-8") if f.suffix == ".gz" else f.open()
        for r in csv.DictReader(fh):
            if r.get("reused") != "True":
                wall_sum += float(r["wall_s"])
                cpu_sum += float(r["cpu_s"])
    jobs, wall = machine["jobs"], machine["wall_s"]
    serial = sum(machine["wall_s_per_part"].get(p, 0.0) for p in SERIAL)
    return {
        "wall": wall,
        "trial_wall": wall_sum,
        "trial_cpu": cpu_sum,
        "idle": jobs * wall - wall_sum,
        "idle_trials": jobs * (wall - serial) - wall_sum,
        "capacity": jobs * wall,
        "capacity_trials": jobs * (wall - serial),
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--base", default="main")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--trials", type=int, default=8)
    ap.add_argument("--knobs", default="loc_noise,dispatch_delay")
    ap.add_argument("--seeds", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="plansys-idle-") as tmp:
        base = str(extract(args.base, Path(tmp) / "a"))
        print(
            f"# experiment all --trials {args.trials} --knobs {args.knobs} --seeds {args.seeds} --jobs {args.jobs}: "
            f"this tree vs {args.base}, {args.rounds} rounds ABBA; load {_load()}",
            flush=True,
        )
        got: dict[str, list[dict]] = {"base": [], "new": []}
        outs: dict[str, Path] = {}
        for i in range(args.rounds):
            for side in ("base", "new") if i % 2 == 0 else ("new", "base"):
                out = Path(tmp) / f"{side}{i}" / "all"
                out.parent.mkdir()
                m = run_side(base if side == "base" else None, out, args)
                got[side].append(m)
                outs.setdefault(side, out)
                print(
                    f"  round {i + 1} {side:4s} wall {m['wall']:6.1f} s  trials: wall {m['trial_wall']:6.1f} s, "
                    f"CPU {m['trial_cpu']:6.1f} s  worker time without a trial {m['idle']:6.1f} s "
                    f"({m['idle'] / m['capacity']:.1%}), without resources/Table 3 {m['idle_trials']:6.1f} s "
                    f"({m['idle_trials'] / m['capacity_trials']:.1%})  load {_load()}",
                    flush=True,
                )
        for key, label in (
            ("wall", "wall s"),
            ("idle", "idle s"),
            ("idle_trials", "idle s w/o resources, Table 3"),
        ):
            b = statistics.median(m[key] for m in got["base"])
            n = statistics.median(m[key] for m in got["new"])
            print(f"median {label:32s} base {b:7.1f}  new {n:7.1f}")
        same, measured = [], []
        for f in sorted(outs["base"].rglob("summary.json")):
            rel = f.relative_to(outs["base"])
            equal = f.read_bytes() == (outs["new"] / rel).read_bytes()
            (measured if "table1_measured" in rel.parts or rel.parts == ("summary.json",) else same).append(
                (str(rel), equal)
            )
        ok = all(e for _, e in same)
        print(
            f"parts' summary.json byte-identical: {'yes' if ok else 'NO'} ({len(same)} files); load {_load()}"
        )
        for rel, e in measured:
            print(f"  {rel}: {'identical' if e else 'differs'} (charges measured time)")
        return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
