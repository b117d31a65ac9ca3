"""The monitor's UI process: ``python -m plansys.monitor.viewer FD PARENT_PID``.

Why a process of its own: textual's rendering is Python work that, in the executor's
process, holds the GIL against the run (a 1,000-action dry run took twice as long with
the view in the same process). Here it owns the terminal and its own interpreter; the
executor's process only sends batches (:mod:`plansys.monitor.feed`) over the socket
``FD`` it inherited, and reads the few words this process answers.

It runs at a lower scheduling priority (``nice`` :data:`NICE`): when the cores are busy
the executor's process gets them first, the view draws later. It never outlives its run: it exits at the end of the stream (the executor's process
closed the socket or died), when ``PARENT_PID`` is no longer its parent, after the end
when the view is not held, and on ``q``.
"""

from __future__ import annotations

import gc
import os
import signal
import socket
import sys
import threading

__all__ = ["main", "NICE"]

NICE = 10  # scheduling niceness of the view: below the executor's process when cores are short


def _reader(sock: socket.socket, inbox) -> None:
    from plansys.monitor.wire import FrameReader

    frames = FrameReader()
    try:
        while True:
            data = sock.recv(1 << 20)
            if not data:
                break
            for f in frames.feed(data):
                inbox.put(f)
    except OSError:
        pass
    inbox.closed = True


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2:
        print("usage: python -m plansys.monitor.viewer FD PARENT_PID", file=sys.stderr)
        return 2
    sock = socket.socket(fileno=int(argv[0]))
    parent = int(argv[1])
    from plansys.monitor.inbox import Inbox

    inbox = Inbox()
    threading.Thread(target=_reader, args=(sock, inbox), name="monitor-reader", daemon=True).start()

    def tell(word: str) -> None:
        sock.sendall(f"{word}\n".encode())

    from plansys.monitor.app import MonitorApp

    try:  # the view yields to the run: on a busy machine the run gets the CPU first
        os.nice(NICE)
    except OSError:
        pass
    gc.freeze()  # textual's and plansys's modules: never traversed again
    gc.set_threshold(20_000, 50, 100)  # a batch makes thousands of short-lived objects: fewer passes

    app = MonitorApp(inbox, control=tell, parent_pid=parent)
    signal.signal(signal.SIGTERM, lambda *_: app.exit())  # leave cleanly: the terminal is restored
    app.run()
    try:
        sock.close()
    except OSError:
        pass
    return 0


if __name__ == "__main__":
    sys.exit(main())
