"""``plansys sim approach --ros2``: the study's embedded world as a ROS 2 simulator.

Why a node of our own and not Gazebo: the study's world (house map, one person with a
proxemic zone, a differential base with the study's limits) is already simulated here,
deterministically and far faster than real time; serving it on ROS 2 gives any ROS 2 node
(teleop, Nav2, a student's controller, ``plansys run --ros2``) a light robot to drive.

Each control period ``dt`` of sim time (one wall period ``dt / F`` at real-time factor F)
the loop applies the latest ``cmd_vel`` (clamped and ramped by the base's limits; the base
stops after ``command_timeout`` s without one), steps the world, then publishes ``odom``,
``people`` + ``people_activity``, then ``/clock`` (a controller woken by the clock finds the
state of that instant already there), then ``scan`` (10 Hz of sim time),
``social_costmap`` when the social layer changed and ``social_markers`` at 2 Hz of sim
time; ``map`` once (latched). Between steps the loop itself serves ``cmd_vel`` (no second
thread competing for the GIL).
"""

from __future__ import annotations

import json
import math
import signal
import sys
import threading
import time
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from plansys.ros2.driven_world import MAX_REVERSE

MARKER_PERIOD = 0.5  # s of sim time between two social_markers
SCAN_PERIOD = 0.1  # s of sim time between two scans (10 Hz, like a TurtleBot3 LDS at 5 Hz x 2)


@dataclass(slots=True)
class SimOptions:
    """What ``plansys sim approach --ros2`` was asked for (validated by the CLI)."""

    controller: str = "dwb"
    person_yaw: float = math.pi
    seed: int = 0
    dt: float = 0.1
    real_time_factor: float = 1.0
    namespace: str = ""
    duration: float | None = None  # sim seconds; None: until interrupted
    command_timeout: float = 0.5
    max_reverse: float = MAX_REVERSE  # m/s the base reverses at most, whichever controller drives it
    remaps: Mapping[str, str] = field(default_factory=dict)


