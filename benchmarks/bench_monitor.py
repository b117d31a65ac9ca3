"""Monitor overhead: a 1,000-action dry run with and without the live monitor open.

The monitor runs headless (textual's ``run_test``, 160x50 cells) on the main thread and is
mounted before the run starts; the run goes on its own thread, exactly as ``plansys run
--monitor`` does. Without the monitor the same run goes on a thread of its own, so both
sides pay the same thread hand-over. Pairs are interleaved (the load drifts); medians and
their ratio are printed, with the load. Target: ratio <= 1.10.

Run: ``python benchmarks/bench_monitor.py [--quick]``.
"""

from __future__ import annotations

import asyncio
import os
import statistics
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_executor import shuttle_plan, simple_world  # noqa: E402  (the executor benchmark's world)

N = 1_000


def make():
    from plansys.executor import Executor, SimClock, dry_run_registry

    de, pe = simple_world()
    plan = shuttle_plan(N)
    return Executor(de, pe, plan, dry_run_registry(), SimClock()), pe, plan


def timed_run(ex, box: dict) -> None:
    c0, t0 = time.thread_time(), time.perf_counter()
    box["result"] = ex.run()
    box["t"] = time.perf_counter() - t0
    box["cpu"] = time.thread_time() - c0


def without_monitor() -> tuple[float, float]:
    ex, _, _ = make()
    box: dict = {}
    th = threading.Thread(target=timed_run, args=(ex, box))
    th.start()
    th.join()
    assert box["result"].succeeded
    return box["t"], box["cpu"]


def with_monitor() -> tuple[float, float, float, int]:
    from plansys.monitor.app import MonitorApp, prepare
    from plansys.monitor.model import EventBuffer

    ex, pe, plan = make()
    events = EventBuffer()
    ex.subscribe(events.push)
    model, changes, unsubscribe = prepare(ex, events, pe, plan)
    box: dict = {}
    runner = threading.Thread(target=timed_run, args=(ex, box))
    app = MonitorApp(events, model, changes, executor=ex, runner=runner)

    ui: dict = {}

    async def drive() -> None:
        async with app.run_test(headless=True, size=(160, 50)):
            while runner.ident is None:
                await asyncio.sleep(0.005)
            ui["cpu0"] = time.thread_time()  # this (the UI) thread, from the run's start
            while runner.is_alive():
                await asyncio.sleep(0.05)
            ui["cpu"] = time.thread_time() - ui["cpu0"]
            app.sample()  # the last sample shows the end

    asyncio.run(drive())
    unsubscribe()
    assert box["result"].succeeded and model.finished and model.counts() == {"succeeded": N}
    return box["t"], box["cpu"], ui["cpu"], app.samples


def main() -> None:
    pairs = 3 if "--quick" in sys.argv else 9
    load = os.getloadavg()
    print(f"load: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} (1/5/15 min), {os.cpu_count()} cores")
    plain, plain_cpu, mon, mon_cpu, ui_share, samples = [], [], [], [], [], []
    for _ in range(pairs):
        t, c = without_monitor()
        plain.append(t)
        plain_cpu.append(c)
        t, c, ui, n = with_monitor()
        mon.append(t)
        mon_cpu.append(c)
        ui_share.append(ui / t)
        samples.append(n)
    med = statistics.median
    a, b = med(plain), med(mon)
    print(f"{N}-action dry run (SimClock), median of {pairs} interleaved pairs:")
    print(f"   wall, without monitor        {a * 1000:8.1f} ms")
    print(f"   wall, monitor open           {b * 1000:8.1f} ms   ratio {b / a:.3f} (target <= 1.10)")
    ca, cb = med(plain_cpu), med(mon_cpu)
    print(f"   executor thread CPU, without {ca * 1000:8.1f} ms")
    print(f"   executor thread CPU, monitor {cb * 1000:8.1f} ms   ratio {cb / ca:.3f}")
    print(
        f"   UI thread CPU during the run: {med(ui_share) * 100:.1f} % of the run's wall time; "
        f"{med(samples):.0f} samples per run (<= 20 Hz, fewer while the UI would exceed 5 % CPU)"
    )
    print("   (on a loaded machine the wall figures mostly measure the load: compare the CPU lines)")
    print(f"load: {os.getloadavg()[0]:.2f} (1 min) at the end")


if __name__ == "__main__":
    main()
