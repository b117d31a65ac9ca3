"""Zenoh sessions with plansys's safe defaults, and the key expressions of the protocol.

Why defaults here and not in each command: every process of a mission (``plansys run
--remote``, ``plansys performer``, ``plansys performers``, a skill embedding
:func:`~plansys.remote.performer.serve`) must agree on them, and the safe ones are not
Zenoh's: multicast scouting is OFF (peers find each other only through explicit
endpoints or a config file), the link lease is 0.8 s (a cut link is noticed within 1 s,
Zenoh's default is 10 s), and a process that names no ``--listen`` endpoint listens on an
ephemeral *loopback* port only, so peers on one machine still form a full mesh through
Zenoh's gossip (peers do not route for each other) without opening a port to the network.

A Zenoh JSON5 file (``--config FILE``) is loaded first and can enable anything Zenoh offers
(routers, TLS, access control, multicast); our defaults only fill what it does not mention
(a file that mentions ``multicast`` / ``lease`` / ``listen`` decides those itself).
"""

from __future__ import annotations

import json
import re
import threading
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from plansys.errors import ConfigError

__all__ = [
    "SessionSettings",
    "Keys",
    "open_session",
    "check_id",
    "undeclare_all",
    "Publishers",
    "add_session_options",
    "DEFAULT_NAMESPACE",
    "LEASE_MS",
]

DEFAULT_NAMESPACE = "plansys"
LEASE_MS = 800
_ID = re.compile(r"^[A-Za-z0-9_.\-]+$")
_ENDPOINT = re.compile(r"^[a-z0-9]+/.+$")


def add_session_options(group: Any, listen: bool = True) -> None:
    """``--connect/--listen/--config/--namespace`` on an argparse group: every remote command
    reads them into :class:`SessionSettings`, so they are spelled once."""
    group.add_argument(
        "--connect",
        action="append",
        default=[],
        metavar="EP",
        help="endpoint to connect to, e.g. tcp/127.0.0.1:7447",
    )
    if listen:
        group.add_argument(
            "--listen",
            action="append",
            default=[],
            metavar="EP",
            help="endpoint to listen on (default: an ephemeral loopback port)",
        )
    group.add_argument("--config", metavar="FILE", help="Zenoh JSON5 configuration file")
    group.add_argument(
        "--namespace",
        default=DEFAULT_NAMESPACE,
        metavar="NS",
        help=f"key-expression prefix (default {DEFAULT_NAMESPACE})",
    )


def check_id(value: str, what: str = "performer id") -> str:
    """A name usable as one key-expression chunk (letters, digits, ``_ . -``)."""
    if not value or not _ID.match(value):
        raise ConfigError(
            f"bad {what} {value!r}: use letters, digits, '_', '.' or '-' (it becomes part of Zenoh key expressions)"
        )
    return value


def check_namespace(ns: str) -> str:
    chunks = ns.split("/")
    if not ns or any(not c or not _ID.match(c) for c in chunks):
        raise ConfigError(
            f"bad --namespace {ns!r}: chunks of letters, digits, '_', '.' or '-' separated by '/'"
        )
    return ns


@dataclass(slots=True)
class SessionSettings:
    """Where a process finds its peers. Every field maps to a command-line option."""

    connect: list[str] = field(default_factory=list)
    listen: list[str] = field(default_factory=list)
    config_file: str | None = None
    namespace: str = DEFAULT_NAMESPACE
    mode: str = "peer"

    @classmethod
    def from_args(cls, args: Any, mode: str = "peer") -> SessionSettings:
        """From argparse options ``--connect/--listen/--config/--namespace``."""
        return cls(
            connect=list(getattr(args, "connect", None) or []),
            listen=list(getattr(args, "listen", None) or []),
            config_file=getattr(args, "config", None),
            namespace=getattr(args, "namespace", None) or DEFAULT_NAMESPACE,
            mode=mode,
        )

    def keys(self) -> Keys:
        return Keys(check_namespace(self.namespace))

    def zenoh_config(self) -> Any:
        """The :class:`zenoh.Config` (see the module docstring for the defaults)."""
        import zenoh

        for ep in [*self.connect, *self.listen]:
            if not _ENDPOINT.match(ep):
                raise ConfigError(f"bad Zenoh endpoint {ep!r}; expected e.g. tcp/127.0.0.1:7447")
        text = ""
        if self.config_file:
            path = Path(self.config_file)
            try:
                text = path.read_text(encoding="utf-8")
                conf = zenoh.Config.from_file(str(path))
            except OSError as exc:
                raise ConfigError(
                    f"{self.config_file}: cannot read the Zenoh config: {exc.strerror}"
                ) from None
            except Exception as exc:  # zenoh.ZError: JSON5 syntax, unknown key, bad value
                raise ConfigError(f"{self.config_file}: not a valid Zenoh JSON5 config: {exc}") from None
        else:
            conf = zenoh.Config()
        try:
            if '"mode"' not in text and "mode:" not in text:
                conf.insert_json5("mode", json.dumps(self.mode))
            if "multicast" not in text:
                conf.insert_json5("scouting/multicast/enabled", "false")
            if "lease" not in text:
                conf.insert_json5("transport/link/tx/lease", str(LEASE_MS))
            if "retry" not in text:  # reconnect to a restarted peer quickly
                conf.insert_json5(
                    "connect/retry",
                    '{"period_init_ms": 100, "period_max_ms": 1000, "period_increase_factor": 2}',
                )
            if self.connect:
                conf.insert_json5("connect/endpoints", json.dumps(self.connect))
            if self.listen:
                conf.insert_json5("listen/endpoints", json.dumps(self.listen))
            elif "listen" not in text and self.mode == "peer":
                conf.insert_json5("listen/endpoints", json.dumps(["tcp/127.0.0.1:0"]))
            elif self.mode == "client":
                conf.insert_json5("listen/endpoints", "[]")
        except Exception as exc:
            raise ConfigError(f"cannot apply the Zenoh settings: {exc}") from None
        return conf


