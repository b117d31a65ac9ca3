"""The web view without a browser: the feed and the page's messages, the mission log and
its replay, the server's checks on who may connect, and the commands around it
(``plansys run --web``, ``plansys view``, the shell's ``web on``).

What a page shows in a real browser is tested in tests/test_web_browser.py.
"""

from __future__ import annotations

import asyncio
import json
import os
import threading

import pytest

from tests.test_monitor_defects import SIMPLE, line_plan, mission

pytest.importorskip("starlette")
pytest.importorskip("uvicorn")


def live_link(source):
    """A feed ``write`` delivering into a LiveSource in this process (the frames the web
    process would read from its socket)."""
    from plansys.monitor.wire import FrameReader

    reader = FrameReader()

    def write(data: bytes) -> None:
        for f in reader.feed(data):
            source.put(f)

    return write


def replan_run(clock=None):
    """simple: two moves, the first fails half-way and plan 2 takes over; fed to a LiveSource."""
    from plansys.execution import Executor, SimClock
    from plansys.execution.dryrun import dry_run_registry, parse_fail_spec
    from plansys.planner import Planner
    from plansys.planner.plan import Plan
    from plansys.web.feed import WebFeed
    from plansys.web.sources import LiveSource

    de, pe = mission()
    plan = Plan(items=line_plan("r2d2", ("bedroom", "living", "kitchen")))
    clock = clock or SimClock()
    planner = Planner(planner="native", timeout=5.0)
    ex = Executor(de, pe, plan, dry_run_registry(parse_fail_spec(["move:1"])), clock, planner, max_replans=1)
    source = LiveSource()
    feed = WebFeed(live_link(source), ex, pe, plan)
    feed.hello()
    return ex, feed, source, planner


def test_a_page_gets_a_snapshot_then_deltas_of_a_replanning_run():
    ex, feed, source, planner = replan_run()
    (first,) = source.tick()
    assert first["type"] == "delta" and [r[3] for r in first["rows"]] == ["planned", "planned"]
    page = source.channel().first()
    assert page["type"] == "snapshot" and page["mode"] == "live"
    assert page["mission"] == {"domain": "simple", "problem": "p"}  # the domain's PDDL stays server-side
    assert page["knowledge"]["goal"] == "(and (robot_at r2d2 kitchen))"
    assert ["robot_at", "r2d2", "bedroom"] in page["knowledge"]["facts"]
    ex.start()
    feed._flush()  # a sample while plan 1 runs: its graph
    (d,) = source.tick()
    assert [(g["revision"], g["first"], g["size"]) for g in d["graphs"]] == [(1, 0, 2)]
    assert d["kb"]["removed"] == [["robot_at", "r2d2", "bedroom"]]  # the first move's at-start effect
    ex.clock.advance(4.0)  # plan 1's first move failed at 2.5, plan 2's first runs
    feed._flush()
    (d,) = source.tick()
    rows = {r[0]: r for r in d["rows"]}
    assert rows[0][3] == "failed" and rows[0][8] == pytest.approx(0.5)
    assert rows[1][3] == "dropped" and rows[3][3] == "planned"  # plan 2's second move has a row
    assert rows[2][3] == "running" and rows[2][4] == pytest.approx(2.5)  # planned at the replan
    assert d["replans"] == [2.5] and d["plans"] == {"1": 0.0, "2": 2.5}
    assert [(g["revision"], g["first"], g["size"]) for g in d["graphs"]] == [(2, 2, 2)]
    assert "kb" not in d  # net change since the last sample: none (rolled back, then moved again)
    assert any("replan" in line for line in d["log"])
    ex.clock.run_until(lambda: ex.done)
    planner.close()
    feed.finish()
    (d,) = source.tick()
    assert d["finished"] and d["status"].startswith("finished: succeeded")
    json.dumps(d, allow_nan=False)  # what the server sends is JSON
    snap = source.channel().first()
    assert [r[3] for r in snap["rows"]] == ["failed", "dropped", "succeeded", "succeeded"]
    assert sorted(g["revision"] for g in snap["graphs"]) == [1, 2]
    assert snap["graphs"][-1]["edges"] == [[0, 1, "es", "causal", "(robot_at r2d2 living)"]]
    assert snap["performers"][0][:2] == ["dry-run", "idle"] and snap["performers"][0][4] == 2


