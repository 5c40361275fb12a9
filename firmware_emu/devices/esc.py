"""Electronic speed controller + direction relay + motor (thesis 3.2.3, 4.1.3, 5.1.1, 5.1.3).

Input: the 50 Hz PWM pulse on PWMxH (`mcu.pwm.on_change` gives each new width and the cycle it
takes effect) and the relay pin (`mcu.gpio.watch`). Command c = (pulse - 1 ms) / (1 ms),
clipped to [0, 1]: 1 ms stop, 2 ms full (3.2.3). The dead band: c < 5 % gives no rotation
(5.1.3's -5..5 % seen from the signed command; the ESC sees only the magnitude, the relay the
sign). Steady thrust T_max c^k (k = `thrust_curve_exponent`, 1 = linear in the command, as the
thesis's mixing assumes: "0.3 N is 14 % of the maximum forward thrust", 5.3), reached through
the motor's lag (motor.py: tau = 1.33 s so that thrust lags the command by 2 s on average).

Like real hobby ESCs:
- Arming: after power-up, or after a failsafe, the ESC drives the motor only once it has seen
  valid stop-band pulses (c < dead band) for `arm_time_s` (0.5 s) in a row.
- Validity: a pulse outside `min_valid_pulse_s`..`max_valid_pulse_s` (0.9..2.1 ms) is rejected;
  so is no pulse at all (PWM off, pin not a PWM output, output overridden, 0 % or 100 % duty, the
  MCU in reset). During a gap the ESC holds the last valid command; after `signal_timeout_s`
  (0.25 s) without a valid pulse it disarms (failsafe): the motor is no longer driven and runs
  down with the same lag.
- The ESC looks at its input once per `input_check_period_s` (20 ms, one frame); width changes
  take effect at the exact cycle the PWM module applies them, losses of signal are seen at the
  next check (within one frame). A check that can only find the pulse the last one found (no
  width announced, no PWM configuration register changed, the ESC armed on a valid pulse) just
  notes the time (`_check`): the same state as the full check, at a fraction of its cost.
- Relay: 1 on `relay_pin` = reverse (firmware_emu/board.py); the contacts move
  `relay_operate_time_s` after the pin. Switching while the motor turns reverses the set point;
  the rotor runs down through zero and up the other way (motor.py); such reversals are counted.
`thrust_n(t_s)` is what the bench feeds the plant, signed along +x body.

Fault targets `motor1`, `motor2` (`MotorFault`, switched at a scheduler event):
- "dead": the motor gives no thrust from the fault on (a burnt winding, a lost propeller);
- "thrust_loss": it gives (1 - `loss_fraction`) of its thrust (a damaged propeller);
  both act on the output at once (the rotor's inertia is left out: [check]);
- "stuck_duty": the ESC drives the motor at command `duty` (0..1) whatever the pulses say,
  armed or not (a failed ESC input stage), through the motor's lag;
- "relay_stuck": the relay's contacts stay at `direction` ("forward" or "reverse") whatever
  the pin says (welded contacts); from the fault on the motor turns that way.
"""
from __future__ import annotations

from dataclasses import dataclass

from firmware_emu import board
from firmware_emu.devices.fault_timeline import FaultTimeline
from firmware_emu.devices.motor import BrushlessMotor
from firmware_emu.devices.params import DeviceParams, require

__all__ = ["MotorParams", "ESC", "MotorFault"]


