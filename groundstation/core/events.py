"""The core's events: operator actions, link and sensor events, for the UI and the log.

Each event is kept as a line of text for the UI (the latest `MAX_EVENTS`) and, with a log
attached, written as a JSON note (`{"event": "heading_control", "on": true}`).
"""
from __future__ import annotations

import json
from collections import deque
from typing import Any

from groundstation.core.log_sink import LogSink

MAX_EVENTS = 50                  # notes kept for the UI


class EventLog:
    def __init__(self) -> None:
        self.log: LogSink | None = None
        self._texts: deque[str] = deque(maxlen=MAX_EVENTS)
        self.count = 0

    def add(self, t_us: int, event: str, **details: Any) -> None:
        text = json.dumps({"event": event, **details}, default=str)
        summary = event if not details else f"{event} " + " ".join(
            f"{k}={v}" for k, v in details.items() if k != "config")
        self._texts.append(f"{t_us / 1e6:9.2f} s  {summary}")
        self.count += 1
        if self.log is not None:
            self.log.note(t_us, text)

    def texts(self) -> tuple[str, ...]:
        """The kept lines, oldest first."""
        return tuple(self._texts)

    def since(self, count: int) -> tuple[int, list[str]]:
        """(events so far, the texts of those after the first `count` that are still kept)."""
        new = self.count - count
        if new <= 0:
            return self.count, []
        return self.count, list(self._texts)[-new:]