def open_session(settings: SessionSettings) -> Any:
    """Open a Zenoh session (a clear :class:`ConfigError` instead of a Zenoh exception)."""
    import zenoh

    conf = settings.zenoh_config()
    try:
        return zenoh.open(conf)
    except Exception as exc:
        where = ", ".join(settings.listen) or "an ephemeral loopback port"
        raise ConfigError(f"cannot open the Zenoh session (listening on {where}): {exc}") from None


class Keys:
    """Key expressions of the protocol, all under ``namespace``::

    NS/alive/performer/PID/ACTION[/ARG...]   liveliness token per offered action
                                             (specialized arguments; '_' = any value)
    NS/alive/client/CID                      liveliness of an executor (run) process
    NS/performer/PID/{info,bid,report}       queryables of a performer
    NS/performer/PID/{start,cancel}          commands to a performer
    NS/client/CID/feedback                   feedback and results back to the executor
    NS/client/CID/mission                    queryable: the mission (PDDL, world settings)
    """

    ANY = "_"

    def __init__(self, namespace: str = DEFAULT_NAMESPACE) -> None:
        self.ns = namespace

    def offer(self, pid: str, action: str, specialized: tuple[str | None, ...]) -> str:
        parts = [self.ns, "alive", "performer", pid, action, *[s if s else self.ANY for s in specialized]]
        return "/".join(parts)

    def offers(self, pid: str = "*") -> str:
        return f"{self.ns}/alive/performer/{pid}/**"

    def parse_offer(self, key: str) -> tuple[str, str, tuple[str | None, ...]] | None:
        """``(performer, action, specialized_arguments)`` of a token key, or None."""
        prefix = f"{self.ns}/alive/performer/"
        if not key.startswith(prefix):
            return None
        parts = key[len(prefix) :].split("/")
        if len(parts) < 2:
            return None
        return parts[0], parts[1], tuple(None if p == self.ANY else p for p in parts[2:])

    def client_alive(self, cid: str = "*") -> str:
        return f"{self.ns}/alive/client/{cid}"

    def performer(self, pid: str, what: str) -> str:
        return f"{self.ns}/performer/{pid}/{what}"

    def client(self, cid: str, what: str) -> str:
        return f"{self.ns}/client/{cid}/{what}"


def undeclare_all(entities: Iterable[Any]) -> None:
    """Undeclare each Zenoh entity (token, queryable, subscriber, publisher), going on past
    the ones that raise: at close the session may already be closed, or a publisher be in
    use by a late put on another thread (the session closes it then)."""
    for entity in entities:
        try:
            entity.undeclare()
        except Exception:
            pass


class Publishers:
    """One Zenoh publisher per key expression, declared on first use and reused: a process
    sends many messages to few keys, and a fresh publisher per message would re-announce
    the key each time. Thread-safe; :meth:`close` undeclares them all."""

    def __init__(self, session: Any) -> None:
        self._session = session
        self._lock = threading.Lock()
        self._by_key: dict[str, Any] = {}

    def put(self, key: str, payload: bytes) -> None:
        with self._lock:
            pub = self._by_key.get(key)
            if pub is None:
                pub = self._by_key[key] = self._session.declare_publisher(key)
            pub.put(payload)

    def close(self) -> None:
        with self._lock:
            pubs, self._by_key = list(self._by_key.values()), {}
        undeclare_all(pubs)


def answering(handler: Any) -> Any:
    """Wrap a queryable callback: an exception becomes an error reply (never a crash of the
    Zenoh thread), and the query is always finalised at once (``drop()``), so the asking
    side's ``get`` returns as soon as the answer is there instead of at its timeout."""
    import functools
    import logging

    @functools.wraps(handler)
    def wrapped(self: Any, query: Any) -> None:
        try:
            handler(self, query)
        except Exception as exc:
            logging.getLogger("plansys.remote").exception("queryable %s failed", handler.__name__)
            try:
                query.reply_err(f"{type(exc).__name__}: {exc}".encode())
            except Exception:
                pass
        finally:
            query.drop()

    return wrapped
