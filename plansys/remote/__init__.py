"""plansys.remote: action performers in other processes and machines, over Zenoh.

Public API (import-light: submodules, pydantic and zenoh load on first attribute access)::

    from plansys.remote import (serve, Performer, RemoteFleet, list_performers,
                                SessionSettings, PerformerInfo)

    # performer side (a skill process): serve executor classes for remote dispatch
    performer = serve([ApproachExecutor, ReturnExecutor], settings=SessionSettings(connect=[ep]))
    performer.wait()                       # until close() / SIGTERM

    # executor side: proxies registered in an ExecutorRegistry, transport-unaware engine
    fleet = RemoteFleet(SessionSettings(listen=[ep]), clock=RealClock())
    fleet.attach(registry)                 # bindings appear as performers are discovered
    fleet.wait_for(["approach", "return"], timeout=5.0)
    ex = Executor(de, pe, plan, registry, fleet.clock, ...)

    list_performers(SessionSettings(connect=[ep])) -> list[PerformerInfo]

Wire: key expressions under one namespace (default ``plansys``), JSON payloads validated by
the pydantic models of :mod:`plansys.remote.messages` (protocol version field; a malformed
or wrong-version message is logged and refused). Liveness: one Zenoh liveliness token per
action a performer offers; a performer that vanishes is noticed when its tokens disappear
(SIGKILL: tens of milliseconds; a cut link: within the 0.8 s lease). See docs/remote.md.
"""

from __future__ import annotations

from plansys._lazy import lazy_getattr

_WHERE = {
    "SessionSettings": "session",
    "open_session": "session",
    "Performer": "performer",
    "serve": "performer",
    "RemoteFleet": "fleet",
    "RemoteActionExecutor": "fleet",
    "list_performers": "discovery",
    "PerformerInfo": "messages",
    "PROTOCOL_VERSION": "messages",
    "SimulatedExecutor": "simulated",
}

__all__ = sorted(_WHERE)

__getattr__ = lazy_getattr(__name__, _WHERE, globals())


def __dir__() -> list[str]:
    return sorted(list(globals()) + __all__)