@dataclass(frozen=True)
class MotorParams(DeviceParams):
    max_forward_thrust_n: float = 2.1        # 5.2.4 (chapter 2 says "about 2 N"); = the GS's limit
    reverse_efficiency: float = 0.75         # chapter 2 (chapter 5: 0.70), REFERENCE 8.4
    speed_time_constant_s: float = 2.0 / 1.5  # mean thrust delay 1.5 tau = 2 s (5.1.1)
    thrust_curve_exponent: float = 1.0       # steady thrust = T_max c^k
    dead_band: float = 0.05                  # 5.1.3
    stop_pulse_s: float = 0.001
    full_pulse_s: float = 0.002
    min_valid_pulse_s: float = 0.0009
    max_valid_pulse_s: float = 0.0021
    arm_time_s: float = 0.5
    signal_timeout_s: float = 0.25
    input_check_period_s: float = 0.02
    relay_reverse_level: int = 1
    relay_operate_time_s: float = 0.010

    def check(self, section: str) -> None:
        for name in ("max_forward_thrust_n", "speed_time_constant_s", "thrust_curve_exponent",
                     "stop_pulse_s", "arm_time_s", "signal_timeout_s", "input_check_period_s"):
            require(section, name, getattr(self, name) > 0, "must be > 0", getattr(self, name))
        require(section, "reverse_efficiency", 0 < self.reverse_efficiency <= 1,
                "must be in (0, 1]", self.reverse_efficiency)
        require(section, "dead_band", 0 <= self.dead_band < 1, "must be in [0, 1)", self.dead_band)
        require(section, "full_pulse_s", self.full_pulse_s > self.stop_pulse_s,
                "must be longer than stop_pulse_s", self.full_pulse_s)
        require(section, "min_valid_pulse_s", 0 < self.min_valid_pulse_s <= self.stop_pulse_s,
                "must be in (0, stop_pulse_s]", self.min_valid_pulse_s)
        require(section, "max_valid_pulse_s", self.max_valid_pulse_s >= self.full_pulse_s,
                "must be >= full_pulse_s", self.max_valid_pulse_s)
        require(section, "relay_reverse_level", self.relay_reverse_level in (0, 1), "must be 0 or 1",
                self.relay_reverse_level)
        require(section, "relay_operate_time_s", self.relay_operate_time_s >= 0, "must be >= 0",
                self.relay_operate_time_s)


@dataclass(frozen=True)
class MotorFault(DeviceParams):
    mode: str = "dead"                       # dead | thrust_loss | stuck_duty | relay_stuck
    loss_fraction: float = 0.5
    duty: float = 0.5
    direction: str = "forward"

    def check(self, section: str) -> None:
        require(section, "mode", self.mode in ("dead", "thrust_loss", "stuck_duty", "relay_stuck"),
                "must be dead, thrust_loss, stuck_duty or relay_stuck", self.mode)
        require(section, "loss_fraction", 0 < self.loss_fraction <= 1, "must be in (0, 1]",
                self.loss_fraction)
        require(section, "duty", 0 <= self.duty <= 1, "must be in [0, 1]", self.duty)
        require(section, "direction", self.direction in ("forward", "reverse"),
                "must be forward or reverse", self.direction)

    @property
    def thrust_factor(self) -> float:
        return 0.0 if self.mode == "dead" else 1.0 - self.loss_fraction if self.mode == "thrust_loss" else 1.0


_PWM_PINS = {1: board.PWM_CHANNEL_MOTOR1, 2: board.PWM_CHANNEL_MOTOR2}
_RELAY_PINS = {1: board.RELAY_MOTOR1, 2: board.RELAY_MOTOR2}