def test_picking_an_action_answers_its_ground_conditions_and_effects():
    from plansys.web.sources import details_message

    ex, feed, source, planner = replan_run()
    source.tick()
    planner.close()
    msg = details_message(source.state, 1)  # the second row (not installed yet: no action id)
    assert msg["row"][12] is None
    assert msg["row"][1] == "move r2d2 living kitchen"
    assert msg["conditions"]["at start"] == ["(robot_at r2d2 living)", "(connected living kitchen)"]
    assert msg["effects"]["at start"] == ["(not (robot_at r2d2 living))"]
    assert msg["effects"]["at end"] == ["(robot_at r2d2 kitchen)", "(decrease (battery r2d2) 10)"]
    assert details_message(source.state, 99)["error"] == "no such action"


def test_the_executor_gets_no_subscriber_from_the_web_feed():
    ex, feed, source, planner = replan_run()
    feed.start()
    ex.run()
    feed.finish()
    planner.close()
    assert not ex.bus


def logged_run(tmp_path, *argv, duration=5):
    from plansys.cli.main import main

    dom, prob = tmp_path / "simple.pddl", tmp_path / "line.pddl"
    dom.write_text(SIMPLE.replace("(= ?duration 5)", f"(= ?duration {duration})"))
    prob.write_text(
        "(define (problem p) (:domain simple) (:objects r2d2 - robot a b c - room)"
        " (:init (robot_at r2d2 a) (connected a b) (connected b c) (= (battery r2d2) 100))"
        " (:goal (robot_at r2d2 c)) (:metric minimize (total-time)))"
    )
    log = tmp_path / "run.jsonl"
    rc = main(["run", "--dry-run", "--planner", "native", str(dom), str(prob), "--log", str(log), *argv])
    return rc, log


def test_the_log_has_the_mission_knowledge_and_graphs_and_replays_at_any_time(tmp_path):
    from plansys.web.record import read_log
    from plansys.web.sources import Player

    rc, log = logged_run(tmp_path, "--fail-action", "move:2", "--max-replans", "1")
    assert rc == 0
    lines = [json.loads(x) for x in log.read_text().splitlines()]
    assert lines[0]["event"] == "mission" and lines[0]["metric"] == "minimize (total-time)"
    kinds = {x["event"] for x in lines}
    assert {"mission", "graph", "knowledge", "plan_accepted", "replan", "finished"} <= kinds
    tl = read_log(str(log))
    end = Player(tl)
    end.seek(tl.end)
    m = end.state.model
    assert m.finished and m.facts == {
        ("robot_at", "r2d2", "c"),
        ("connected", "a", "b"),
        ("connected", "b", "c"),
    }
    assert m.fluents == {("battery", "r2d2"): 80.0}  # two moves ended (-10 each); the failed one did not
    assert sorted(end.state.graphs) == [1, 2]
    mid = Player(tl)
    mid.seek(7.0)  # the second move (from 5.0) runs; it fails at 7.5
    assert [m2.state for m2 in mid.state.model.rows.values()][:2] == ["succeeded", "running"]
    mid.seek(tl.end)  # forward to the end: the same fold as from the start
    assert mid.state.snapshot()["rows"] == end.state.snapshot()["rows"]
    mid.seek(2.0)  # back again: anew from the start
    assert [r.state for r in mid.state.model.rows.values()] == ["running", "planned"]
    assert ("robot_at", "r2d2", "a") not in mid.state.model.facts


