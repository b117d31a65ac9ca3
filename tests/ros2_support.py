"""ROS 2 tests: a private network namespace per test, and rclpy where the extra is installed.

Every ROS 2 test runs its nodes inside a :class:`plansys.ros2.netns.PrivateNetwork` (DDS
multicast must never reach this machine's network). What a test cannot have here (root for
``unshare -n``, the ``ros2`` extra) *fails* it under CI (``CI`` set: ``.ci/run`` installs
both and runs as root) and skips it elsewhere, always with the reason.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
PROBE = Path(__file__).resolve().parent / "ros2_probe.py"


def unavailable(reason: str) -> None:
    """Fail under CI, skip elsewhere."""
    if os.environ.get("CI"):
        pytest.fail(f"required in CI: {reason}")
    pytest.skip(reason)


def require_ros2() -> None:
    """rclpy and the message packages import (the ``ros2`` extra)."""
    from plansys.ros2.runtime import Ros2Unavailable, require_rclpy

    try:
        require_rclpy()
    except Ros2Unavailable as exc:
        unavailable(str(exc))


def traffic_trial(mission: str, controller: str, **options) -> dict:
    """One resources-report traffic trial (``plansys.apps.socialnav.ros2_trial.traffic_trial``,
    its own private network namespace); ``unavailable`` when no namespace can be made."""
    require_ros2()
    from plansys.apps.socialnav.ros2_trial import traffic_trial as run_trial
    from plansys.ros2.netns import NetnsUnavailable

    try:
        return run_trial(mission, controller, **options)
    except NetnsUnavailable as exc:
        unavailable(str(exc))
        raise  # unavailable() always raises (skip or fail); this line is never reached


@contextmanager
def private_network() -> Iterator:
    """A started PrivateNetwork (closed, with everything started in it, at the end)."""
    from plansys.ros2.netns import NetnsUnavailable, PrivateNetwork

    net = PrivateNetwork()
    try:
        net.start()
    except NetnsUnavailable as exc:
        unavailable(str(exc))
    try:
        yield net
    finally:
        net.close()


def plansys_cmd(*args: str) -> list[str]:
    return [sys.executable, "-m", "plansys.cli.main", *args]


def start_sim(net, *args: str, rtf: float = 10.0) -> subprocess.Popen:
    """``plansys sim approach --ros2 --json ...`` in ``net`` (stdout: the summary at exit)."""
    return net.popen(
        plansys_cmd("sim", "approach", "--ros2", "--json", "--real-time-factor", str(rtf), *args),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=REPO,
    )


def stop(p: subprocess.Popen, timeout: float = 20.0) -> tuple[str, str]:
    """SIGINT ``p`` (if still running) and return its (stdout, stderr)."""
    import signal

    if p.poll() is None:
        p.send_signal(signal.SIGINT)
    return p.communicate(timeout=timeout)


def last_json(text: str) -> dict:
    lines = [ln for ln in text.splitlines() if ln.startswith("{")]
    assert lines, f"no JSON line in: {text[-2000:]!r}"
    return json.loads(lines[-1])


def run_probe(net, script: dict, timeout: float = 60.0) -> dict:
    """Run tests/ros2_probe.py in ``net`` with ``script`` (see there); returns its report."""
    r = net.run([sys.executable, str(PROBE), json.dumps(script)], timeout=timeout, cwd=REPO)
    assert r.returncode == 0, f"probe failed ({r.returncode}): {r.stderr[-3000:]}"
    return last_json(r.stdout)


def wait_ready(p: subprocess.Popen, timeout: float = 60.0) -> None:
    """Wait until ``p`` (a probe with ``ready_on``) printed READY on its stdout."""
    import selectors

    sel = selectors.DefaultSelector()
    sel.register(p.stdout, selectors.EVENT_READ)
    end = time.monotonic() + timeout
    try:
        while time.monotonic() < end:
            if sel.select(end - time.monotonic()) and p.stdout.readline().strip() == "READY":
                return
            if p.poll() is not None:
                break
    finally:
        sel.close()
    raise AssertionError(f"the probe was not ready within {timeout} s (exit {p.poll()})")


def wait_for(pred, timeout: float, what: str) -> None:
    end = time.monotonic() + timeout
    while not pred():
        if time.monotonic() > end:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.05)
