"""Warm planner worker processes with real, enforced timeouts.

Why processes: importing unified-planning costs ~1.4 s, so a worker imports it once and
serves many solves; and some engines ignore ``timeout=`` (tamer can run for minutes) or
leave children behind (aries starts an ``up-aries serve`` gRPC child that survives its
parent). A timeout therefore kills the worker's whole *process group*: every worker is
started with ``start_new_session=True`` so it leads its own group, and on expiry plansys
sends ``SIGKILL`` to the group (and to any descendant that moved to another group), then
starts a fresh worker in the background. plansys itself never waits longer than the
deadline.

Protocol: length-prefixed pickles over the worker's stdin / stdout. The worker moves its
own ``sys.stdout`` to stderr so engine banners cannot corrupt the channel. A solve
request carries the models' content digest (``key``, see
:func:`plansys.planner.engines.model_key`); the pickled models (``model``) go along only
when the worker answers ``{"need_model": True}`` (its cache of prepared models missed),
so a repeated solve transfers and unpickles nothing but the request
(:meth:`Worker.solve`).

Run as ``python -m plansys.planner.worker`` (done by :class:`Worker`).
"""

from __future__ import annotations

import os
import pickle
import select
import signal
import struct
import subprocess
import sys
import threading
import time
from dataclasses import replace
from typing import Any

from plansys.planner.outcome import Outcome

_HDR = struct.Struct("!I")


class WorkerDied(Exception):
    """The worker process exited or sent something unreadable."""


# ---------------------------------------------------------------------------
# Parent side
# ---------------------------------------------------------------------------
MEMORY_ENV = "PLANSYS_WORKER_MEMORY_MB"


