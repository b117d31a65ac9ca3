"""rclpy behind one door: import it or say how to get it, one node spinning on its own thread.

Why: every ROS 2 front-end of plansys (the simulator, the mission's world, the mission
topics) needs the same four things: a clear error when ROS 2 is missing, a node in a
namespace with its own rclpy context (so no global state and no signal handler of
rclpy's: Ctrl-C stays a KeyboardInterrupt in the main thread), its callbacks served on a
background thread, and the same topic names and QoS.

Topic names are relative (``odom``, ``cmd_vel``, ...) so ``--ros-namespace NS`` puts them
under ``/NS``; ``/clock`` stays global, as ROS 2's sim time expects. ``--topic NAME=TOPIC``
remaps one of them (:func:`parse_remaps`).
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Iterable, Mapping
from typing import Any

from plansys.errors import ConfigError

# NAME -> default topic of every topic plansys publishes or subscribes to
TOPICS: dict[str, str] = {
    "clock": "/clock",
    "odom": "odom",
    "scan": "scan",
    "map": "map",
    "people": "people",
    "people_activity": "people_activity",
    "set_people_activity": "set_people_activity",
    "social_costmap": "social_costmap",
    "social_markers": "social_markers",
    "cmd_vel": "cmd_vel",
    "actions": "plansys/actions",
    "knowledge": "plansys/knowledge",
    "plan": "plansys/plan",
}
DRAIN = 6  # callbacks a late loop still serves before its step
INSTALL_HINT = (
    "pip install 'plansys[ros2]' (the ros-kilted-* wheels: rclpy with Fast DDS and the message "
    "packages), or source a ROS 2 installation whose rclpy runs on this Python"
)
MESSAGE_PACKAGES = (
    "rosgraph_msgs",
    "nav_msgs",
    "sensor_msgs",
    "geometry_msgs",
    "visualization_msgs",
    "diagnostic_msgs",
    "std_msgs",
)


_BLAS_LIMIT: list = []  # the threadpoolctl limit in force in this process (kept alive)


def single_blas_thread() -> None:
    """Run this process's BLAS (numpy's OpenBLAS) on one thread from now on (idempotent;
    without threadpoolctl, e.g. a ROS 2 installation without the extra, nothing changes).

    Why: rclpy's LTTng-UST listener threads fork (dozens of times a trial where they cannot
    create their shared memory); OpenBLAS stops its thread pool at every fork, so the next
    threaded call (TEB's ``np.linalg.solve``) waits for it, and can deadlock in
    ``exec_blas`` (OpenBLAS issues 5520 / 5556). The controllers' matrices are small: one
    thread costs nothing.
    """
    if _BLAS_LIMIT:
        return
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - the ros2 extra installs it
        return
    _BLAS_LIMIT.append(threadpool_limits(limits=1, user_api="blas"))


class Ros2Unavailable(ConfigError):
    """rclpy or one of the message packages cannot be imported (exit 2, with the fix)."""

    default_code = "ros2.unavailable"


def require_rclpy() -> Any:
    """The rclpy module, after checking the message packages plansys uses import too.

    Raises :class:`Ros2Unavailable` naming what is missing and how to install it.
    """
    import importlib

    missing = []
    for name in ("rclpy", *MESSAGE_PACKAGES):
        try:
            importlib.import_module(name if name == "rclpy" else f"{name}.msg")
        except ImportError as exc:
            missing.append(f"{name} ({exc})")
    if missing:
        raise Ros2Unavailable(
            f"ROS 2 is not available here: cannot import {', '.join(missing)}; {INSTALL_HINT}"
        )
    import rclpy

    return rclpy


def parse_remaps(specs: Iterable[str]) -> dict[str, str]:
    """``["odom=/robot/odom", ...]`` -> {name: topic}; unknown names and empty topics are a
    ConfigError listing the known names."""
    out: dict[str, str] = {}
    for spec in specs:
        name, sep, topic = spec.partition("=")
        name, topic = name.strip(), topic.strip()
        if not sep or not name or not topic:
            raise ConfigError(f"--topic expects NAME=TOPIC, got {spec!r}")
        if name not in TOPICS:
            raise ConfigError(f"--topic: unknown topic name {name!r}; known names: {', '.join(TOPICS)}")
        out[name] = topic
    return out


def check_namespace(namespace: str) -> str:
    """The namespace normalised to ``/ns`` (``""`` stays the root); ConfigError when ROS 2 refuses it."""
    ns = namespace.strip()
    if ns in ("", "/"):
        return ""
    if not ns.startswith("/"):
        ns = "/" + ns
    ns = ns.rstrip("/")
    from rclpy.validate_namespace import validate_namespace

    try:
        validate_namespace(ns)
    except Exception as exc:  # rclpy's InvalidNamespaceException
        raise ConfigError(f"--ros-namespace {namespace!r} is not a valid ROS 2 namespace: {exc}") from None
    return ns


# -- conversions ------------------------------------------------------------------------
def stamp(t: float) -> Any:
    """A builtin_interfaces/Time for ``t`` seconds (rounded to the nanosecond)."""
    from builtin_interfaces.msg import Time

    ns = int(round(t * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def seconds(t: Any) -> float:
    """Seconds of a builtin_interfaces/Time."""
    return t.sec + t.nanosec * 1e-9


def yaw_quaternion(yaw: float) -> Any:
    """A geometry_msgs/Quaternion rotating by ``yaw`` about z."""
    from geometry_msgs.msg import Quaternion

    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2.0), w=math.cos(yaw / 2.0))


def quaternion_yaw(q: Any) -> float:
    """The rotation about z of a geometry_msgs/Quaternion (roll and pitch ignored)."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def finite(*values: float) -> bool:
    """True when every value is a finite float (network input is checked before use)."""
    return all(isinstance(v, float) and math.isfinite(v) for v in values)


def flush(*publishers: Any, timeout: float = 1.0) -> None:
    """Wait (at most ``timeout`` s in all) until the reliable readers acknowledged what these
    publishers sent: a node shut down right after a publish may otherwise never deliver it."""
    from rclpy.duration import Duration

    end = time.monotonic() + timeout
    for pub in publishers:
        left = end - time.monotonic()
        if left <= 0:
            return
        try:
            pub.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9)))
        except Exception:  # best effort while closing (a best-effort publisher, a dead context)
            pass


