"""`[[operator]]`: the ground station's operator, scripted on virtual time.

    [[operator]]
    at_s = 5.0                 # virtual seconds
    command = "heading on"     # the command language of `airship-gs --headless` (cli/script.py)

The commands are those that act on the ground station alone (groundstation/cli/commands.py):
`heading on|off`, `position on|off`, `source compass|vane`, `ref set`, `ref heading DEG`,
`ref position X Y`, `align`, `motors M1 M2`, `stop`, `reset pic`, `reset compass`, `tether M`,
`ts 0.5|1.0`. So the thesis's procedures can be written down: align the nose with the camera's
x axis and press "Align", set the reference point, switch a controller on (4.2.5-4.2.7).
The driver's commands (`log`, `wait`, `wait-until`, `status`, `quit`) have no meaning here and
are refused, as is anything that does not parse, before the run, naming the entry.

An entry runs at the first peer slice at or after `at_s` (slices are 10 ms), after that slice's
bytes were fed and before its tick, so a command's packet leaves in the same slice. Entries at
the same time run in file order. A command the ground station refuses when it runs (`ref set`
or `align` without a fresh compass reading) is recorded as refused with its reason, as the UI
would show it, and the run goes on.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from groundstation.cli.commands import CORE_COMMANDS
from groundstation.cli.script import Command, ScriptError, parse_line
from plant.config import ScenarioError

__all__ = ["OperatorAction", "operator_from_scenario", "ENTRY_KEYS"]

ENTRY_KEYS = ("at_s", "command")

#: which error statistics an action restarts the settling clock of (summary.json)
HEADING_ACTIONS = frozenset({"heading", "source", "ref set", "ref heading", "ts", "motors", "stop"})
POSITION_ACTIONS = frozenset({"position", "ref set", "ref position", "tether", "align", "motors",
                              "stop"})


@dataclass(frozen=True)
class OperatorAction:
    index: int
    at_s: float
    command: Command

    @property
    def text(self) -> str:
        return self.command.text


def operator_from_scenario(scenario) -> list[OperatorAction]:
    """The checked `[[operator]]` entries, in time order (stable for equal times)."""
    entries = scenario.data.get("operator", [])
    actions = []
    for i, e in enumerate(entries):
        label = f"operator[{i}]"
        for key in e:
            if key not in ENTRY_KEYS:
                raise ScenarioError(f"{label}.{key}: unknown key (known: {', '.join(ENTRY_KEYS)})")
        for key in ENTRY_KEYS:
            if key not in e:
                raise ScenarioError(f"{label}.{key}: missing")
        at_s = e["at_s"]
        if isinstance(at_s, bool) or not isinstance(at_s, (int, float)) or not math.isfinite(at_s) \
                or at_s < 0:
            raise ScenarioError(f"{label}.at_s: expected a time >= 0 in seconds, got {at_s!r}")
        text = e["command"]
        if not isinstance(text, str):
            raise ScenarioError(f"{label}.command: expected a string, got {text!r}")
        try:
            command = parse_line(text, i, label)
        except ScriptError as err:
            # parse_line names "operator[i]:i: problem"; say it once
            problem = str(err).split(": ", 1)[1]
            raise ScenarioError(f"{label}.command: {problem}") from None
        if command is None:
            raise ScenarioError(f"{label}.command: empty")
        if command.name not in CORE_COMMANDS:
            raise ScenarioError(f"{label}.command: {command.name!r} is a command of airship-gs's "
                                f"driver, not of the ground station (here: "
                                f"{', '.join(sorted(CORE_COMMANDS))})")
        actions.append(OperatorAction(i, float(at_s), command))
    actions.sort(key=lambda a: a.at_s)
    return actions