class Worker:
    """One warm worker process; not thread-safe (a :class:`WorkerPool` hands it out).

    ``memory_limit_mb``: the worker's address-space limit (RLIMIT_AS, inherited by the
    engines' children): an engine that allocates past it fails inside the worker, which
    reports ``memout`` instead of taking the machine's memory. An engine that dies of it
    (glibc's "cannot allocate memory" abort, a C++ ``bad_alloc``, Rust's "memory
    allocation failed") takes the worker with it; :meth:`solve` then reads why in the
    worker's stderr (a private temporary file, emptied at each request) and answers
    ``memout`` as well."""

    def __init__(self, memory_limit_mb: int | None = None) -> None:
        import tempfile

        env = dict(os.environ)
        env.setdefault("PYTHONWARNINGS", "ignore")
        self.memory_limit_mb = int(memory_limit_mb) if memory_limit_mb else None
        if self.memory_limit_mb:
            env[MEMORY_ENV] = str(self.memory_limit_mb)
        self._stderr = tempfile.TemporaryFile(prefix="plansys-worker-")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "plansys.planner.worker"],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=self._stderr,
            start_new_session=True,  # own process group: a timeout kills engines' children too
            close_fds=True,
            env=env,
        )
        self.pid = self.proc.pid
        self.ready = False
        self._buf = b""

    # -- framing ---------------------------------------------------------------
    def _send(self, obj: Any) -> None:
        data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
        assert self.proc.stdin is not None
        try:
            self.proc.stdin.write(_HDR.pack(len(data)) + data)
            self.proc.stdin.flush()
        except (BrokenPipeError, OSError) as exc:
            raise WorkerDied(f"worker {self.pid} is gone: {exc}") from None

    def _recv(self, deadline: float | None) -> Any:
        """One message, or ``TimeoutError`` at ``deadline`` (monotonic seconds)."""
        assert self.proc.stdout is not None
        try:
            fd = self.proc.stdout.fileno()
        except ValueError:
            raise WorkerDied(f"worker {self.pid} was stopped") from None
        need = None
        while True:
            if need is None and len(self._buf) >= _HDR.size:
                need = _HDR.unpack(self._buf[: _HDR.size])[0]
            if need is not None and len(self._buf) >= _HDR.size + need:
                data = self._buf[_HDR.size : _HDR.size + need]
                self._buf = self._buf[_HDR.size + need :]
                try:
                    return pickle.loads(data)
                except Exception as exc:
                    raise WorkerDied(f"worker {self.pid} sent an unreadable reply: {exc}") from None
            remaining = None if deadline is None else deadline - time.monotonic()
            if remaining is not None and remaining <= 0:
                raise TimeoutError
            try:
                r, _, _ = select.select([fd], [], [], remaining)
                chunk = os.read(fd, 1 << 20) if r else None
            except (OSError, ValueError) as exc:  # killed (pipe closed) from another thread
                raise WorkerDied(f"worker {self.pid} was stopped: {exc!r}") from None
            if chunk is None:
                raise TimeoutError
            if not chunk:
                raise WorkerDied(f"worker {self.pid} exited (code {self.proc.poll()})")
            self._buf += chunk

    def wait_ready(self, deadline: float | None) -> None:
        if not self.ready:
            msg = self._recv(deadline)
            if not (isinstance(msg, dict) and msg.get("ready")):
                raise WorkerDied(f"worker {self.pid} did not start: {msg!r}")
            self.ready = True

    def call(self, request: dict, deadline: float | None) -> dict:
        """Send a request and wait for its reply until ``deadline``.

        Raises ``TimeoutError`` (the caller must :meth:`kill` the worker) or
        :class:`WorkerDied`.
        """
        self.wait_ready(deadline)
        self._send(request)
        return self._recv(deadline)

    def solve(self, key: bytes, blob: bytes, request: dict, deadline: float | None) -> Outcome:
        """A solve request by content digest; sends the pickled models only on a cache miss.
        Returns the engine's :class:`~plansys.planner.outcome.Outcome`.

        A worker that died of its memory limit, or that the kernel's out-of-memory killer
        ended (SIGKILL while the kernel's ``oom_kill`` count went up), is a ``memout`` reply
        (the caller still finds it dead and replaces it); any other death raises
        :class:`WorkerDied`."""
        oom_before = kernel_oom_kills()
        try:
            reply = self.call(dict(request, op="solve", key=key), deadline)
            if isinstance(reply, dict) and reply.get("need_model"):
                reply = self.call(dict(request, op="solve", key=key, model=blob), deadline)
        except WorkerDied as exc:
            try:
                self.proc.wait(timeout=1.0)  # its stderr is complete, and its exit known, once it is gone
            except subprocess.TimeoutExpired:
                pass
            engine = request.get("engine", "the engine")
            why = out_of_memory_sign(self.stderr_tail()) if self.memory_limit_mb else None
            if why is not None:
                return memout_reply(engine, self.memory_limit_mb, f"{why}; {exc}")
            if self.proc.returncode == -signal.SIGKILL and oom_killed(oom_before):
                return machine_memout_reply(engine, f"its worker process {self.pid} (SIGKILL)")
            raise
        return reply

    def stderr_tail(self, size: int = 8192) -> str:
        """The end of what the worker (and the engines it started) wrote to stderr."""
        try:
            fd = self._stderr.fileno()
            end = os.fstat(fd).st_size
            return os.pread(fd, size, max(0, end - size)).decode("utf-8", "replace")
        except (OSError, ValueError):
            return ""

    def alive(self) -> bool:
        return self.proc.poll() is None

    def kill(self) -> None:
        """Kill the worker's whole process group and any descendant that left it."""
        import psutil

        try:
            descendants = psutil.Process(self.pid).children(recursive=True)
        except psutil.Error:
            descendants = []
        try:
            os.killpg(self.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
        for d in descendants:
            try:
                d.kill()
            except Exception:
                pass
        for stream in (self.proc.stdin, self.proc.stdout, self._stderr):
            try:
                if stream:
                    stream.close()
            except OSError:
                pass
        try:
            self.proc.wait(timeout=5)
        except subprocess.TimeoutExpired:  # pragma: no cover - SIGKILL does not fail
            pass
        # no wait on the descendants: SIGKILL cannot be ignored, and orphans are reaped by
        # init whenever it gets to it (waiting for that can take a second in containers)

    def close(self) -> None:
        """Polite stop when idle (EOF on stdin), falling back to a group kill."""
        if self.alive():
            try:
                assert self.proc.stdin is not None
                self.proc.stdin.close()
                self.proc.wait(timeout=0.2)
            except Exception:
                pass
        self.kill()


class WorkerPool:
    """A fixed number of warm workers; ``acquire`` / ``release``; killed ones are replaced."""

    def __init__(self, size: int = 2, memory_limit_mb: int | None = None) -> None:
        self.size = max(1, int(size))
        self.memory_limit_mb = memory_limit_mb
        self._idle: list[Worker] = []
        self._busy: set[Worker] = set()
        self._cond = threading.Condition()
        self._closed = False

    def start(self) -> None:
        """Spawn the missing workers now (they warm up in the background)."""
        with self._cond:
            while len(self._idle) + len(self._busy) < self.size:
                self._idle.append(Worker(self.memory_limit_mb))

    def acquire(self, deadline: float | None = None) -> Worker | None:
        with self._cond:
            while True:
                if self._closed:
                    return None
                # prefer a worker that already finished warming up
                for w in self._idle:
                    if w.ready and w.alive():
                        self._idle.remove(w)
                        self._busy.add(w)
                        return w
                if self._idle:
                    w = self._idle.pop(0)
                    if not w.alive():
                        w.kill()
                        continue
                    self._busy.add(w)
                    return w
                if len(self._busy) < self.size:
                    w = Worker(self.memory_limit_mb)
                    self._busy.add(w)
                    return w
                remaining = None if deadline is None else deadline - time.monotonic()
                if remaining is not None and remaining <= 0:
                    return None
                self._cond.wait(remaining)

    def release(self, w: Worker, broken: bool = False) -> None:
        """Return a worker; a broken (timed-out, dead) one is killed and replaced at once."""
        if broken or not w.alive():
            w.kill()
        with self._cond:
            self._busy.discard(w)
            if self._closed:
                if not broken:
                    w.close()
            elif broken or not w.alive():
                self._idle.append(Worker(self.memory_limit_mb))  # fresh one warms up in the background
            else:
                self._idle.append(w)
            self._cond.notify_all()

    def wait_ready(self, deadline: float | None = None) -> bool:
        """Start the missing workers and wait until every one has finished warming up."""
        self.start()
        got: list[Worker] = []
        ok = True
        try:
            for _ in range(self.size):
                w = self.acquire(deadline)
                if w is None:
                    return False
                got.append(w)
            for w in got:
                try:
                    w.wait_ready(deadline)
                except (TimeoutError, WorkerDied):
                    ok = False
        finally:
            for w in got:
                self.release(w, broken=not w.alive())
        return ok

    def pids(self) -> list[int]:
        with self._cond:
            return [w.pid for w in list(self._idle) + list(self._busy)]

    def close(self) -> None:
        with self._cond:
            self._closed = True
            workers = list(self._idle) + list(self._busy)
            self._idle.clear()
            self._cond.notify_all()
        for w in workers:
            w.kill() if w in self._busy else w.close()


# ---------------------------------------------------------------------------
# Out of memory: how it shows, and the reply that says so
# ---------------------------------------------------------------------------
_OOM_SIGNS = (
    "memoryerror",  # Python
    "cannot allocate memory",  # glibc (threads, mmap), errno ENOMEM
    "bad_alloc",  # C++ (tamer)
    "memory allocation of",  # Rust's alloc error (up-aries)
    "failed to map segment",  # the dynamic loader's mmap refused (an extension module's import)
    "out of memory",
    "can't start new thread",  # Python: a thread's stack did not fit the limit (mmap ENOMEM)
)


def out_of_memory_sign(text: str) -> str | None:
    """The line of ``text`` that says memory ran out, or None."""
    for line in reversed(text.splitlines()):
        low = line.lower()
        if any(sign in low for sign in _OOM_SIGNS):
            return line.strip()[:200] or "out of memory"
    return None


def kernel_oom_kills() -> int | None:
    """How many processes the kernel's out-of-memory killer has ended since boot
    (``oom_kill`` in ``/proc/vmstat``, Linux 4.13+), or None where it cannot be read.

    Why: a process the OOM killer ends gets SIGKILL and writes nothing, so nothing in its
    output says memory ran out; the counter going up while it ran does."""
    try:
        with open("/proc/vmstat", "rb") as f:
            for line in f:
                if line.startswith(b"oom_kill "):
                    return int(line.split()[1])
    except (OSError, ValueError):
        pass
    return None


def oom_killed(before: int | None) -> bool:
    """Did the OOM killer end a process since the count ``before`` (:func:`kernel_oom_kills`)?"""
    now = kernel_oom_kills()
    return before is not None and now is not None and now > before


def machine_memout_reply(engine: str, detail: str) -> Outcome:
    """``memout`` for a process the kernel ended because the machine ran out of memory."""
    return Outcome(
        "memout",
        engine,
        message=f"{engine} ran out of the machine's memory: the kernel's out-of-memory killer ended "
        f"{detail} (set a lower --memory / memory_limit_mb to get a clean memout first)",
    )


def memout_reply(engine: str, limit_mb: int | None, detail: str) -> Outcome:
    """``memout`` for an engine that passed the worker's address-space limit."""
    limit = f"{limit_mb} MB" if limit_mb else "the system's"
    return Outcome(
        "memout",
        engine,
        message=f"{engine} ran out of memory (worker limit {limit}, RLIMIT_AS; raise it with "
        f"--memory / memory_limit_mb): {detail}",
    )


def _as_memout(reply: Outcome, engine: str, stderr_tail: str, oom_kills_before: int | None = None) -> Outcome:
    """An engine error caused by memory becomes ``memout`` (child side): the limit's signs
    in its words, or an engine process (e.g. ``up-aries serve``) the kernel's OOM killer
    ended while it ran (``oom_kills_before``: :func:`kernel_oom_kills` at the request's start)."""
    if reply.status != "error":
        return reply
    why = out_of_memory_sign(reply.message) or out_of_memory_sign(stderr_tail)
    if why is None:
        if oom_killed(oom_kills_before):
            got = machine_memout_reply(engine, f"a process of it ({reply.message})")
        else:
            return reply
    else:
        mb = os.environ.get(MEMORY_ENV)
        got = memout_reply(engine, int(mb) if mb else None, reply.message or why)
    return replace(reply, status=got.status, message=got.message, plan=None)


def _own_stderr_tail(size: int = 8192) -> str:
    try:
        end = os.fstat(2).st_size
        return os.pread(2, size, max(0, end - size)).decode("utf-8", "replace")
    except OSError:
        return ""


def _empty_own_stderr() -> None:
    """Start each request with an empty stderr file (bounded size; a death's tail is its own)."""
    import stat

    try:
        if stat.S_ISREG(os.fstat(2).st_mode):
            os.ftruncate(2, 0)
            os.lseek(2, 0, os.SEEK_SET)
    except OSError:
        pass


# ---------------------------------------------------------------------------
# Child side
# ---------------------------------------------------------------------------
def _watch_parent(parent: int) -> None:
    """If plansys dies (even by SIGKILL), take our whole group (engines included) with us."""
    while True:
        time.sleep(0.5)
        if os.getppid() != parent:
            os.killpg(0, signal.SIGKILL)


def _limit_memory() -> None:
    """Apply the parent's memory limit to this process (and the engines it starts)."""
    mb = os.environ.get(MEMORY_ENV)
    if mb:
        import resource

        limit = int(mb) * 1024 * 1024
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))


