"""The attach protocol: what readers ask a served mission, and what it answers.

Why pydantic for the requests and plain JSON for the answers: a request is untrusted input
to the mission (anyone on loopback, any fleet member its access control lets through), so
it is validated whole before anything reads it, and refused (counted, see
:class:`~plansys.remote.refusals.Refusals`) otherwise; an answer comes from the mission the
reader chose to attach to, and is checked where it is used (:mod:`plansys.service.client`).

Keys (:class:`~plansys.remote.keys.Keys`): the mission announces itself on
``NS/alive/mission/MID``, publishes its batches on ``NS/mission/MID/changes``, and answers
``NS/mission/MID/snapshot/RID`` and ``NS/mission/MID/command/RID``, where ``RID`` is the
asking reader's id (``OWNER/RUN``: its fleet member, ``local`` without a fleet).

=================== ===============================================================
request             answer
=================== ===============================================================
SnapshotRequest     ``{"protocol", "mission", "seq", "domain", "problem", "kb",
                    "records", "rows", "started", "now", "end", "writes", ...}``:
                    the mission's texts as it started, its state as of batch ``seq``
SnapshotRequest     ``{"protocol", "seq"}``: a sample taken and published now, the
(``sync``)          batch number the stream is at after it
CommandRequest      ``{"protocol", "ok", "out", "error", "column", "seq"}``: the answer
                    and the batch after which its change is in the stream
=================== ===============================================================

A batch (on ``changes``): ``{"seq", "now", "started"?, "new"?, "rows"?, "end"?, "kb"?,
"graph"?, "world"?}`` (see :class:`~plansys.service.feed.ServiceFeed`; the last two, and the
snapshot's ``graphs``, ``scene`` and ``world``: :mod:`plansys.service.views`). Batches and answers longer than
:data:`PACK_ABOVE` bytes travel compressed (:func:`pack`: a zero byte, the batch's number in
8 bytes, zlib level 1): the mission sends each batch once per reader, and a plan's first
batch (a thousand actions: 55 kB of JSON, 7 kB packed) is most of what readers cost it.
"""

from __future__ import annotations

import json
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

__all__ = [
    "PROTOCOL",
    "SnapshotRequest",
    "CommandRequest",
    "parse_request",
    "Refused",
    "dumps",
    "pack",
    "unpack",
    "MAX_LINE",
]

PROTOCOL = 1
MAX_LINE = 100_000
"""The longest command line a mission accepts (a goal of thousands of conjuncts fits)."""


class Refused(Exception):
    """A request that is not one (the message says why)."""


class _Request(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    protocol: int
    mission: str = Field(max_length=200)


class SnapshotRequest(_Request):
    kind: Literal["snapshot"] = "snapshot"
    views: bool = False
    """The reader draws plan graphs and the world (``plansys view --attach``): the mission
    makes them from now on, while it stays attached (:mod:`plansys.service.views`)."""
    follow: bool = True
    """The reader follows the change stream (a monitor, a viewer, a client that subscribes):
    the mission samples it while such a reader is attached. An attached shell does not: it
    asks a ``sync`` before each command instead, and costs the mission nothing at its prompt."""
    sync: bool = False
    """Not a snapshot: the mission takes a sample (unless its last one is less than a
    sampling period old), publishes it when something changed and answers only the batch
    number ``{"protocol", "seq"}``; the reader's copy is current once it has that batch
    (:meth:`~plansys.service.client.MissionClient.refresh`)."""


class CommandRequest(_Request):
    kind: Literal["command"] = "command"
    line: str = Field(max_length=MAX_LINE)


def parse_request(payload: bytes | None, model: type[_Request]) -> Any:
    """The request in ``payload`` or :class:`Refused` (not JSON, another protocol, other
    fields, too long)."""
    if payload is None:
        raise Refused("no payload")
    try:
        data = json.loads(payload)
    except (ValueError, UnicodeDecodeError) as exc:
        raise Refused(f"not JSON ({exc})") from None
    if not isinstance(data, dict):
        raise Refused(f"not a JSON object but {type(data).__name__}")
    if data.get("protocol") != PROTOCOL:
        raise Refused(f"protocol {data.get('protocol')!r}; this mission speaks protocol {PROTOCOL}")
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(x) for x in first.get("loc", ())) or "request"
        raise Refused(f"{where}: {first.get('msg', 'invalid')}") from None


PACK_ABOVE = 2048
MAX_UNPACKED = 256 * 1024 * 1024
"""The largest answer a reader unpacks (a 10,000-fact snapshot is about 1 MB)."""


def dumps(obj: Any) -> bytes:
    """JSON bytes of an answer or a batch."""
    from plansys.compact_json import dumps as text

    return text(obj).encode("utf-8")


def pack(obj: dict) -> bytes:
    """What the mission sends: the JSON of ``obj``, compressed when it is long (module
    docstring); a batch's ``seq`` stays readable without unpacking."""
    data = dumps(obj)
    if len(data) <= PACK_ABOVE:
        return data
    import zlib

    seq = obj.get("seq", 0)
    return (
        b"\x00"
        + int(seq if isinstance(seq, int) and seq >= 0 else 0).to_bytes(8, "big")
        + zlib.compress(data, 1)
    )


def packed_seq(raw: bytes) -> int | None:
    """The batch number of a packed batch (None: not packed)."""
    if raw[:1] != b"\x00" or len(raw) < 9:
        return None
    return int.from_bytes(raw[1:9], "big")


def unpack(raw: bytes) -> bytes:
    """The JSON bytes of what :func:`pack` made (ValueError when it does not unpack)."""
    if raw[:1] != b"\x00":
        return raw
    import zlib

    d = zlib.decompressobj()
    try:
        out = d.decompress(raw[9:], MAX_UNPACKED)
    except zlib.error as exc:
        raise ValueError(f"a packed answer that does not unpack: {exc}") from None
    if d.unconsumed_tail:
        raise ValueError("a packed answer larger than this reader takes")
    return out
