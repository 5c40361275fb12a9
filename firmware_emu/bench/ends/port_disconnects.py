"""`airship-emu serve --disconnect PORT:AT_S[:UNTIL_S]`: the ground side's ports unplugged and
plugged in again on virtual time.

    --disconnect radio:20:30      # the radio pty hangs up at 20 s and is back at 30 s
    --disconnect camera:45        # the camera pty hangs up at 45 s for the rest of the run

PORT is `radio` or `camera`. At AT_S the port hangs up (firmware_emu/bench/ends/pty_port.py
`hang_up`: the ground station's open port fails and its path goes away, what the gondola sends
is lost and counted); at UNTIL_S a new pty is opened behind the same `--links DIR/PORT` path,
which a ground station that retries (airship-gs does, every second) opens again. The instants
are virtual seconds, acted on at the first service slice at or after them (serve's slices are 2
ms of virtual time), so the schedule is the scenario's and not the wall clock's. A rig addition:
the thesis's ground station had no such test (docs/faults.md).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from plant.config import ScenarioError

__all__ = ["Disconnect", "DisconnectSchedule", "parse_disconnect", "PORTS"]

PORTS = ("radio", "camera")


@dataclass(frozen=True)
class Disconnect:
    port: str
    at_s: float
    until_s: float | None      # None: down to the end of the run


def _seconds(arg: str, what: str, text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise ScenarioError(f"--disconnect {arg}: {what}: expected a number of seconds, got {text!r}") from None
    if not math.isfinite(v) or v < 0:
        raise ScenarioError(f"--disconnect {arg}: {what}: expected a time >= 0 s, got {text}")
    return v


def parse_disconnect(arg: str) -> Disconnect:
    """`PORT:AT_S[:UNTIL_S]` (ScenarioError naming the argument and the part that is wrong)."""
    parts = arg.split(":")
    if len(parts) not in (2, 3):
        raise ScenarioError(f"--disconnect {arg}: expected PORT:AT_S[:UNTIL_S], e.g. radio:20:30")
    port = parts[0]
    if port not in PORTS:
        raise ScenarioError(f"--disconnect {arg}: unknown port {port!r} (known: {', '.join(PORTS)})")
    at_s = _seconds(arg, "AT_S", parts[1])
    until_s = None
    if len(parts) == 3:
        until_s = _seconds(arg, "UNTIL_S", parts[2])
        if until_s <= at_s:
            raise ScenarioError(f"--disconnect {arg}: UNTIL_S must be after AT_S ({at_s:g} s), got {until_s:g}")
    return Disconnect(port, at_s, until_s)


class DisconnectSchedule:
    """The hang-ups and reconnections in time order; `due(t_s)` hands out those due by t_s."""

    def __init__(self, disconnects: list[Disconnect]):
        by_port: dict[str, list[Disconnect]] = {}
        for d in disconnects:
            by_port.setdefault(d.port, []).append(d)
        for port, ds in by_port.items():
            ds.sort(key=lambda d: d.at_s)
            for a, b in zip(ds, ds[1:]):
                if a.until_s is None or b.at_s < a.until_s:
                    raise ScenarioError(f"--disconnect {port}: the windows from {a.at_s:g} s and from "
                                        f"{b.at_s:g} s overlap")
        steps = []          # at one instant a port comes up before it goes down (back-to-back windows)
        for d in disconnects:
            steps.append((d.at_s, 1, d.port, "down"))
            if d.until_s is not None:
                steps.append((d.until_s, 0, d.port, "up"))
        steps.sort()
        self._steps = [(t, port, what) for t, _, port, what in steps]
        self._next = 0
        self.done: list[dict] = []      # what was acted on: port, state, at the instant asked, acted

    def __bool__(self) -> bool:
        return bool(self._steps)

    def due(self, t_s: float) -> list[tuple[str, str]]:
        out = []
        while self._next < len(self._steps) and self._steps[self._next][0] <= t_s:
            at_s, port, what = self._steps[self._next]
            self._next += 1
            self.done.append({"port": port, "state": what, "at_s": at_s, "acted_s": t_s})
            out.append((port, what))
        return out
