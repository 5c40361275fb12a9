"""Ctrl-C (and for serve SIGTERM) as a request to stop a run, not an exception.

    stopping = []
    with stop_on_signals(stopping, (signal.SIGINT,)):
        bench.run(stop=lambda: bool(stopping))     # ends at its next slice
        ... write the summary of what ran ...

While inside, a signal appends its number to `stopping`; the run checks the list between slices
and ends cleanly, so the outputs of what ran are still written. A signal before the block (while
the run is being built) keeps Python's default, a KeyboardInterrupt, which the command line turns
into one line and exit 130 (cli.py). Outside the main thread Python allows no handlers: the
block then does nothing and the caller's own handling stays.
"""
from __future__ import annotations

import contextlib
import signal

__all__ = ["stop_on_signals"]


@contextlib.contextmanager
def stop_on_signals(stopping: list, signals=(signal.SIGINT,)):
    old = {}
    try:
        for s in signals:
            old[s] = signal.signal(s, lambda signum, _frame: stopping.append(signum))
    except ValueError:          # not the main thread
        pass
    try:
        yield stopping
    finally:
        for s, h in old.items():
            signal.signal(s, h)
