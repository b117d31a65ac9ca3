"""PlanSys2's action performers execute a plansys plan (``plansys run ... --plansys2-performers``).

``plansys2_msgs/ActionExecution`` is generated and compiled here from its definition with
the registry's rosidl tools (``plansys[ros2-build]``, CMake, a compiler); two PlanSys2-style
performers written in plain rclpy (tests/ros2_plansys2_performer.py) compete for the
plan's actions on ``/actions_hub``, in a private network namespace.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from tests.ros2_support import (
    REPO,
    last_json,
    plansys_cmd,
    private_network,
    require_ros2,
    stop,
    unavailable,
    wait_ready,
)

PERFORMER = REPO / "tests" / "ros2_plansys2_performer.py"


@pytest.fixture(scope="module")
def interfaces(tmp_path_factory):
    require_ros2()
    from plansys.ros2.plansys2_interfaces import BuildToolsMissing, build, install_prefix

    root = tmp_path_factory.mktemp("ros2-interfaces")  # a fresh build: the build is the feature
    try:
        prefix = build(install_prefix(root))
    except BuildToolsMissing as exc:  # a failed build is a failure, missing tools are not ours
        unavailable(str(exc))
    return root, prefix


def test_the_message_is_plansys2s_definition(interfaces):
    from plansys.ros2.plansys2_interfaces import interface_env

    _root, prefix = interfaces
    code = (
        "from plansys2_msgs.msg import ActionExecution as A; import json; "
        "print(json.dumps([A.get_fields_and_field_types(), [A.REQUEST, A.RESPONSE, A.CONFIRM, A.REJECT, A.FEEDBACK, A.FINISH, A.CANCEL]]))"
    )
    r = subprocess.run(
        [sys.executable, "-c", code], env=interface_env(prefix), capture_output=True, text=True, timeout=60
    )
    fields, constants = json.loads(r.stdout)
    assert fields == {
        "type": "int16",
        "node_id": "string",
        "action": "string",
        "arguments": "sequence<string>",
        "success": "boolean",
        "completion": "float",
        "status": "string",
    }
    assert constants == [1, 2, 3, 4, 5, 6, 7]


def test_plansys2_performers_execute_a_plansys_plan(interfaces):
    from plansys.ros2.plansys2_interfaces import interface_env

    root, prefix = interfaces
    with private_network() as net:
        env = interface_env(prefix, net.env)
        performers = [
            net.popen(
                [sys.executable, str(PERFORMER), name, "move", "0.5"],
                env=env,
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                text=True,
            )
            for name in ("mover_a", "mover_b")
        ]
        for p in performers:  # both up and matched before the mission starts (slow on a loaded machine)
            wait_ready(p)
        # plansys itself finds the built interface (PLANSYS_ROS2_INTERFACES) and restarts
        # itself with it
        run = net.run(
            plansys_cmd(
                "run", "domains/simple.pddl", "problems/simple.pddl", "--plansys2-performers", "--json"
            ),
            timeout=120,
            cwd=REPO,
            env={"PLANSYS_ROS2_INTERFACES": str(root)},
        )
        logs = [last_json(stop(p)[0]) for p in performers]
    assert run.returncode == 0, run.stderr[-3000:]
    result = json.loads(run.stdout)
    assert result["status"] == "succeeded"
    assert [(a["name"], a["args"], a["state"]) for a in result["actions"]] == [
        ("move", ["r2d2", "bedroom", "living"], "succeeded"),
        ("move", ["r2d2", "living", "kitchen"], "succeeded"),
    ]
    assert sum(log["done"] for log in logs) == 2  # each move performed once, by one of them
    # a performer discovered late (seconds on a loaded machine) may miss a REQUEST; every
    # RESPONSE sent is settled for its sender: CONFIRM for one per move, REJECT for the others
    # (DDS discovery has no deadline: on a loaded machine one performer may hear none at all,
    # and then it must have done nothing)
    heard = [sum(1 for e in log["log"] if e[:2] == ["got", "REQUEST"]) for log in logs]
    assert max(heard) >= 2, heard  # one of them heard both moves
    for log, n in zip(logs, heard):
        if n == 0:
            assert log["done"] == 0 and not [e for e in log["log"] if e[0] == "sent"], log["log"]
    for log in logs:
        sent = [e[2] for e in log["log"] if e[:2] == ["sent", "RESPONSE"]]
        settled = [
            e[4]
            for e in log["log"]
            if e[0] == "got" and e[1] in ("CONFIRM", "REJECT") and e[2] == log["name"]
        ]
        assert sorted(map(tuple, settled)) == sorted(map(tuple, sent)), log["log"]
    confirms = [e for log in logs for e in log["log"] if e[:2] == ["got", "CONFIRM"] and e[2] == log["name"]]
    rejects = [e for log in logs for e in log["log"] if e[:2] == ["got", "REJECT"] and e[2] == log["name"]]
    responses = sum(1 for log in logs for e in log["log"] if e[:2] == ["sent", "RESPONSE"])
    assert len(confirms) == 2 and len(rejects) == responses - 2  # per move: one chosen, the others rejected
    assert sorted(tuple(e[4]) for e in confirms) == [
        ("r2d2", "bedroom", "living"),
        ("r2d2", "living", "kitchen"),
    ]
