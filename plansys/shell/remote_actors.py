"""``--connect EP``: remote performers in ``check actors`` (and ``run``), through ``plansys.remote``.

Why an adapter here: the shell must not import zenoh, and ``plansys.remote`` must not
need to know the shell. When the remote package offers ``attach_shell(session, endpoint)``
the shell calls it and the package does what it wants (actors source, registry hooks);
otherwise this module registers an actors source over its public
``list_performers(SessionSettings(connect=[EP]))``, mapping each offered action of each
live performer to an :class:`~plansys.shell.actors.Actor`.
"""

from __future__ import annotations

from typing import Any

from plansys.shell.actors import Actor, register_actors_source

__all__ = ["connect"]


def connect(session: Any, endpoint: str) -> None:
    from plansys.errors import ConfigError

    try:
        import plansys.remote as remote
    except ImportError:
        raise ConfigError("--connect needs the plansys.remote package, which is not installed") from None
    session.remote_endpoint = endpoint  # 'run' dispatches there (plansys.shell.remote_run)
    attach = getattr(remote, "attach_shell", None)
    if callable(attach):
        attach(session, endpoint)
        return
    try:
        settings = remote.SessionSettings(connect=[endpoint], mode="client")
        lister = remote.list_performers
    except AttributeError as exc:
        raise ConfigError(f"this plansys.remote cannot list performers ({exc}); cannot --connect") from None
    register_actors_source(_source(lister, settings, endpoint))


def _source(lister: Any, settings: Any, endpoint: str):
    def remote_performers(session: Any) -> list[Actor]:
        out: list[Actor] = []
        for info in lister(settings):
            busy = {r.action for r in getattr(info, "running", ())}
            reachable = getattr(info, "reachable", True)
            for offer in info.actions:
                state = "NOT READY" if not reachable else ("RUNNING" if offer.action in busy else "READY")
                name = f"{info.id}/{offer.executor or offer.action}"
                out.append(Actor(offer.action, name, state, endpoint, tuple(offer.specialized_arguments)))
        return out

    remote_performers.__name__ = f"remote performers at {endpoint}"
    return remote_performers
