"""Monitor overhead: a 1,000-action dry run with and without the live monitor open.

The real configuration: the monitor's UI process (``plansys.monitor.viewer``, textual) runs
and draws into a tmux pane's pseudo-terminal (160x50 cells, a private tmux server), fed by
this process's :class:`~plansys.monitor.feed.MonitorFeed` exactly as ``plansys run
--monitor`` does: the view is on screen (it said ``ready``) before the run starts, the run
goes on this (the main) thread, the sender thread batches at 20 Hz. Without the monitor the
same run goes on the same thread with no subscriber.

Pairs are interleaved and their order alternates (the load drifts); medians and ratios
are printed with the load. Figures: wall time of ``Executor.run``; CPU of this whole
process (executor thread + the monitor's sender and control threads) during the run; the
UI process's CPU during the run (psutil); how long after the run's end the view showed
it. Target: wall ratio <= 1.10.

Run: ``python benchmarks/bench_monitor.py [--quick] [--pairs N]`` (needs tmux).
"""

from __future__ import annotations

import gc
import os
import shutil
import statistics
import subprocess
import sys
import time
import uuid
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_executor import shuttle_plan, simple_world  # noqa: E402  (the executor benchmark's world)

N = 1_000
SIZE = (160, 50)


def make():
    from plansys.executor import Executor, SimClock, dry_run_registry

    de, pe = simple_world()
    plan = shuttle_plan(N)
    return Executor(de, pe, plan, dry_run_registry(), SimClock()), pe, plan


def timed(ex) -> tuple[float, float, float]:
    gc.collect()
    c0, p0, t0 = time.thread_time(), time.process_time(), time.perf_counter()
    result = ex.run()
    t = time.perf_counter() - t0
    p, c = time.process_time() - p0, time.thread_time() - c0
    assert result.succeeded
    return t, p, c


class Pane:
    """A private tmux server with one pane of SIZE cells; the UI draws on its terminal."""

    def __init__(self) -> None:
        self.tmux = ["tmux", "-L", f"plansys-bench-{uuid.uuid4().hex[:8]}"]
        w, h = SIZE
        subprocess.run(
            [*self.tmux, "new-session", "-d", "-x", str(w), "-y", str(h), "sleep 3600"], check=True
        )
        out = subprocess.run([*self.tmux, "display", "-p", "#{pane_tty}"], capture_output=True, text=True)
        self.tty = out.stdout.strip()
        self.env = dict(os.environ, TERM="tmux-256color", COLORTERM="truecolor")

    def capture(self) -> str:
        return subprocess.run([*self.tmux, "capture-pane", "-p"], capture_output=True, text=True).stdout

    def close(self) -> None:
        subprocess.run([*self.tmux, "kill-server"], capture_output=True)


def without_monitor() -> dict:
    ex, _, _ = make()
    t, p, c = timed(ex)
    return {"wall": t, "proc": p, "thread": c}


def with_monitor(pane: Pane, check: bool = False) -> dict:
    import psutil

    from plansys.monitor.feed import MonitorFeed
    from plansys.monitor.launch import MonitorProcess

    ex, pe, plan = make()
    s0 = time.perf_counter()
    ui = MonitorProcess(pane.tty, pane.env)
    feed = MonitorFeed(ui.write, ex, pe, plan, hold=False)
    ui.listen(feed)
    try:
        feed.hello()
        assert ui.wait_ready(feed), "the monitor's UI process did not start"
        startup = time.perf_counter() - s0
        feed.start()
        uip = psutil.Process(ui.pid)
        u0 = sum(uip.cpu_times()[:2])
        t0 = time.perf_counter()
        t, p, c = timed(ex)
        u = sum(uip.cpu_times()[:2]) - u0
        feed.finish()
        assert feed.shown.wait(10.0), "the view never showed the end"
        shown = time.perf_counter() - t0 - t
        screen = pane.capture() if check else ""
        assert ui.wait_exit(5.0), "the UI process did not exit after the end"
    finally:
        feed.close()
        ui.stop()
    if check:
        for title in ("Action execution", "Plan monitor", "Performers", "Knowledge", "Events"):
            assert title in screen, f"{title!r} is not on the pane:\n{screen}"
        assert "finished: succeeded" in screen and f"succeeded {N}" in screen, screen
    return {
        "wall": t,
        "proc": p,
        "thread": c,
        "ui": u,
        "shown": shown,
        "startup": startup,
        "batches": feed.batches,
    }


def main() -> None:
    if shutil.which("tmux") is None:
        sys.exit("bench_monitor needs tmux (the UI draws into a tmux pane)")
    pairs = 3 if "--quick" in sys.argv else 9
    if "--pairs" in sys.argv:
        pairs = int(sys.argv[sys.argv.index("--pairs") + 1])
    load = os.getloadavg()
    print(f"load: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} (1/5/15 min), {os.cpu_count()} cores")
    pane = Pane()
    try:
        with_monitor(pane, check=True)  # warm-up; checks the panels really are on the pane
        without_monitor()
        plain, mon = [], []
        for i in range(pairs):
            if i % 2:
                mon.append(with_monitor(pane))
                plain.append(without_monitor())
            else:
                plain.append(without_monitor())
                mon.append(with_monitor(pane))
    finally:
        pane.close()
    med = statistics.median

    def m(rows, k):
        return med(r[k] for r in rows)

    print(f"{N}-action dry run (SimClock), median of {pairs} interleaved pairs; UI process drawing")
    print(f"into a {SIZE[0]}x{SIZE[1]} tmux pane:")
    a, b = m(plain, "wall"), m(mon, "wall")
    print(f"   wall, without monitor            {a * 1000:8.1f} ms")
    print(f"   wall, monitor open               {b * 1000:8.1f} ms   ratio {b / a:.3f} (target <= 1.10)")
    ratios = sorted(y["wall"] / x["wall"] for x, y in zip(plain, mon))
    print(f"   per-pair wall ratios             {' '.join(f'{r:.2f}' for r in ratios)}")
    pa, pb = m(plain, "proc"), m(mon, "proc")
    print(f"   executor process CPU, without    {pa * 1000:8.1f} ms")
    print(f"   executor process CPU, monitor    {pb * 1000:8.1f} ms   ratio {pb / pa:.3f}")
    ca, cb = m(plain, "thread"), m(mon, "thread")
    print(f"   executor thread CPU, without     {ca * 1000:8.1f} ms")
    print(f"   executor thread CPU, monitor     {cb * 1000:8.1f} ms   ratio {cb / ca:.3f}")
    print(f"   UI process CPU during the run    {m(mon, 'ui') * 1000:8.1f} ms")
    print(f"   view shows the end, after run    {m(mon, 'shown') * 1000:8.1f} ms")
    print(f"   UI process start to on screen    {m(mon, 'startup') * 1000:8.1f} ms (before the run)")
    print(f"   batches sent per run             {m(mon, 'batches'):8.0f}")
    print("   (with 2 shared cores, the UI process and tmux compete with the run for a core: the")
    print("    process-CPU lines show the executor side's own cost)")
    print(f"load: {os.getloadavg()[0]:.2f} (1 min) at the end")


if __name__ == "__main__":
    main()