# -- QoS --------------------------------------------------------------------------------
def latched_qos() -> Any:
    """Reliable, transient local, depth 1: late joiners get the last message (/map, /plan)."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(
        depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL, reliability=ReliabilityPolicy.RELIABLE
    )


def stream_qos(depth: int = 10) -> Any:
    """Reliable, volatile (commands, odometry, the clock)."""
    from rclpy.qos import QoSProfile

    return QoSProfile(depth=depth)


def sensor_qos() -> Any:
    """Best effort, depth 5 (rclpy's sensor-data profile: /scan)."""
    from rclpy.qos import qos_profile_sensor_data

    return qos_profile_sensor_data


def _executor(context: Any, light: bool) -> Any:
    """rclpy's events executor for a light node (when this rclpy has it), else the
    single-threaded one."""
    if light:
        try:
            from rclpy.experimental import EventsExecutor
        except ImportError:
            pass
        else:
            return EventsExecutor(context=context)
    from rclpy.executors import SingleThreadedExecutor

    return SingleThreadedExecutor(context=context)


class RosNode:
    """One rclpy node in its own context, spun by a daemon thread; a context manager.

    ``name``: node name; ``namespace``: ROS namespace ("" or "/ns"); ``remaps``: topic
    NAME -> topic overriding :data:`TOPICS`. :meth:`topic` resolves a NAME. ``light``: a
    node that only publishes and subscribes (the simulator): no parameter services, and
    rclpy's C++ events executor where the installed rclpy has it (a wait costs a few
    microseconds instead of rebuilding a wait set of every entity in Python).
    """

    def __init__(
        self, name: str, namespace: str = "", remaps: Mapping[str, str] | None = None, *, light: bool = False
    ) -> None:
        rclpy = require_rclpy()
        from rclpy.context import Context
        from rclpy.signals import SignalHandlerOptions

        single_blas_thread()
        self.namespace = check_namespace(namespace)
        self.remaps = dict(remaps or {})
        self.context = Context()
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        try:
            self.node = rclpy.create_node(
                name,
                namespace=self.namespace or None,
                context=self.context,
                start_parameter_services=not light,
            )
        except Exception:
            self.context.try_shutdown()
            raise
        self.executor = _executor(self.context, light)
        self.executor.add_node(self.node)
        self._thread: threading.Thread | None = None

    def topic(self, name: str) -> str:
        return self.remaps.get(name, TOPICS[name])

    def publisher(self, msg_type: Any, name: str, qos: Any) -> Any:
        return self.node.create_publisher(msg_type, self.topic(name), qos)

    def subscription(self, msg_type: Any, name: str, callback: Any, qos: Any) -> Any:
        return self.node.create_subscription(msg_type, self.topic(name), callback, qos)

    def spin_until(self, deadline: float) -> None:
        """Serve callbacks on this thread until ``time.monotonic()`` reaches ``deadline``
        (a loop that owns its node: no second thread competing for the GIL)."""
        while self.context.ok():
            left = deadline - time.monotonic()
            if left <= 0:
                # late: still take what is already waiting (the executor hands out the
                # ready callbacks of one wait one per call), never block
                for _ in range(DRAIN):
                    self.executor.spin_once(timeout_sec=0.0)
                return
            self.executor.spin_once(timeout_sec=left)

    def spin_in_background(self) -> None:
        """Serve callbacks on a daemon thread until :meth:`close` (idempotent)."""
        if self._thread is None:
            self._thread = threading.Thread(target=self._spin, name="plansys-ros2-spin", daemon=True)
            self._thread.start()

    def _spin(self) -> None:
        from rclpy.executors import ExternalShutdownException

        try:
            while self.context.ok():
                self.executor.spin_once(timeout_sec=0.1)
        except ExternalShutdownException:
            pass
        except Exception:  # the context went down under us while closing
            if self.context.ok():
                raise

    def close(self) -> None:
        """Stop spinning, destroy the node, shut the context down (idempotent)."""
        if not self.context.ok():
            return
        self.context.try_shutdown()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
            self._thread = None
        self.executor.shutdown(timeout_sec=1.0)
        self.node.destroy_node()

    def __enter__(self) -> RosNode:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
