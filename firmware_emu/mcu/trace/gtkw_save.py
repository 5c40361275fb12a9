"""The GTKWave save file written beside a VCD (vcd_export.py): `gtkwave X.gtkw` opens the VCD
with its signals grouped, so the first view is a readable one.

Format (GTKWave's savefile.c): `[dumpfile] "..."`, then one line per trace, `@<flags>` lines
(hex trace flags, GTKWave's analyzer.h) setting the display of the traces after them:
0x28 = binary, right-justified (1-bit signals); 0x40020 = real, right-justified; a group is a
blank trace with TR_GRP_BEGIN | TR_BLANK (0x800200) and its name (`-Name`), ended by one with
TR_GRP_END | TR_BLANK (0x1000200). `+{alias} scope.name` shows a signal under another name
(the board's: `relay_motor1` for `pins.RF0`).

Groups: Interrupts (IPL, main's idle and busy-waits, every source's flag and ISR that no other
group claims), Timers (T1, T2, T3 and the input capture on Timer3), UARTs (the four pins, bytes,
busy, FIFO depths, U1RX/U1TX/U2RX/U2TX), I2C (SCL, SDA, MI2C), PWM (the PWM pins and source),
GPIO (the port pins), Events (peripheral values). A group with nothing in it is left out.
"""
from __future__ import annotations

import os

__all__ = ["write_gtkw", "gtkw_path", "GROUPS"]

GROUPS = ("Interrupts", "Timers", "UARTs", "I2C", "PWM", "GPIO", "Events")
FLAGS_WIRE = 0x28
FLAGS_REAL = 0x40020
FLAGS_GROUP_BEGIN = 0x800200
FLAGS_GROUP_END = 0x1000200
_TIMER_SOURCES = ("T1", "T2", "T3", "T4", "T5", "IC1", "IC2", "IC7", "IC8")
_UART_SOURCES = ("U1RX", "U1TX", "U2RX", "U2TX")
_I2C_SOURCES = ("MI2C", "SI2C")


def gtkw_path(vcd_path):
    root, ext = os.path.splitext(os.fspath(vcd_path))
    return (root if ext.lower() == ".vcd" else os.fspath(vcd_path)) + ".gtkw"


def _group_of(scope, name):
    if scope == "pins":
        if name in ("U1TX", "U1RX", "U2TX", "U2RX"):
            return "UARTs"
        if name in ("SCL", "SDA"):
            return "I2C"
        if name.startswith("PWM"):
            return "PWM"
        if name.startswith("IC"):
            return "Timers"
        return "GPIO"
    if scope == "uart":
        return "UARTs"
    if scope == "events":
        return "Events"
    if scope == "irq":
        src = name.rsplit("_", 1)[0]
        if src in _TIMER_SOURCES:
            return "Timers"
        if src in _UART_SOURCES:
            return "UARTs"
        if src in _I2C_SOURCES:
            return "I2C"
        if src == "PWM":
            return "PWM"
    return "Interrupts"


def write_gtkw(vcd_path, variables, aliases=None):
    """`variables`: (scope, name, real) as declared in the VCD, in its order. Returns the path."""
    aliases = aliases or {}
    groups = {g: [] for g in GROUPS}
    for scope, name, real in variables:
        groups[_group_of(scope, name)].append((scope, name, real))
    path = gtkw_path(vcd_path)
    lines = ["[*]", "[*] airship-rig: the MCU trace, grouped (firmware_emu/mcu/trace/gtkw_save.py)", "[*]",
             # both names relative: GTKWave finds the VCD beside the save file wherever it is opened
             f'[dumpfile] "{os.path.basename(os.fspath(vcd_path))}"',
             f'[savefile] "{os.path.basename(path)}"',
             "[timestart] 0", "[sst_width] 220", "[signals_width] 200", "[sst_expanded] 1"]
    for g in GROUPS:
        members = groups[g]
        if not members:
            continue
        lines += [f"@{FLAGS_GROUP_BEGIN:x}", f"-{g}"]
        flags = None
        for scope, name, real in members:
            want = FLAGS_REAL if real else FLAGS_WIRE
            if want != flags:
                lines.append(f"@{want:x}")
                flags = want
            full = f"{scope}.{name}"
            alias = aliases.get(name) if scope == "pins" else None
            lines.append(f"+{{{alias}}} {full}" if alias else full)
        lines += [f"@{FLAGS_GROUP_END:x}", f"-{g}"]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return path
