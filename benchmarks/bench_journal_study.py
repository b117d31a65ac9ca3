"""The study's missions killed at random instants and resumed (issue 22, item 4).

Run: ``python benchmarks/bench_journal_study.py [--dialog N] [--approach N] [--seed S]``
(defaults 20, 10, 1). Each trial runs ``plansys run domains/social_nav.pddl
problems/{dialog,approach}.pddl --journal J --seed 3`` and SIGKILLs it at a seeded random
instant of the mission's clock (``tests/kill_at.py``: at the first step boundary at or past
that time, so a trial is the same on every run), kills every third trial's resume again
at a random instant of its own clock, then resumes to the end. Counted per mission:

* reached the goal (the last resume exits 0) and ``plansys journal check`` passes with
  "the mission ended: succeeded";
* dialog: the five requests heard once each, each with its own request object (req1 ..
  req5), and the person's final intimate radius equal to the un-killed run's (each
  request changed it once: no world effect applied twice, none lost);
* how many trials had a request come while a resumed action ran (the mission then goes
  on with a new execution, as ``plansys run`` does).

The un-killed run of each mission is the baseline, printed first. Target: every trial.
"""

from __future__ import annotations

import argparse
import os
import random
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.journal_support import plansys_command  # noqa: E402

SPAN = {"dialog": 91.3, "approach": 31.7}  # the un-killed missions' makespans (seed 3)


def load() -> str:
    return f"load {os.getloadavg()[0]:.2f}"


def _run_killed(args: list[str], at: float) -> int:
    cmd = [sys.executable, "-m", "tests.kill_at", f"{at:.3f}", *args]
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, timeout=300).returncode


def _outcome(j: Path) -> dict:
    """What the journal says of the finished mission."""
    from plansys.journal.history import data_of, load

    base = plansys_command()
    check = subprocess.run([*base, "journal", "check", str(j)], capture_output=True, text=True, timeout=120)
    shown = subprocess.run(
        [*base, "journal", "show", str(j)], capture_output=True, text=True, timeout=120
    ).stdout
    h = load(str(j))
    radius = [list(data_of(r)["people"].values())[0][4] for r in h.records if r.kind == "world"]
    overlap, running = 0, set()
    for r in h.records:
        if r.session < 2:
            continue
        if r.kind == "state" and r.info == "running":
            running.add((r.ex, r.action))
        elif r.kind == "state" and r.info in ("succeeded", "failed", "cancelled"):
            running.discard((r.ex, r.action))
        elif r.kind == "kb" and r.info == "world" and running:
            overlap += 1
    return {
        "checked": check.returncode == 0 and "the mission ended: succeeded" in check.stdout,
        "check": (check.stdout + check.stderr).strip()[-200:],
        "requests": re.findall(r"world update: \+\(pending_\w+ person1 (\w+)\)", shown),
        "radius": round(radius[-1], 6) if radius else None,
        "overlap": overlap,
        "sessions": h.session_count,
    }


def trial(problem: str, rng: random.Random, kill_resume: bool, folder: Path) -> dict:
    j = folder / f"{problem}.journal"
    run = ["run", str(ROOT / "domains/social_nav.pddl"), str(ROOT / f"problems/{problem}.pddl")]
    at = round(rng.uniform(0.0, SPAN[problem] - 0.5), 3)
    code = _run_killed([*run, "--journal", str(j), "--seed", "3"], at)
    kills = [at] if code == -signal.SIGKILL else []
    if kill_resume:
        again = round(rng.uniform(0.0, SPAN[problem] - at), 3)
        if _run_killed(["resume", str(j)], again) == -signal.SIGKILL:
            kills.append(again)
    last = subprocess.run([*plansys_command(), "resume", str(j)], capture_output=True, text=True, timeout=300)
    done = last.returncode == 0 or "already finished: succeeded" in last.stderr
    return {"kills": kills, "reached": done, "last": last.stderr.strip().splitlines()[-1:], **_outcome(j)}


def baseline(problem: str, folder: Path) -> dict:
    j = folder / f"{problem}-unkilled.journal"
    subprocess.run(
        [
            *plansys_command(),
            "run",
            str(ROOT / "domains/social_nav.pddl"),
            str(ROOT / f"problems/{problem}.pddl"),
            "--journal",
            str(j),
            "--seed",
            "3",
        ],
        capture_output=True,
        timeout=300,
    )
    return _outcome(j)


def sweep(problem: str, n: int, seed: int) -> bool:
    rng = random.Random(seed)
    with tempfile.TemporaryDirectory(prefix="plansys-study-kill-") as tmp:
        base = baseline(problem, Path(tmp))
        print(
            f"{problem}: un-killed: checked {base['checked']}, requests {base['requests']}, "
            f"final radius {base['radius']} ({load()})"
        )
        good = 0
        overlaps = 0
        t0 = time.monotonic()
        for i in range(n):
            folder = Path(tmp) / f"t{i}"
            folder.mkdir()
            got = trial(problem, rng, kill_resume=i % 3 == 2, folder=folder)
            same = got["requests"] == base["requests"] and got["radius"] == base["radius"]
            ok = got["reached"] and got["checked"] and bool(got["kills"]) and same
            good += ok
            overlaps += got["overlap"] > 0
            print(
                f"  trial {i:2d}: killed at {got['kills']} -> {'ok' if ok else 'FAILED'}"
                f" (sessions {got['sessions']}, requests {len(got['requests'])}, radius {got['radius']},"
                f" request during a resumed action: {got['overlap']})"
                + ("" if ok else f"\n      {got['last']} {got['check']}"),
                flush=True,
            )
        print(
            f"{problem}: {good}/{n} killed missions reached the goal with journal check passing and "
            f"the un-killed run's requests and radius; {overlaps} had a request during a resumed "
            f"action; {time.monotonic() - t0:.0f} s ({load()})"
        )
        return good == n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dialog", type=int, default=20)
    ap.add_argument("--approach", type=int, default=10)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    ok = sweep("dialog", a.dialog, a.seed) & sweep("approach", a.approach, a.seed)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