class ESC:
    """ESC + relay + motor `motor` (1 = port, 2 = starboard). `seed`, `truth_at` unused."""

    def __init__(self, params: MotorParams = MotorParams(), seed: int = 0, truth_at=None,
                 motor: int = 1) -> None:
        if motor not in (1, 2):
            raise ValueError(f"ESC: motor must be 1 or 2, got {motor!r}")
        self.params = p = params
        self.motor_number = motor
        self.motor = BrushlessMotor(p.max_forward_thrust_n, p.reverse_efficiency,
                                    p.speed_time_constant_s)
        self.armed = False
        self.direction = 1                 # +1 forward, -1 reverse (relay contacts)
        self.command = 0.0                 # last valid command, 0..1
        self._arming_since: float | None = None
        self._last_valid_s = 0.0
        self._valid = False
        self._pending: list[tuple[float, int, object]] = []   # (t_s, kind, value), time order
        self._t_s = 0.0                    # time the input state has been brought to
        # rejected_pulses: times the input went from a valid pulse to an out-of-range one
        self.stats = {"arms": 0, "disarms": 0, "rejected_pulses": 0, "reversals_while_spinning": 0}
        self._mcu = None
        # the input check's shortcut (see _check): announcements heard, those the last check had
        # seen, the PWM's configuration registers then, and whether it left the ESC steady
        self._heard = 0
        self._heard_at_check = -1
        self._config_at_check = None
        self._steady = False
        self.fault: MotorFault | None = None
        self._output = FaultTimeline()      # thrust factors of dead / thrust_loss, by time
        self._pin_direction = 1             # where the relay pin puts the contacts

    fault_settings = MotorFault

    def set_fault(self, fault: MotorFault | None, t_s: float) -> None:
        """Fault target `motor1` / `motor2` from t_s (None: back to normal); called at t_s."""
        self._advance(t_s)
        old, self.fault = self.fault, fault
        out = fault if fault is not None and fault.mode in ("dead", "thrust_loss") else None
        if out is not None or self._output:
            self._output.set(out, t_s)
        stuck_relay = fault is not None and fault.mode == "relay_stuck"
        if stuck_relay or (old is not None and old.mode == "relay_stuck"):
            self._relay(t_s, (-1 if fault.direction == "reverse" else 1) if stuck_relay
                        else self._pin_direction, forced=True)
        if (fault is not None and fault.mode == "stuck_duty") or (old is not None and old.mode == "stuck_duty"):
            self._drive(t_s)

    # -- wiring ---------------------------------------------------------------------------------
    def attach(self, mcu, channel: int | None = None, relay_pin: str | None = None) -> "ESC":
        self._mcu = mcu
        self._fcy = mcu.fcy_hz
        self.channel = _PWM_PINS[self.motor_number] if channel is None else channel
        self.relay_pin = _RELAY_PINS[self.motor_number] if relay_pin is None else relay_pin
        self._t_s = mcu.sched.now / self._fcy
        self.direction = self._pin_direction = self._direction(mcu.gpio.level(self.relay_pin))
        self._sfr_values = mcu.sfr.values
        mcu.pwm.on_change(self._on_pwm)
        mcu.gpio.watch(self.relay_pin, self._on_relay)
        self._check_cycles = max(1, round(self.params.input_check_period_s * self._fcy))
        mcu.sched.at(mcu.sched.now, self._check)
        return self

    def _direction(self, level: int) -> int:
        return -1 if level == self.params.relay_reverse_level else 1

    def _on_pwm(self, channel, pulse_width_cycles, period_cycles, effective_cycle) -> None:
        if channel != self.channel:
            return
        self._heard += 1
        t = effective_cycle / self._fcy
        # a newer announcement replaces what was announced for the same or a later boundary
        self._pending = [e for e in self._pending if not (e[1] == 0 and e[0] >= t)]
        present = 0 < pulse_width_cycles < period_cycles and self._pin_drives()
        self._queue(t, 0, pulse_width_cycles / self._fcy if present else None)

    def _on_relay(self, level, cycle) -> None:
        self._heard += 1
        self._queue(cycle / self._fcy + self.params.relay_operate_time_s, 1, self._direction(level))

    def _queue(self, t_s: float, kind: int, value) -> None:
        self._pending.append((t_s, kind, value))
        self._pending.sort(key=lambda e: e[0])   # short list; stable, so ties keep their order
        self._advance(self._mcu.sched.now / self._fcy)

    def _pin_drives(self) -> bool:
        """PWMxH is a PWM output (PENxH) and not overridden (OVDCON POVDxH = 1)."""
        sfr = self._mcu.sfr.values
        ch = self.channel
        return bool((sfr["PWMCON1"] >> (3 + ch)) & 1) and bool((sfr["OVDCON"] >> (8 + 2 * ch - 1)) & 1)

    def _pwm_config(self) -> tuple[int, int, int, int]:
        """What the pulse at the pin depends on besides the announced widths and periods:
        PTCON (on, prescale), PWMCON1 (PENxH, PMODx), OVDCON (override), DTCON1 (dead time)."""
        v = self._sfr_values
        return v["PTCON"], v["PWMCON1"], v["OVDCON"], v["DTCON1"]

    def _check(self) -> None:
        mcu = self._mcu
        now = mcu.sched.now
        t = now / self._fcy
        if (self._steady and not self._pending and self._heard == self._heard_at_check
                and mcu.pwm.on and self._pwm_config() == self._config_at_check):
            # The input is the pulse the last check saw: nothing announced since (widths,
            # periods, PTEN on), no configuration register changed (PTEN off, prescale, pin,
            # override, dead time), and that pulse was valid with the ESC armed. What the full
            # check would do then is note the time of this valid pulse: _advance with nothing
            # queued moves the input's time, _input's valid, armed, same-command path keeps
            # the last valid time. (Each check stays an event: the PWM announces no loss.)
            if t > self._t_s:
                self._t_s = t
            self._last_valid_s = self._t_s
        else:
            self._advance(t)
            pwm = mcu.pwm
            width = pwm.pulse_width_cycles(self.channel) if pwm.on else 0
            present = pwm.on and 0 < width < pwm.period_cycles and self._pin_drives()
            self._input(t, width / self._fcy if present else None)
            self._heard_at_check = self._heard
            self._config_at_check = self._pwm_config()
            self._steady = self._valid and self.armed and not self._pending
        mcu.sched.at(now + self._check_cycles, self._check)

    # -- the ESC's logic in time ----------------------------------------------------------------
    def _advance(self, t_s: float) -> None:
        """Apply the queued input changes due at or before t_s, each at its own time."""
        pend = self._pending
        while pend and pend[0][0] <= t_s:
            te, kind, value = pend.pop(0)
            if kind == 0:
                self._input(te, value)
            else:
                self._relay(te, value)
        if t_s > self._t_s:
            self._t_s = t_s

    def _relay(self, t_s: float, direction: int, forced: bool = False) -> None:
        if not forced:
            self._pin_direction = direction
            if self.fault is not None and self.fault.mode == "relay_stuck":
                return                     # the contacts do not move
        if direction == self.direction:
            return
        if abs(self.motor.speed(max(t_s, self._t_s))) > 0.05:
            self.stats["reversals_while_spinning"] += 1
        self.direction = direction
        self._drive(t_s)

    def command_of(self, pulse_s: float) -> float:
        p = self.params
        c = (pulse_s - p.stop_pulse_s) / (p.full_pulse_s - p.stop_pulse_s)
        return 0.0 if c < 0 else 1.0 if c > 1 else c

    def _input(self, t_s: float, pulse_s: float | None) -> None:
        """The input at t_s: a pulse of pulse_s seconds, or none (None)."""
        p = self.params
        t_s = max(t_s, self._t_s)
        valid = pulse_s is not None and p.min_valid_pulse_s <= pulse_s <= p.max_valid_pulse_s
        if pulse_s is not None and not valid and self._valid:
            self.stats["rejected_pulses"] += 1
        if valid:
            c = self.command_of(pulse_s)
            self._valid = True
            self._last_valid_s = t_s
            if not self.armed:
                if self._arming_since is not None and t_s - self._arming_since >= p.arm_time_s:
                    self.armed = True
                    self.stats["arms"] += 1
                if not self.armed:
                    if c < p.dead_band:
                        if self._arming_since is None:
                            self._arming_since = t_s
                    else:
                        self._arming_since = None
            if self.armed and c != self.command:
                self.command = c
                self._drive(t_s)
            return
        self._valid = False
        self._arming_since = None
        if self.armed and t_s - self._last_valid_s >= p.signal_timeout_s:
            self.armed = False
            self.stats["disarms"] += 1
            self.command = 0.0
            self._drive(t_s)

    def _drive(self, t_s: float) -> None:
        p = self.params
        c = self.command if self.armed else 0.0
        if self.fault is not None and self.fault.mode == "stuck_duty":
            c = self.fault.duty
        speed = 0.0 if c < p.dead_band else c ** (p.thrust_curve_exponent / 2.0)
        self.motor.set_target(max(t_s, self.motor.last_change_s), self.direction * speed)

    # -- output -----------------------------------------------------------------------------------
    def thrust_n(self, t_s: float) -> float:
        """Thrust (N, + = forward along body x) at t_s: the bench samples it at each plant step."""
        self._advance(t_s)
        if self._output:
            fault, _ = self._output.at(t_s)
            if fault is not None:
                return self.motor.thrust_n(t_s) * fault.thrust_factor
        return self.motor.thrust_n(t_s)

    def speed(self, t_s: float) -> float:
        """Signed normalised rotor speed at t_s (-1..1)."""
        self._advance(t_s)
        return self.motor.speed(t_s)
