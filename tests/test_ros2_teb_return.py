"""The behaviour tree with TEB approaches the person and returns home through ROS 2.

It did not: TEB (the study's configuration, ``max_vel_x_backwards`` 0.2 m/s) backs away
from the person to turn for home, in-process the base obeys, but the ROS 2 simulator's base
took the controller's default forward-only limits and clipped every reverse command to 0;
the robot turned in place at the person until "no progress: moved less than 0.5 m in
10.0 s" ended the return. The trial here is the resources report's traffic trial
(``plansys sim approach --ros2`` and the mission in their own processes, a private network
namespace without shared memory), at real-time factor 3 so a loaded machine keeps up;
bounds are on sim time.
"""

from __future__ import annotations

import math

from tests.ros2_support import traffic_trial


def test_bt_with_teb_returns_home_through_ros2():
    row = traffic_trial("bt", "teb", person_yaw=math.pi, real_time_factor=3.0, timeout=240.0)
    from plansys.skills.navigation.world import HOME_POSE

    sim = row["simulator"]
    assert row["status"] == "succeeded" and row["success"], (row["status"], row["tau"], sim)
    assert row["collisions"] == 0 and sim["collisions"] == 0
    assert row["ros2"]["sim_time"] is True
    # in-process the same trial takes ~21 s of sim time; late commands on a busy machine cost some
    assert 10.0 < row["tau"] < 60.0
    # what one sees: the simulator's robot stands at home, facing home's heading
    x, y, yaw = sim["robot"]
    assert math.hypot(x - HOME_POSE[0], y - HOME_POSE[1]) <= 0.25, sim["robot"]
    assert abs(math.atan2(math.sin(yaw - HOME_POSE[2]), math.cos(yaw - HOME_POSE[2]))) <= 0.35, sim["robot"]
    # and it obeyed every command the mission sent (the reverse ones were clipped before)
    assert sim["commands"] > 50 and sim["clipped_commands"] == 0, sim
