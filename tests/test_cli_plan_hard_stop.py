"""``plansys plan --timeout T`` ends even when a native call holds the GIL past T.

The watchdog thread needs the GIL; a native call that keeps it (Kairos's parser, a wait
inside Kairos, a regular expression backtracking) would keep the command running. The hard
stop (faulthandler's C timer at T + 0.4 s, a helper process that reports and kills the
workers) ends it with the timeout exit code, a timeout result, and no process left.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import psutil

from tests.process_watch import descendants_until_exit

DATA = Path(__file__).parent / "data" / "planner"


def _alive(pid: int) -> bool:
    try:
        return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
    except psutil.Error:
        return False


STALLING_COMMAND = r"""
import re, subprocess, sys
sys.argv = ["plansys", "plan", *sys.argv[2:]]
pid_file = __import__("os").environ["PID_FILE"]
from plansys.planner import portfolio

def stall(self, *args, **kwargs):
    # a worker in its own session (as UP workers are), then a GIL-holding native call
    w = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"], start_new_session=True)
    open(pid_file, "w").write(str(w.pid))
    re.match(r"(a+)+$", "a" * 40 + "b")

portfolio.Planner.solve = stall
from plansys.cli.main import main
sys.exit(main(sys.argv[1:]))
"""


def test_a_native_call_holding_the_gil_past_the_limit_is_stopped(tmp_path):
    script = tmp_path / "stall.py"
    script.write_text(STALLING_COMMAND)
    pid_file = tmp_path / "worker.pid"
    dom, prob = str(DATA / "simple_domain.pddl"), str(DATA / "simple_problem.pddl")
    t = time.monotonic()
    proc = subprocess.run(
        [sys.executable, str(script), "x", dom, prob, "--timeout", "1", "--json"],
        capture_output=True,
        text=True,
        timeout=30,
        env={**__import__("os").environ, "PID_FILE": str(pid_file)},
    )
    took = time.monotonic() - t
    assert proc.returncode == 1
    result = json.loads(proc.stdout)
    assert result["status"] == "timeout" and "hard stop" in result["message"]
    assert "plansys: timeout:" in proc.stderr and "Traceback" not in proc.stderr
    assert took < 5.0  # 1 s + 0.4 s from the process's start (a loaded machine: interpreter start)
    worker = int(pid_file.read_text())
    time.sleep(0.2)
    assert not _alive(worker)


def test_a_command_that_ends_in_time_leaves_no_helper_behind():
    dom, prob = str(DATA / "simple_domain.pddl"), str(DATA / "simple_problem.pddl")
    plansys = str(Path(sys.executable).with_name("plansys"))
    proc = psutil.Popen(
        [plansys, "plan", dom, prob, "--timeout", "5"], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    seen = descendants_until_exit(proc, every=0.005)
    proc.communicate()
    assert proc.returncode == 0
    time.sleep(0.2)
    assert [p for p in seen if _alive(p)] == []
