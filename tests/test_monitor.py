"""The live monitor: the event fold (no UI) and the panels (textual's headless pilot).

The executor only appends events to a buffer; the monitor folds them when it samples.
"""

from __future__ import annotations

import asyncio
import threading

import pytest

from tests.shell_fixtures import DOMAIN


def house(n_moves: int = 4):
    from plansys.domain_expert import DomainExpert
    from plansys.planner.plan import Plan, PlanItem
    from plansys.problem_expert import ProblemExpert

    pe = ProblemExpert(DomainExpert(DOMAIN))
    pe.load_problem(
        "(define (problem p) (:domain house) (:objects r2d2 - robot hall - room cook - kitchen)"
        " (:init (robot_at r2d2 hall) (connected hall cook) (connected cook hall) (charged r2d2)"
        " (= (battery r2d2) 100)) (:goal (and)))"
    )
    rooms = ("hall", "cook")
    items = [
        PlanItem(start=i * 5.001, name="move", args=["r2d2", rooms[i % 2], rooms[(i + 1) % 2]], duration=5.0)
        for i in range(n_moves)
    ]
    return pe.de, pe, Plan(items=items)


def dry_executor(de, pe, plan, faults=()):
    from plansys.executor import Executor, SimClock
    from plansys.executor.dryrun import dry_run_registry, parse_fail_spec

    return Executor(de, pe, plan, dry_run_registry(parse_fail_spec(faults)), SimClock())


def test_event_buffer_is_bounded_and_drains_in_order():
    from plansys.monitor.model import EventBuffer

    b = EventBuffer(maxlen=3)
    for i in range(5):
        b.push(i)
    assert len(b) == 3 and b.drain() == [2, 3, 4] and b.drain() == []


def test_model_folds_a_run_into_rows_performers_and_log():
    from plansys.monitor.model import EventBuffer, MonitorModel

    de, pe, plan = house(4)
    ex = dry_executor(de, pe, plan)
    buf = EventBuffer()
    ex.subscribe(buf.push)
    m = MonitorModel()
    m.set_plan(plan)
    m.set_knowledge(pe)
    assert [r.state for r in m.rows.values()] == ["planned"] * 4
    changes = EventBuffer()
    pe.subscribe(changes.push)
    ex.run()
    m.apply(buf.drain())
    m.apply_changes(changes.drain())
    rows = [m.rows[k] for k in m.order]
    assert len(rows) == 4  # the planned rows got their action ids, no duplicates
    assert [r.label for r in rows] == [" ".join((it.name, *it.args)) for it in plan.items]
    assert all(r.state == "succeeded" and r.progress == 1.0 for r in rows)
    assert [r.planned_start for r in rows] == [it.start for it in plan.items]
    assert rows[1].started >= rows[0].finished  # actual times, relative to the plan's acceptance
    assert list(m.performers) == ["dry-run"] and m.performers["dry-run"].done == 4
    assert m.finished and m.status.startswith("finished: succeeded")
    assert m.facts == set(pe.facts()) and m.fluents == pe.fluents()
    assert m.recent[("robot_at", "r2d2", "hall")][0] == "+"  # changes are remembered for highlighting
    assert any("action_succeeded" in ln for ln in m.log)


def test_model_marks_failures_and_replans():
    from plansys.monitor.model import MonitorModel

    de, pe, plan = house(2)
    ex = dry_executor(de, pe, plan, faults=("move:2",))
    events = []
    ex.subscribe(events.append)
    ex.run()
    m = MonitorModel()
    m.set_plan(plan)
    m.apply(events)
    states = [m.rows[k].state for k in m.order]
    assert states[0] == "succeeded" and "failed" in states
    assert m.performers["dry-run"].failed == 1
    assert m.status.startswith("finished: failed")


def run_app(app, until, size=(150, 45)):
    async def drive():
        async with app.run_test(headless=True, size=size) as pilot:
            for _ in range(200):
                await pilot.pause(0.05)
                if until():
                    break
            await pilot.pause(0.1)
            return {
                k: str(app.query_one(f"#{k}").render())
                for k in ("status", "actions", "gantt", "performers", "knowledge")
            }

    return asyncio.run(drive())


