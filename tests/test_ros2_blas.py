"""A ROS 2 process of plansys runs numpy's BLAS on one thread.

rclpy's tracer (LTTng-UST) forks from threads of its own, dozens of times a trial where it
cannot create its shared memory (the traffic trials' namespace); OpenBLAS stops its thread
pool at every fork, so TEB's solves in the mission process waited for it (the mission fell
behind the simulator and its navigation failed for "no progress") or deadlocked in
``exec_blas``. One thread is what every ``RosNode`` sets.
"""

from __future__ import annotations

import json
import sys

from tests.ros2_support import REPO, private_network, require_ros2

PROBE = (
    "import json, numpy\n"
    "from threadpoolctl import threadpool_info\n"
    "before = [i['num_threads'] for i in threadpool_info() if i['user_api'] == 'blas']\n"
    "from plansys.ros2.runtime import RosNode\n"
    "node = RosNode('blas_probe')\n"
    "after = [i['num_threads'] for i in threadpool_info() if i['user_api'] == 'blas']\n"
    "node.close()\n"
    "print(json.dumps({'before': before, 'after': after}))\n"
)


def test_a_ros_node_puts_blas_on_one_thread():
    require_ros2()
    with private_network() as net:
        r = net.run([sys.executable, "-c", PROBE], timeout=120, cwd=REPO, env={"OPENBLAS_NUM_THREADS": "2"})
    assert r.returncode == 0, r.stderr[-2000:]
    seen = json.loads(r.stdout.strip().splitlines()[-1])
    assert seen["before"] and all(n == 2 for n in seen["before"]), seen  # numpy's OpenBLAS, threaded
    assert seen["after"] == [1] * len(seen["before"]), seen