def _serve() -> None:  # pragma: no cover - runs in the child process
    import warnings

    _limit_memory()

    warnings.filterwarnings("ignore")
    proto_in = os.fdopen(os.dup(0), "rb", buffering=0)
    proto_out = os.fdopen(os.dup(1), "wb", buffering=0)
    os.dup2(2, 1)  # engine prints go to stderr, never into the protocol
    sys.stdout = sys.stderr
    threading.Thread(target=_watch_parent, args=(os.getppid(),), daemon=True).start()

    def send(obj: Any) -> None:
        data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
        proto_out.write(_HDR.pack(len(data)) + data)

    def recv_exact(n: int) -> bytes | None:
        buf = b""
        while len(buf) < n:
            chunk = proto_in.read(n - len(buf))
            if not chunk:
                return None
            buf += chunk
        return buf

    import plansys.planner.engines as engines

    engines.warm_up()
    send({"ready": True, "pid": os.getpid()})
    while True:
        hdr = recv_exact(_HDR.size)
        if hdr is None:
            return
        body = recv_exact(_HDR.unpack(hdr)[0])
        if body is None:
            return
        req = pickle.loads(body)
        _empty_own_stderr()
        try:
            op = req.get("op")
            if op == "solve":
                t0 = time.perf_counter()
                oom_before = kernel_oom_kills()
                key = req.get("key")
                prep = engines.cached(key) if key is not None else None
                if prep is None and "model" in req:
                    domain, problem = pickle.loads(req["model"])
                    prep = engines.prepare(key, domain, problem)
                elif prep is None and "domain" in req:
                    prep = engines.prepare(key, req["domain"], req["problem"])
                if prep is None:  # hash first, the model only on a miss
                    reply = {"need_model": True}
                else:
                    reply = engines.solve_in_process(
                        None,
                        None,
                        req["engine"],
                        req.get("timeout"),
                        validate=req.get("validate", "native"),
                        prepared=prep,
                    )
                    reply = _as_memout(reply, req["engine"], _own_stderr_tail(), oom_before)
                    reply.stats["worker_time_s"] = time.perf_counter() - t0
            elif op == "validate":
                from plansys.planner.up_validate import validate_with_up

                ok, why = validate_with_up(req["domain"], req["problem"], req["plan"])
                reply = {"ok": ok, "reason": why}
            elif op == "ping":
                reply = {"pong": True, "pid": os.getpid()}
            else:
                reply = Outcome("error", "worker", message=f"unknown worker request {op!r}")
        except MemoryError as exc:  # e.g. unpickling or preparing a model past the limit
            mb = os.environ.get(MEMORY_ENV)
            reply = memout_reply(str(req.get("engine", "the worker")), int(mb) if mb else None, repr(exc))
        except Exception as exc:  # report, keep serving
            reply = Outcome(
                "error", str(req.get("engine", "worker")), message=f"worker: {type(exc).__name__}: {exc}"
            )
        send(reply)


if __name__ == "__main__":  # pragma: no cover
    _serve()
