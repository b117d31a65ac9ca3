"""``python -m tests.kill_at T plansys-args...``: run ``plansys`` and SIGKILL it at clock time T.

Why: a kill on a wall-clock timer lands at a different instant of a simulated-time mission
on every run (its clock runs many times faster than the wall), so a failure that depends
on the instant is found once in a while and never again. This kills the process at the
first step boundary (a clock checkpoint, where the journal commits) whose clock time is
at or past ``T``, after committing the journal there: exactly what a SIGKILL at that
instant leaves, on every run. ``T`` is the time of this process's clock (a resumed
mission's clock starts at 0 again).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path


def study_mission_killed_at(at: float, problem: str, journal: Path, seed: str = "3") -> None:
    """``plansys run domains/social_nav.pddl problems/PROBLEM.pddl --journal J --seed S``,
    SIGKILLed at clock time ``at`` (asserts it was); for the tests of resumed missions."""
    root = Path(__file__).resolve().parents[1]
    run = ["run", str(root / "domains/social_nav.pddl"), str(root / f"problems/{problem}.pddl")]
    killed = subprocess.run(
        [sys.executable, "-m", "tests.kill_at", str(at), *run, "--journal", str(journal), "--seed", seed],
        cwd=root,
        capture_output=True,
        timeout=120,
    )
    assert killed.returncode == -signal.SIGKILL, killed.stderr


def main(argv: list[str]) -> int:
    at = float(argv[0])
    from plansys.journal.recorder import MissionJournal

    attach = MissionJournal.attach

    def attach_and_arm(self: MissionJournal, pe: object, clock: object) -> None:
        attach(self, pe, clock)

        def kill_when_due() -> None:
            if clock.now() >= at:  # type: ignore[attr-defined]
                self.commit()
                os.kill(os.getpid(), signal.SIGKILL)

        clock.add_checkpoint(kill_when_due)  # type: ignore[attr-defined]

    MissionJournal.attach = attach_and_arm  # type: ignore[method-assign]
    from plansys.cli.main import main as plansys

    return plansys(argv[1:])


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
