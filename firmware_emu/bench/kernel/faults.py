"""`[faults]`: faults switched on and off on virtual time.

    [[faults.events]]
    at_s = 30.0                 # switch on
    until_s = 40.0              # optional: switch off again
    target = "radio-down"       # one of the board's fault targets (docs/gondola.md "Faults")
    bit_error_rate = 1e-3       # every other key is the target's own setting

At `at_s` the bench calls `board.set_fault(target, settings, t_s)`; at `until_s`
`board.set_fault(target, None, t_s)` (back to no fault). Events are scheduler events at whole
cycles, so a fault starts at the same cycle on every run. The targets and their settings belong
to the devices (the radio links' bit errors, drops and bursts, ...); the board checks the
settings when the run is built (`board.check_fault(target, settings)`), so a typo fails before
the first cycle, naming `faults.events[i].<key>`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from plant.config import ScenarioError

from firmware_emu.bench.kernel.scenario import Scenario

__all__ = ["FaultEvent", "FaultSchedule", "check_time_s", "faults_from_scenario"]

EVENT_KEYS = ("at_s", "until_s", "target")


@dataclass(frozen=True)
class FaultEvent:
    index: int
    at_s: float
    until_s: float | None
    target: str
    settings: dict


def check_time_s(label: str, v, error=ScenarioError) -> float:
    """A fault window's instant: a finite number of seconds >= 0 (`error` naming `label`).
    The campaign's matrix rows use it too (with their own error class)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
        raise error(f"{label}: expected a time >= 0 s, got {v!r}")
    return float(v)


def faults_from_scenario(scenario: Scenario) -> list[FaultEvent]:
    table = scenario.section("faults")
    for key in table:
        if key != "events":
            raise ScenarioError(f"faults.{key}: unknown key (known: events)")
    events = table.get("events", [])
    if not isinstance(events, list) or not all(isinstance(e, dict) for e in events):
        raise ScenarioError("faults.events: expected an array of tables ([[faults.events]])")
    out = []
    for i, e in enumerate(events):
        label = f"faults.events[{i}]"
        if "at_s" not in e:
            raise ScenarioError(f"{label}.at_s: missing")
        if "target" not in e or not isinstance(e["target"], str):
            raise ScenarioError(f"{label}.target: expected the name of a fault target, got {e.get('target')!r}")
        at_s = check_time_s(f"{label}.at_s", e["at_s"])
        until_s = e.get("until_s")
        if until_s is not None:
            until_s = check_time_s(f"{label}.until_s", until_s)
            if until_s <= at_s:
                raise ScenarioError(f"{label}.until_s: must be after at_s ({at_s:g}), got {until_s:g}")
        settings = {k: v for k, v in e.items() if k not in EVENT_KEYS}
        out.append(FaultEvent(i, at_s, until_s, e["target"], settings))
    return out


class FaultSchedule:
    def __init__(self, events: list[FaultEvent]):
        self.events = events
        self.switched: list = []       # (t_s, target, "on"/"off")

    def check(self, board) -> None:
        """Every event names one of `board.fault_targets` with settings it accepts
        (`board.check_fault(target, settings, label)` raises ScenarioError naming label.key)."""
        targets = tuple(board.fault_targets)
        for e in self.events:
            if e.target not in targets:
                known = ", ".join(targets) if targets else "none: this board has no fault targets"
                raise ScenarioError(f"faults.events[{e.index}].target: unknown target {e.target!r} (known: {known})")
            board.check_fault(e.target, e.settings, f"faults.events[{e.index}]")

    def start(self, sched, fcy_hz: int, board) -> None:
        """A board that `plans_faults` gets the whole plan now, `schedule_fault(target, settings,
        at_s, until_s)` (the radio decides a byte's fate when the byte is announced, which may be
        before its start); otherwise `set_fault(target, settings | None, t_s)` is called at each
        instant (firmware_emu/bench/ends/board_base.py)."""
        plan = board.plans_faults
        for e in self.events:
            if plan:
                board.schedule_fault(e.target, e.settings, e.at_s, e.until_s)
                self.switched.append((e.at_s, e.target, "on"))
                if e.until_s is not None:
                    self.switched.append((e.until_s, e.target, "off"))
                continue
            sched.at(round(e.at_s * fcy_hz), lambda e=e: self._switch(board, e, e.settings, sched, fcy_hz))
            if e.until_s is not None:
                sched.at(round(e.until_s * fcy_hz), lambda e=e: self._switch(board, e, None, sched, fcy_hz))
        if plan:
            self.switched.sort(key=lambda x: x[0])

    def _switch(self, board, e: FaultEvent, settings, sched, fcy_hz) -> None:
        t_s = sched.now / fcy_hz
        board.set_fault(e.target, settings, t_s)
        self.switched.append((t_s, e.target, "off" if settings is None else "on"))

    def stats(self) -> dict:
        return {"events": len(self.events),
                "switched": [{"t_s": t, "target": tg, "state": s} for t, tg, s in self.switched]}