def test_pilot_panels_show_actions_gantt_performers_and_knowledge():
    from plansys.monitor.app import MonitorApp, prepare
    from plansys.monitor.model import EventBuffer

    de, pe, plan = house(4)
    ex = dry_executor(de, pe, plan)
    buf = EventBuffer()
    ex.subscribe(buf.push)
    model, changes, unsub = prepare(ex, buf, pe, plan)
    runner = threading.Thread(target=ex.run)
    app = MonitorApp(buf, model, changes, executor=ex, runner=runner)
    panels = run_app(app, lambda: ex.done and len(buf) == 0 and model.finished)
    unsub()
    assert "finished: succeeded" in panels["status"] and "succeeded 4" in panels["status"]
    assert panels["actions"].count("succeeded") == 4 and "move r2d2 hall cook" in panels["actions"]
    assert "100%" in panels["actions"] and "/5.0s" in panels["actions"]
    assert "█" in panels["gantt"] and "move r2d2 cook hall" in panels["gantt"]
    assert "dry-run" in panels["performers"] and " 4 " in panels["performers"]
    assert "(robot_at r2d2 hall)" in panels["knowledge"] and "Facts: 4" in panels["knowledge"]
    assert "r2d2 (robot), hall (room), cook (kitchen)" in panels["knowledge"]
    assert app.samples >= 1


def test_pilot_key_c_cancels_a_running_plan():
    from plansys.executor import Executor, RealClock
    from plansys.executor.dryrun import dry_run_registry
    from plansys.monitor.app import MonitorApp, prepare
    from plansys.monitor.model import EventBuffer

    de, pe, plan = house(3)
    ex = Executor(de, pe, plan, dry_run_registry(), RealClock())  # 5 s actions in real time
    buf = EventBuffer()
    ex.subscribe(buf.push)
    model, changes, unsub = prepare(ex, buf, pe, plan)
    runner = threading.Thread(target=ex.run)
    app = MonitorApp(buf, model, changes, executor=ex, runner=runner)

    async def drive():
        async with app.run_test(headless=True, size=(150, 45)) as pilot:
            for _ in range(100):
                await pilot.pause(0.05)
                if model.performers:
                    break
            await pilot.press("c")
            for _ in range(100):
                await pilot.pause(0.05)
                if model.finished:
                    break
            return str(app.query_one("#status").render())

    status = asyncio.run(drive())
    runner.join(timeout=5)
    unsub()
    assert ex.result.status == "cancelled" and "cancelled from the monitor" in ex.result.message
    assert "finished: cancelled" in status
    assert ex.result.actions[0].state == "cancelled"


def test_redraw_rate_is_capped_at_20_hz():
    from plansys.monitor.app import MAX_HZ, MonitorApp
    from plansys.monitor.model import MonitorModel

    app = MonitorApp(None, MonitorModel(), hz=100.0)
    assert app.period == pytest.approx(1 / MAX_HZ) and MAX_HZ == 20.0


def test_a_replan_is_marked_and_its_new_actions_get_rows():
    from plansys.executor import Executor, SimClock
    from plansys.executor.dryrun import dry_run_registry, parse_fail_spec
    from plansys.monitor.model import MonitorModel
    from plansys.planner import Planner

    de, pe, plan = house(2)
    pe.set_goal("(and (robot_at r2d2 cook))")
    with Planner(planner="native", timeout=5.0) as planner:
        ex = Executor(
            de, pe, plan, dry_run_registry(parse_fail_spec(["move:1"])), SimClock(), planner, max_replans=1
        )
        events = []
        ex.subscribe(events.append)
        ex.run()
    m = MonitorModel()
    m.set_plan(plan)
    m.apply(events)
    assert len(m.replans) == 1 and m.revision == 2
    assert ex.result.succeeded and m.status.startswith("finished: succeeded")
    states = [m.rows[k].state for k in m.order]
    assert states[0] == "failed" and states[1] == "dropped"  # the old plan's second move never ran
    assert states[2:] and all(st == "succeeded" for st in states[2:])  # the new plan's actions