class SimulatorNode:
    """The ROS 2 face of a :class:`~plansys.ros2.driven_world.DrivenWorld`."""

    def __init__(self, options: SimOptions) -> None:
        from geometry_msgs.msg import PoseArray, Twist
        from nav_msgs.msg import OccupancyGrid, Odometry
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import LaserScan
        from std_msgs.msg import String
        from visualization_msgs.msg import MarkerArray

        from plansys.ros2 import world_messages as wm
        from plansys.ros2.driven_world import DrivenWorld
        from plansys.ros2.runtime import RosNode, latched_qos, sensor_qos, stream_qos

        self.options = options
        self.world = DrivenWorld(
            options.controller,
            options.person_yaw,
            options.seed,
            options.dt,
            options.command_timeout,
            max_reverse=options.max_reverse,
        )
        self.ros = RosNode("plansys_sim", options.namespace, options.remaps, light=True)
        self.log = self.ros.node.get_logger()
        ros = self.ros
        self.pub_clock = ros.publisher(Clock, "clock", stream_qos())
        self.pub_odom = ros.publisher(Odometry, "odom", stream_qos())
        self.pub_scan = ros.publisher(LaserScan, "scan", sensor_qos())
        self.pub_map = ros.publisher(OccupancyGrid, "map", latched_qos())
        self.pub_people = ros.publisher(PoseArray, "people", stream_qos())
        self.pub_activity = ros.publisher(String, "people_activity", stream_qos())
        self.pub_social = ros.publisher(OccupancyGrid, "social_costmap", latched_qos())
        self.pub_markers = ros.publisher(MarkerArray, "social_markers", stream_qos(depth=2))
        ros.subscription(Twist, "cmd_vel", self._on_cmd_vel, stream_qos())
        ros.subscription(String, "set_people_activity", self._on_activity, stream_qos())
        self._wm = wm
        self._social_version = -1
        self._social = None  # the social grid last published
        self._next_scan = 0.0
        self._next_markers = 0.0
        self._warned: set[str] = set()

    # -- inputs (served between steps by the loop) -----------------------------------
    def _on_cmd_vel(self, msg: Any) -> None:
        ok = self.world.command(float(msg.linear.x), float(msg.angular.z))
        if not ok:
            self._warn_once("cmd_vel", "ignoring a cmd_vel with a non-finite velocity")

    def _on_activity(self, msg: Any) -> None:
        req = self._wm.read_activity_request(msg.data)
        if req is None:
            self._warn_once("activity", "ignoring a malformed set_people_activity request")
            return
        why = self.world.set_activity(*req)
        if why is not None:
            self._warn_once("activity:" + why, f"ignoring set_people_activity: {why}")

    def _warn_once(self, key: str, text: str) -> None:
        if key not in self._warned and len(self._warned) < 100:
            self._warned.add(key)
            self.log.warning(text)

    # -- outputs (loop thread) --------------------------------------------------------
    def publish_static(self) -> None:
        w = self.world
        self.pub_map.publish(self._wm.map_msg(w.time, w.sim.world.map))
        self.publish_state()

    def publish_state(self) -> None:
        """Everything of the instant ``world.time``: what a controller needs first (odometry,
        people), then ``/clock`` (a controller on sim time wakes on it), then the rest."""
        wm, w = self._wm, self.world
        t = w.time
        self.pub_odom.publish(wm.odom_msg(t, w.robot))
        poses, activity = wm.people_msgs(t, w.people)
        self.pub_people.publish(poses)
        self.pub_activity.publish(activity)
        self.pub_clock.publish(wm.clock_msg(t))
        if t + 1e-9 >= self._next_scan:  # its whole cost is counted: ray cast, message, publish
            t0 = time.thread_time()
            self._next_scan = t + SCAN_PERIOD
            self.pub_scan.publish(wm.scan_msg(t, w.scan(), w.laser.model, SCAN_PERIOD))
            w.keep_up.scan_cpu_s += time.thread_time() - t0
        layers = w.sim.layers
        if layers.version != self._social_version:  # some layer changed: did the social ones?
            self._social_version = layers.version
            social = layers.social_grid()
            if self._social is None or not np.array_equal(social, self._social):
                self._social = social
                cm = layers.costmap
                self.pub_social.publish(wm.costmap_msg(t, social, cm.resolution, cm.origin_x, cm.origin_y))
        if t + 1e-9 >= self._next_markers:
            self._next_markers = t + MARKER_PERIOD
            self.pub_markers.publish(wm.markers_msg(t, w.sim.zones(), w.robot, [p.id for p in w.people]))

    # -- the loop ---------------------------------------------------------------------
    def run(self, stop: threading.Event | None = None) -> dict:
        """Step at the real-time factor until ``duration`` sim seconds, ``stop`` or Ctrl-C;
        returns the summary (:meth:`summary`).

        Steps are due at absolute wall deadlines (no drift while the loop keeps up); a step
        that starts a whole period late restarts the schedule from itself (counted in
        ``late_steps``, its lag in ``slipped_s``)."""
        stop = stop or threading.Event()
        o = self.options
        period = self.world.dt / o.real_time_factor
        self.publish_static()
        cpu0, wall0 = time.process_time(), time.monotonic()
        anchor, k = wall0, 0  # step k of the schedule is due at anchor + k * period
        ku = self.world.keep_up
        try:
            while not stop.is_set():
                if o.duration is not None and self.world.time >= o.duration - 1e-9:
                    break
                k += 1
                deadline = anchor + k * period
                # serve cmd_vel and activity requests on this thread until the step is due:
                # no spin thread competing for the GIL, so a command is taken within
                # the step's own work of its arrival
                self.ros.spin_until(deadline)
                if stop.is_set():
                    break
                now = time.monotonic()
                lag = now - deadline
                ku.max_lag_s = max(ku.max_lag_s, lag)
                if lag >= period:
                    # a whole period late (the process was not scheduled, a long step): the
                    # schedule restarts from this step instead of bursting steps to catch
                    # up, so every step still gives the controller a whole period; the wall
                    # time lost shows as slipped_s and a lower achieved real-time factor
                    ku.late_steps += 1
                    ku.slipped_s += lag
                    anchor, k = now, 0
                self.world.step()
                self.publish_state()
        except KeyboardInterrupt:
            pass
        self._cpu_s = time.process_time() - cpu0
        self._wall_s = time.monotonic() - wall0
        return self.summary()

    def summary(self) -> dict:
        """Sim and wall seconds, keep-up counters, CPU, and the world's ground truth."""
        w = self.world
        wall = getattr(self, "_wall_s", 0.0)
        cpu = getattr(self, "_cpu_s", 0.0)
        k = asdict(w.keep_up)
        return {
            "sim_time_s": w.time,
            "wall_time_s": wall,
            "real_time_factor": self.options.real_time_factor,
            "achieved_real_time_factor": w.time / wall if wall > 0 else None,
            **k,
            "cpu_s": cpu,
            "cpu_share": cpu / wall if wall > 0 else None,
            "scan_cpu_share": k["scan_cpu_s"] / wall if wall > 0 else None,
            "robot": list(w.robot.pose),
            **w.ground_truth(),
        }

    def close(self) -> None:
        self.ros.close()


def run_simulator(options: SimOptions, as_json: bool = False) -> int:
    """The CLI's body: serve the world until done, print the summary; exit code 0."""
    from plansys.ros2.runtime import require_rclpy

    require_rclpy()
    node = SimulatorNode(options)
    stop = threading.Event()
    # Ctrl-C and SIGTERM only ask the loop to stop (it looks between steps): an exception
    # raised inside rclpy's C++ executor, where the loop waits, could surface anywhere
    previous = {sig: signal.signal(sig, lambda *_: stop.set()) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        ns = node.ros.namespace or "/"
        print(
            f"plansys sim: serving the approach world on ROS 2 (namespace {ns}, real-time factor "
            f"{options.real_time_factor:g}, person yaw {options.person_yaw:.3f} rad); Ctrl-C stops",
            file=sys.stderr,
            flush=True,
        )
        summary = node.run(stop)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        node.close()
    if as_json:
        print(json.dumps(summary), flush=True)
    else:
        s = summary
        print(
            f"simulated {s['sim_time_s']:.1f} s in {s['wall_time_s']:.1f} wall s "
            f"(x{s['achieved_real_time_factor'] or 0:.2f}); steps {s['steps']}, late {s['late_steps']}, "
            f"max lag {s['max_lag_s'] * 1000:.1f} ms, slipped {s['slipped_s']:.2f} s; cmd_vel {s['commands']} "
            f"(stale control steps {s['stale_steps']} of {s['driven_steps']}, timeouts {s['timeouts']}); "
            f"CPU {100 * (s['cpu_share'] or 0):.1f} % (scan {100 * (s['scan_cpu_share'] or 0):.1f} %); "
            f"collisions {s['collisions']}",
            flush=True,
        )
    return 0
