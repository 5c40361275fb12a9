"""The firmware's parameters: the scenario's `[gondola]` section, as a frozen dataclass.

    FirmwareParams()                                  # the defaults below
    FirmwareParams.from_table({"motor_timeout_ms": 300}, section="gondola")

Unknown keys, wrong types and out-of-range values raise `plant.config.ScenarioError` (a
ValueError) whose one-line message names the field: `gondola.motor_timeout_ms: expected an
integer, got "soon"`.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from plant.config.errors import ScenarioError

#: Routines the "artificially slow ISR" option can slow down (names as the MCU's sources).
ROUTINES = ("main", "T1", "T2", "T3", "ADC", "IC1", "PWM", "U1RX", "U1TX", "U2RX", "MI2C")
#: How downlink packets reach UART1: "ring" (this firmware: a RAM ring drained by U1TX) or
#: "busy_wait" (the thesis's way: T1 writes U1TXREG itself, waiting on UTXBF; see downlink.py).
DOWNLINK_MODES = ("ring", "busy_wait")


@dataclass(frozen=True)
class FirmwareParams:
    #: No valid MOTORS packet for this long -> both ESCs get the 1 ms stop pulse and the IMU
    #: status bit `motor_timeout` is set (a safety the thesis lacks). Checked at every PWM frame
    #: (20 ms): the first stop pulse starts between timeout and timeout + 20 ms after the last
    #: valid MOTORS packet (the PWM ISR at frame k writes PDCx, the ESC sees it at frame k + 1).
    motor_timeout_ms: int = 500
    #: T1 ticks (20 ms) between compass readings: 10 = every 200 ms (thesis 4.1.1).
    compass_period_ticks: int = 10
    #: Size of the RAM ring buffer the downlink packets wait in for the U1TX interrupt.
    #: A power of two (the C masks the index); 128 holds three 37-byte packets.
    tx_ring_bytes: int = 128
    #: "ring" or "busy_wait" (the thesis's T1 busy-waiting on UTXBF: reproduces its UART2 overruns)
    downlink: str = "ring"
    #: HMC6352 operational-mode byte written to its RAM address 0x74 at start-up and by RESET_COMPASS:
    #: 0x10 = standby mode (a measurement per 'A' command) with periodic set/reset on.
    compass_op_mode: int = 0x10
    #: The "artificially slow ISR" option: `slow_routine` ("" = none, else one of ROUTINES) costs
    #: `slow_routine_cycles` more cycles at every run (after it has cleared its flag).
    slow_routine: str = ""
    slow_routine_cycles: int = 0
    #: The fix ages out (status `gps_fix` = 0, the fix LED off) when no NAV-SOL has come for
    #: this long (issue 11; the thesis keeps the last fix for ever). 1500 ms: six epochs at the
    #: receiver's 4 Hz, or one late 1 Hz epoch; rounded up to whole 20 ms ticks.
    gps_fix_max_age_ms: int = 1500

    def __post_init__(self):
        validate(self, "gondola")

    @classmethod
    def from_table(cls, table: dict | None, section: str = "gondola") -> "FirmwareParams":
        """Build from a TOML table, naming the offending field in any error."""
        if table is None:
            return cls()
        if not isinstance(table, dict):
            raise ScenarioError(f"{section}: expected a table, got {table!r}")
        fields = {f.name: f for f in dataclasses.fields(cls)}
        kwargs = {}
        for key, value in table.items():
            f = fields.get(key)
            if f is None:
                raise ScenarioError(f"{section}.{key}: unknown key (known: {', '.join(sorted(fields))})")
            kind = f.type if isinstance(f.type, str) else f.type.__name__
            if kind == "int":
                if isinstance(value, bool) or not isinstance(value, int):
                    raise ScenarioError(f"{section}.{key}: expected an integer, got {_describe(value)}")
            elif kind == "str":
                if not isinstance(value, str):
                    raise ScenarioError(f"{section}.{key}: expected a string, got {_describe(value)}")
            kwargs[key] = value
        params = cls.__new__(cls)
        defaults = cls()
        for name in fields:
            object.__setattr__(params, name, kwargs.get(name, getattr(defaults, name)))
        validate(params, section)
        return params


def _describe(v) -> str:
    return f'"{v}"' if isinstance(v, str) else repr(v)


def validate(p: FirmwareParams, section: str) -> None:
    def need(name, ok, rule):
        if not ok:
            raise ScenarioError(f"{section}.{name}: {rule}, got {_describe(getattr(p, name))}")
    for name in ("motor_timeout_ms", "compass_period_ticks", "tx_ring_bytes", "compass_op_mode",
                 "slow_routine_cycles", "gps_fix_max_age_ms"):
        v = getattr(p, name)
        need(name, isinstance(v, int) and not isinstance(v, bool), "expected an integer")
    need("motor_timeout_ms", 20 <= p.motor_timeout_ms <= 60_000, "must be 20..60000 ms")
    need("compass_period_ticks", 2 <= p.compass_period_ticks <= 250,
         "must be 2..250 ticks (a reading needs a tick to start and one to collect)")
    need("tx_ring_bytes", 64 <= p.tx_ring_bytes <= 2048 and p.tx_ring_bytes & (p.tx_ring_bytes - 1) == 0,
         "must be a power of two in 64..2048 (it must hold a 37-byte packet)")
    need("compass_op_mode", 0 <= p.compass_op_mode <= 0xFF, "must fit a byte (0..255)")
    need("downlink", p.downlink in DOWNLINK_MODES, f"expected one of {', '.join(DOWNLINK_MODES)}")
    need("slow_routine", isinstance(p.slow_routine, str) and (p.slow_routine == "" or p.slow_routine in ROUTINES),
         f"expected \"\" or one of {', '.join(ROUTINES)}")
    need("gps_fix_max_age_ms", 40 <= p.gps_fix_max_age_ms <= 600_000, "must be 40..600000 ms")
    need("slow_routine_cycles", 0 <= p.slow_routine_cycles <= 10_000_000, "must be 0..10000000 cycles")