def test_a_replay_plays_at_its_speed_and_pauses(tmp_path):
    from plansys.web.record import read_log
    from plansys.web.sources import ReplaySource

    rc, log = logged_run(tmp_path)
    source = ReplaySource(read_log(str(log)), period=0.05, speed=20.0)
    ch = source.channel()
    first = ch.first()
    assert first["mode"] == "replay" and first["replay"]["end"] == pytest.approx(10.0)
    (d,) = ch.poll()
    assert d["replay"]["t"] == pytest.approx(1.0) and d["replay"]["playing"]
    ch.command({"cmd": "pause"})
    assert ch.poll()[0]["replay"]["t"] == pytest.approx(1.0)
    ch.command({"cmd": "seek", "t": 6.0})
    (snap,) = ch.poll()
    assert snap["type"] == "snapshot" and snap["replay"]["t"] == 6.0
    assert [r[3] for r in snap["rows"]] == ["succeeded", "running"]
    ch.command({"cmd": "speed", "speed": 100.0})
    ch.command({"cmd": "play"})
    msgs = [m for _ in range(5) for m in ch.poll()]
    assert msgs[-1]["replay"]["t"] == pytest.approx(10.0) and msgs[-1]["finished"]


def test_a_bad_log_is_bad_input_naming_its_line(tmp_path, capsys):
    from plansys.cli.main import main

    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"t": 0, "event": "plan_accepted", "plan": []}\nnot json\n')
    assert main(["view", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "bad.jsonl:2:1" in err and "Traceback" not in err
    empty = tmp_path / "empty.jsonl"
    empty.write_text("")
    assert main(["view", str(empty)]) == 2
    assert "no execution events" in capsys.readouterr().err
    assert main(["view", str(tmp_path / "missing.jsonl")]) == 2


def test_bad_web_addresses_are_refused_before_anything_runs(tmp_path, capsys):
    for bad in ("abc", "70000", "::1:80", "host:"):
        rc, _ = logged_run(tmp_path, "--web", bad)
        assert rc == 2, bad
        assert "--web" in capsys.readouterr().err


# ---------------------------------------------------------------------- server checks
class Server:
    """The web app on a real uvicorn server in a thread, on a free loopback port."""

    def __init__(self, source, host="127.0.0.1", token=None) -> None:
        from plansys.web.serve import bind, serve

        self.stop = threading.Event()
        self.listener = bind("127.0.0.1", 0)
        self.port = self.listener.getsockname()[1]
        self.base = f"http://127.0.0.1:{self.port}"
        self.thread = threading.Thread(target=serve, args=(source, self.listener, host, token, self.stop))
        self.thread.start()
        import time

        import httpx

        for _ in range(100):
            try:
                httpx.get(self.base + "/static/style.css", timeout=1.0)
                return
            except httpx.HTTPError:
                time.sleep(0.05)

    def get(self, path, **headers):
        import httpx

        return httpx.get(self.base + path, headers=headers, timeout=5.0)

    def ws(self, path="/ws", **headers):
        import websockets.sync.client

        return websockets.sync.client.connect(
            self.base.replace("http", "ws") + path, additional_headers=headers, open_timeout=5
        )

    def close(self):
        self.stop.set()
        self.thread.join(timeout=10)


@pytest.fixture
def server():
    made = []

    def make(**kw):
        ex, feed, source, planner = replan_run()
        planner.close()
        made.append(Server(source, **kw))
        return made[-1]

    yield make
    for s in made:
        s.close()


def closed_code(conn) -> int | None:
    """The close code a server sent (None while it stays open)."""
    import websockets

    try:
        while True:
            conn.recv(timeout=5)
    except websockets.ConnectionClosed as exc:
        return exc.rcvd.code if exc.rcvd else None
    except TimeoutError:
        return None


def refused(s, path="/ws", **headers) -> int:
    """The HTTP status a refused WebSocket handshake got."""
    import websockets

    with pytest.raises(websockets.InvalidStatus) as exc:
        s.ws(path, **headers).close()
    return exc.value.response.status_code


def test_loopback_answers_loopback_host_names_only(server):
    s = server()
    assert s.get("/").status_code == 200 and "plansys" in s.get("/").text
    assert s.get("/static/app.js").status_code == 200
    assert s.get("/", host="evil.example").status_code == 400  # DNS rebinding
    assert s.get("/", host=f"localhost:{s.port}").status_code == 200


def test_another_sites_page_cannot_open_the_stream(server):
    s = server()
    with s.ws(origin=s.base) as ws:
        assert json.loads(ws.recv(timeout=5))["type"] == "snapshot"
    assert refused(s, origin="http://evil.example") == 403


def test_a_non_loopback_bind_needs_the_token(server):
    from plansys.web.server import make_app

    with pytest.raises(ValueError):
        make_app(None, host="0.0.0.0", token=None)
    s = server(host="0.0.0.0", token="s3cret")
    assert s.get("/").status_code == 403
    assert s.get("/?token=wrong").status_code == 403
    assert s.get("/?token=s3cret").status_code == 200
    assert refused(s) == 403
    assert refused(s, "/ws?token=nope") == 403
    with s.ws("/ws?token=s3cret") as ws:
        assert json.loads(ws.recv(timeout=5))["type"] == "snapshot"


@pytest.mark.parametrize(
    "message",
    ['{"cmd": "shutdown"}', "not json", '{"cmd": "seek"}', '{"cmd": "speed", "speed": -1}', "x" * 5000],
)
def test_a_bad_command_closes_that_page_only(server, message):
    s = server()
    with s.ws() as other, s.ws() as bad:
        for _ in range(20):  # the page knows the plan's rows once the hub has folded the first frames
            if json.loads(other.recv(timeout=5)).get("rows"):
                break
        bad.recv(timeout=5)
        bad.send(message)
        assert closed_code(bad) in (1008, 1009)
        other.send('{"cmd": "detail", "id": 0}')
        for _ in range(20):  # the hub's deltas may come first
            msg = json.loads(other.recv(timeout=5))
            if msg["type"] == "detail":
                break
        assert msg["conditions"]["at start"] == ["(robot_at r2d2 bedroom)", "(connected bedroom living)"]


# ---------------------------------------------------------------------- the commands
async def read_until(url: str, done, timeout: float = 30.0) -> list[dict]:
    import websockets

    out = []
    async with websockets.connect(url) as ws:
        while True:
            msg = json.loads(await asyncio.wait_for(ws.recv(), timeout))
            out.append(msg)
            if done(msg):
                return out


def test_plansys_run_web_serves_the_run_in_its_own_process_and_stops_with_it(tmp_path, capsys):
    """A realtime dry run with ``--web 0`` (any free port): the address is printed, a page
    sees rows change state and the end; the server process is gone when plansys returns."""
    import psutil

    seen: dict = {}
    errors: list = []

    def watch() -> None:
        import re
        import time

        deadline = time.monotonic() + 30
        url = None
        while url is None and time.monotonic() < deadline:
            m = re.search(r"web view at (http://\S+)", capsys_err())
            url = m.group(1) if m else None
            time.sleep(0.05)
        try:
            seen["msgs"] = asyncio.run(
                read_until(url.replace("http", "ws") + "ws", lambda m: m.get("finished"))
            )
            seen["pids"] = [
                p.pid for p in psutil.Process().children() if "plansys.web.serve" in " ".join(p.cmdline())
            ]
        except Exception as exc:  # reported below
            errors.append(exc)

    err_lines: list[str] = []

    def capsys_err() -> str:
        err_lines.append(capsys.readouterr().err)
        return "".join(err_lines)

    th = threading.Thread(target=watch)
    th.start()
    rc, _ = logged_run(tmp_path, "--realtime", "--web", "0", duration=1)
    th.join(timeout=40)
    assert rc == 0 and not errors, errors
    states = [r[3] for m in seen["msgs"] for r in m.get("rows", ())]
    assert "running" in states and states[-1] == "succeeded"
    assert len(seen["pids"]) == 1  # the server was a process of its own
    assert not psutil.pid_exists(seen["pids"][0]) or psutil.Process(seen["pids"][0]).status() == "zombie"


def test_the_shell_web_on_serves_every_run(tmp_path):
    from tests.shell_fixtures import Shell

    sh = Shell(tmp_path, dry_run=True)
    try:
        for line in (
            "set instance r2d2 robot",
            "set instance hall room",
            "set instance cook kitchen",
            "set predicate (robot_at r2d2 hall)",
            "set predicate (connected hall cook)",
            "set predicate (charged r2d2)",
            "set goal (and (robot_at r2d2 cook))",
        ):
            assert sh(line)[0], line
        ok, out, _ = sh("web on 0")
        assert ok and "web view at http://127.0.0.1:" in out
        url = out.split("web view at ")[1].split()[0]
        ok, out, err = sh("web on nonsense")
        assert not ok and "[HOST:]PORT" in err
        ok, out, _ = sh("web on 0")
        url = out.split("web view at ")[1].split()[0]
        assert sh("run")[0]
        msgs = asyncio.run(read_until(url.replace("http", "ws") + "ws", lambda m: m.get("finished")))
        rows = {r[0]: r[3] for m in msgs for r in m.get("rows", ())}  # the last state of each row
        assert rows and set(rows.values()) == {"succeeded"}
        pid = sh.session.web.pid
        ok, out, _ = sh("web off")
        assert ok and sh.session.web is None and not os.path.exists(f"/proc/{pid}/status")
    finally:
        sh.session.close()


# ---------------------------------------------------------------------- attached (the service)
def test_a_mission_served_elsewhere_feeds_the_page_through_the_attach_source(tmp_path):
    """``plansys view --attach EP``'s source: the service's client put into a LiveSource as
    ``plansys monitor --attach`` feeds its view; the page's state follows the mission."""
    import time

    from plansys.monitor.attach import feed_inbox
    from plansys.web.record import mission_info
    from plansys.web.sources import LiveSource, attach_views, details_message
    from tests.test_service import _attach, served

    with served(tmp_path, duration=0.05) as (mission, ex, ep), _attach(ep, views=True) as client:
        source = LiveSource()
        source.put(("mission", mission_info(client.pe)))
        with client.view():
            feed_inbox(client, source)
            attach_views(client, source)
        for _ in range(400):
            source.tick()
            if source.state.model.finished:
                break
            time.sleep(0.02)
        snap = source.channel().first()
    assert snap["finished"] and [r[3] for r in snap["rows"]].count("succeeded") == 40
    assert snap["mission"]["domain"] == mission.de.name
    assert {tuple(f) for f in snap["knowledge"]["facts"]} == set(mission.pe.state.facts)
    assert details_message(source.state, 0)["conditions"]  # printed from the served domain
    (graph,) = snap["graphs"]  # the plan's dependency graph, as plansys run --web shows it
    assert graph["size"] == 40 and graph["first"] == ex.records[0].id
    assert len(graph["edges"]) == len(ex.graph.edges) and graph["edges"][0][4].startswith("(")


def test_the_service_sends_each_executions_plan_graph_once_numbered_on():
    """A shell's second run is a new executor at revision 1 again: its graph is sent too,
    with ids and revisions numbered on as its records are; nothing is sent twice."""
    from plansys.execution import Executor, SimClock
    from plansys.execution.dryrun import dry_run_registry
    from plansys.planner.plan import Plan
    from plansys.service.views import ViewSampler

    de, pe = mission()
    views = ViewSampler()
    sent = []
    for k, rooms in enumerate((("bedroom", "living", "kitchen"), ("kitchen", "living", "kitchen"))):
        plan = Plan(items=line_plan("r2d2", rooms))
        ex = Executor(de, pe, plan, dry_run_registry(), SimClock())
        ex.start()
        for _ in range(2):
            out = views.sample(ex, 10 * k, k, on_clock=False)
            if "graph" in out:
                sent.append(out["graph"])
        assert ex.clock.run_until(lambda ex=ex: ex.done) and ex.result.succeeded
    assert [(g[0], g[1], g[3]) for g in sent] == [(1, 0, 2), (2, 10, 2)]
    assert sent[1][2]["pred"] == [0] and views.snapshot()["graphs"] == sent


def test_a_served_world_reaches_the_attached_page_frame_by_frame(tmp_path):
    """The social-navigation mission served (simulated time, its embedded world), a reader
    attached before it runs: the page's state gets the scene, the plan's graph and world
    frames in which the robot moves; a frame that does not read is left out."""
    import time

    from plansys.domain_expert import DomainExpert
    from plansys.mission import MissionSpec, build_mission
    from plansys.monitor.attach import feed_inbox
    from plansys.planner.plan import parse_plan_text
    from plansys.problem_expert import ProblemExpert
    from plansys.web.sources import LiveSource, attach_views
    from tests.remote_support import endpoint, free_port
    from tests.test_service import _attach

    de = DomainExpert("domains/social_nav.pddl")
    pe = ProblemExpert(de)
    pe.load_problem("problems/approach.pddl")
    plan = parse_plan_text(
        "0.000: (approach tiago home person1) [15.000]\n15.010: (return tiago person1 home) [15.000]"
    )
    ep = endpoint(free_port())
    mission = build_mission(MissionSpec(serve=ep), de, pe, plan)
    try:
        ex = mission.executor(plan)
        with _attach(ep, views=True) as client:
            source = LiveSource()
            with client.view():
                feed_inbox(client, source)
                attach_views(client, source)
            for _ in range(200):  # the service samples once it sees its reader
                if mission.service.readers:
                    break
                time.sleep(0.02)
            result = ex.run()
            assert result.succeeded, result.message
            assert client.wait_for(mission.service.feed.sample(), timeout=10)
            source.put(("world", {"robot": "not a pose"}))  # what a broken mission could send
            source.tick()
            snap = source.channel().first()
    finally:
        mission.end(ex.result)
    assert snap["scene"]["map"]["cols"] > 0 and snap["world"]["robot"]["x"] is not None
    assert snap["graphs"][0]["size"] == 2
    xs = [p[0] for p in snap["trail"]]
    # frames come at most 20 a wall second and this run is in simulated time (a quick machine
    # gets only a few): the robot starts and ends at home, so frames at different places
    # were taken while it was moving, and they reached the page
    assert len(xs) >= 2 and max(xs) - min(xs) > 0.1
    assert source.refused == 1


def test_plansys_view_takes_a_log_or_an_endpoint(tmp_path, capsys):
    from plansys.cli.main import main

    assert main(["view"]) == 2
    assert "LOG.jsonl) or --attach EP" in capsys.readouterr().err
    rc, log = logged_run(tmp_path)
    assert main(["view", str(log), "--attach", "tcp/127.0.0.1:1"]) == 2


def test_plansys_view_attach_serves_a_served_missions_page(tmp_path):
    """End to end: a mission served on a loopback endpoint, ``plansys view --attach EP
    --web 127.0.0.1:0`` in another process, a page (a WebSocket client) sees it to its end."""
    from tests.test_service import served
    from tests.web_browser_support import Served

    with served(tmp_path, duration=0.1) as (mission, ex, ep):
        view = Served(["view", "--attach", ep, "--web", "127.0.0.1:0"])
        try:
            url = view.url.replace("http", "ws") + "ws"
            msgs = asyncio.run(read_until(url, lambda m: m.get("finished"), timeout=60))
        finally:
            view.stop()
    rows = {r[0]: r[3] for m in msgs for r in m.get("rows", ())}
    assert list(rows.values()).count("succeeded") == 40
    assert next(m["mission"] for m in msgs if m.get("mission"))["domain"] == mission.de.name
    graphs = [g for m in msgs for g in m.get("graphs", ())]
    assert graphs and graphs[-1]["size"] == 40 and graphs[-1]["edges"]  # the page draws the plan's graph
