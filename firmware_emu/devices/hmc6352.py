"""Honeywell HMC6352 two-axis compass as an I2C slave (thesis 3.2.6, 4.1.5; REFERENCE section 3).

Datasheet facts used (Honeywell HMC6352, 2006; factory EEPROM values as read from a part by the
RobTillaart/HMC6352 library's dump):
- 7-bit address 0x21 (0x42 write, 0x43 read); EEPROM 0x00 holds the 8-bit form 0x42.
- Commands, their arguments and execution times:
    'A' 0x41 get data (measure, compensate, compute heading)  6 ms   -> 2 bytes, MSB first
    'w' 0x77 write EEPROM  (address, data)                     70 us
    'r' 0x72 read EEPROM   (address)                           70 us  -> 1 byte
    'G' 0x47 write RAM     (address, data)                     70 us
    'g' 0x67 read RAM      (address)                           70 us  -> 1 byte
    'S' 0x53 sleep 10 us;  'W' 0x57 wake 100 us;  'O' 0x4F update bridge offsets 6 ms;
    'C' 0x43 enter user calibration 10 us;  'E' 0x45 exit calibration 14 ms;
    'L' 0x4C save the RAM op mode byte to EEPROM 125 us.
  "All response data (reads) are context sensitive to the last command (write) sent."
- EEPROM: 00 slave address (0x42), 01/02 magnetometer X offset MSB/LSB, 03/04 Y offset MSB/LSB,
  05 time delay (1 ms), 06 number of summed measurements (1..16, factory 4), 07 software version
  (6 in the dumped part), 08 operation mode byte (0x50). The model answers 0 for other addresses.
- RAM 0x74: operation mode byte, copied from EEPROM 08 at power-up: bits 1:0 mode (0 standby,
  1 query, 2 continuous), bit 4 periodic set/reset, bits 6:5 continuous rate (1, 5, 10, 20 Hz).
  RAM 0x4E: output mode, 0 at power-up: 0 heading (tenths of a degree 0..3599), 1/2 raw
  magnetometer X/Y, 3/4 magnetometer X/Y (raw minus the offsets), two's complement.
- Standby: a measurement only on 'A'. Query: a fresh measurement starts after each read, so the
  next read has data at once. Continuous: measurements at the rate, reads return the latest.
- User calibration: between 'C' and 'E' the part is turned through at least one full circle; it
  takes the offsets that centre the X and Y readings (hard-iron compensation) and stores them in
  EEPROM 01..04.

Decisions where the datasheet is silent (stated, and tested):
- A read before a measurement (or a 'g'/'r' result) is ready returns the previous contents of the
  output register: the new value replaces it only when its execution time has passed. Reading
  before any measurement returns 0x0000.
- Commands arriving while a previous one is still executing are ignored (ACKed, counted in
  `stats["ignored_busy"]`). Asleep, only 'W' is obeyed; calibrating, only 'E'.
- A command executes at the STOP (or repeated START) that ends its write transaction.
- Calibration mode samples the field at `calibration_sample_hz` (20 Hz, the fastest measurement
  rate); 'E' stores (max + min) / 2 of each axis, rounded, as the offsets.
- The magnetic model: a horizontal field of `field_counts` towards magnetic north (declination
  east-positive from true north), a vertical component from `inclination_deg` (default 0: no
  tilt error; about -65 deg at Stellenbosch gives a 2-axis compass's tilt error), a body-fixed
  hard-iron offset, and noise per axis scaled so that heading noise is `heading_noise_deg` rms
  at 4 summed measurements (x sqrt(4 / n) otherwise). Offsets, hard iron and raw outputs are in
  the model's magnetometer counts.

Fault target `compass` (`CompassFault`, switched at a scheduler event):
- "no_ack": the part answers nothing: its address is NACKed (a dead part, a broken wire);
- "stuck": every reading gives the same heading (`heading_tenths`, or -1: the output register
  as it was when the fault began), as a part whose bridge has latched does;
- "slow": a measurement ('A') takes `measure_ms` instead of 6 ms (a part out of specification);
  reads before it is done get the previous output register (as for any early read);
- "sda_low", "scl_low": the part holds that bus line low (a slave stuck mid-byte): the I2C
  module sees every master event collide (SDA) or never end (SCL): mcu/peripherals/i2c.py.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from firmware_emu import board
from firmware_emu.devices.frames import ned_to_body
from firmware_emu.devices.noise import sequential_generator
from firmware_emu.devices.params import DeviceParams, require
from firmware_emu.mcu.peripherals.i2c import I2CSlave

__all__ = ["CompassParams", "CompassFault", "HMC6352", "EXEC_TIME_S", "RAM_OP_MODE",
           "RAM_OUTPUT_MODE"]

RAM_OP_MODE = 0x74
RAM_OUTPUT_MODE = 0x4E
EEPROM_ADDRESS, EEPROM_X_OFFSET, EEPROM_Y_OFFSET = 0x00, 0x01, 0x03
EEPROM_TIME_DELAY, EEPROM_SUMMED, EEPROM_VERSION, EEPROM_OP_MODE = 0x05, 0x06, 0x07, 0x08

# command byte -> (name, number of argument bytes, execution time in seconds)
EXEC_TIME_S = {
    0x41: ("get data", 0, 6e-3),          # 'A'
    0x77: ("write EEPROM", 2, 70e-6),     # 'w'
    0x72: ("read EEPROM", 1, 70e-6),      # 'r'
    0x47: ("write RAM", 2, 70e-6),        # 'G'
    0x67: ("read RAM", 1, 70e-6),         # 'g'
    0x53: ("sleep", 0, 10e-6),            # 'S'
    0x57: ("wake", 0, 100e-6),            # 'W'
    0x4F: ("update offsets", 0, 6e-3),    # 'O'
    0x43: ("enter calibration", 0, 10e-6),  # 'C'
    0x45: ("exit calibration", 0, 14e-3),   # 'E'
    0x4C: ("save op mode", 0, 125e-6),      # 'L'
}
CONTINUOUS_RATES_HZ = (1.0, 5.0, 10.0, 20.0)
MODE_STANDBY, MODE_QUERY, MODE_CONTINUOUS = 0, 1, 2


@dataclass(frozen=True)
class CompassParams(DeviceParams):
    i2c_address7: int = board.COMPASS_I2C_ADDR7
    declination_deg: float = 0.0              # magnetic north's azimuth from true north, east +
    inclination_deg: float = 0.0              # dip of the field; 0 = no tilt error
    field_counts: float = 500.0               # horizontal field in magnetometer counts
    hard_iron_x_counts: float = 0.0           # body-fixed offset (magnetised parts nearby)
    hard_iron_y_counts: float = 0.0
    heading_noise_deg: float = 0.3            # rms at 4 summed measurements
    # factory EEPROM (the dumped part's values); offsets = a calibration already stored
    eeprom_op_mode: int = 0x50
    eeprom_x_offset_counts: int = 0
    eeprom_y_offset_counts: int = 0
    eeprom_summed_measurements: int = 4
    eeprom_time_delay_ms: int = 1
    eeprom_software_version: int = 6
    calibration_sample_hz: float = 20.0

    def check(self, section: str) -> None:
        require(section, "i2c_address7", 0 <= self.i2c_address7 <= 0x7F, "must be a 7-bit address",
                self.i2c_address7)
        require(section, "field_counts", self.field_counts > 0, "must be > 0", self.field_counts)
        require(section, "heading_noise_deg", self.heading_noise_deg >= 0, "must be >= 0",
                self.heading_noise_deg)
        require(section, "inclination_deg", -90 < self.inclination_deg < 90,
                "must be between -90 and 90", self.inclination_deg)
        require(section, "eeprom_op_mode", 0 <= self.eeprom_op_mode <= 0xFF, "must be a byte",
                self.eeprom_op_mode)
        for name in ("eeprom_x_offset_counts", "eeprom_y_offset_counts"):
            v = getattr(self, name)
            require(section, name, -0x8000 <= v <= 0x7FFF, "must fit a signed 16-bit value", v)
        require(section, "eeprom_summed_measurements", 1 <= self.eeprom_summed_measurements <= 16,
                "must be 1..16", self.eeprom_summed_measurements)
        for name in ("eeprom_time_delay_ms", "eeprom_software_version"):
            v = getattr(self, name)
            require(section, name, 0 <= v <= 0xFF, "must be a byte", v)
        require(section, "calibration_sample_hz", self.calibration_sample_hz > 0, "must be > 0",
                self.calibration_sample_hz)


COMPASS_FAULT_MODES = ("no_ack", "stuck", "slow", "sda_low", "scl_low")


@dataclass(frozen=True)
class CompassFault(DeviceParams):
    mode: str = "no_ack"
    heading_tenths: int = -1                 # stuck: the value read (-1: what it read last)
    measure_ms: float = 30.0                 # slow: time of one 'A' measurement

    def check(self, section: str) -> None:
        require(section, "mode", self.mode in COMPASS_FAULT_MODES,
                f"must be one of {', '.join(COMPASS_FAULT_MODES)}", self.mode)
        require(section, "heading_tenths", -1 <= self.heading_tenths <= 3599,
                "must be -1 (the last reading) or 0..3599", self.heading_tenths)
        require(section, "measure_ms", self.measure_ms > EXEC_TIME_S[0x41][2] * 1e3,
                "must be longer than the datasheet's 6 ms", self.measure_ms)


def _s16(msb: int, lsb: int) -> int:
    v = (msb << 8) | lsb
    return v - 0x10000 if v & 0x8000 else v


class HMC6352(I2CSlave):
    """The compass on the I2C bus. `attach(mcu)` powers it up and puts it on the bus."""

    def __init__(self, params: CompassParams = CompassParams(), seed: int = 0,
                 truth_at: Callable | None = None) -> None:
        if truth_at is None:
            raise ValueError("HMC6352: truth_at is required (a function t_s -> plant.Truth)")
        self.params = p = params
        self.truth_at = truth_at
        self._rng = sequential_generator(seed, "compass.noise")
        self.eeprom = bytearray(256)
        self.eeprom[EEPROM_ADDRESS] = (p.i2c_address7 << 1) & 0xFF
        self.eeprom[EEPROM_X_OFFSET:EEPROM_X_OFFSET + 2] = (p.eeprom_x_offset_counts & 0xFFFF).to_bytes(2, "big")
        self.eeprom[EEPROM_Y_OFFSET:EEPROM_Y_OFFSET + 2] = (p.eeprom_y_offset_counts & 0xFFFF).to_bytes(2, "big")
        self.eeprom[EEPROM_TIME_DELAY] = p.eeprom_time_delay_ms
        self.eeprom[EEPROM_SUMMED] = p.eeprom_summed_measurements
        self.eeprom[EEPROM_VERSION] = p.eeprom_software_version
        self.eeprom[EEPROM_OP_MODE] = p.eeprom_op_mode
        self.ram = bytearray(256)
        self.stats = {"commands": 0, "measurements": 0, "reads": 0, "early_reads": 0,
                      "ignored_busy": 0, "ignored_asleep": 0, "bad_commands": 0,
                      "calibration_samples": 0}
        self._sched = None
        self._fcy = None
        self._i2c = None
        self.fault: CompassFault | None = None
        self._stuck_output: bytes | None = None
        self._dec = math.radians(p.declination_deg)
        self._tan_inc = math.tan(math.radians(p.inclination_deg))

    # -- power and modes ------------------------------------------------------------------------
    def attach(self, mcu) -> "HMC6352":
        mcu.i2c.attach(self.params.i2c_address7, self)
        self._i2c = mcu.i2c
        self.power_up(mcu.sched, mcu.fcy_hz)
        return self

    fault_settings = CompassFault

    def set_fault(self, fault: CompassFault | None, t_s: float) -> None:
        """Fault target `compass` from now (None: back to normal)."""
        old, self.fault = self.fault, fault
        self._stuck_output = None
        if fault is not None and fault.mode == "stuck":
            self._settle(self._sched.now)
            self._stuck_output = (self._output if fault.heading_tenths < 0
                                  else fault.heading_tenths.to_bytes(2, "big"))
        for mode, line in (("sda_low", "SDA"), ("scl_low", "SCL")):
            was = old is not None and old.mode == mode
            now_held = fault is not None and fault.mode == mode
            if was != now_held and self._i2c is not None:
                self._i2c.hold_low(line, now_held)

    def power_up(self, sched, fcy_hz: float) -> None:
        """Power-on state: RAM op mode from EEPROM 08, heading output, empty output register."""
        self._sched = sched
        self._fcy = fcy_hz
        now = sched.now
        self.ram[RAM_OP_MODE] = self.eeprom[EEPROM_OP_MODE]
        self.ram[RAM_OUTPUT_MODE] = 0
        self.asleep = False
        self.calibrating = False
        self._busy_until = now
        self._write: list[int] = []
        self._write_open = False
        self._reading = False
        self._read_i = 0
        self._read_bytes = b""
        self._read_is_data = False
        self._output = b"\x00\x00"         # the output register (what a read returns)
        self._pending: tuple[int, bytes] | None = None   # (ready cycle, value) being computed
        self._context_data = True          # the next read returns measurement data
        self._generation = 0               # invalidates scheduled continuous/calibration events
        self._cal = None
        self._apply_op_mode(now)

    @property
    def op_mode(self) -> int:
        return self.ram[RAM_OP_MODE] & 3

    @property
    def continuous_rate_hz(self) -> float:
        return CONTINUOUS_RATES_HZ[(self.ram[RAM_OP_MODE] >> 5) & 3]

    def _cycles(self, seconds: float) -> int:
        return max(1, round(seconds * self._fcy))

    def _apply_op_mode(self, now: int) -> None:
        self._generation += 1
        if self.asleep:
            return
        if self.op_mode == MODE_QUERY:
            self._measure(now)
        elif self.op_mode == MODE_CONTINUOUS:
            self._schedule_continuous(now, self._generation)

    def _schedule_continuous(self, at: int, generation: int) -> None:
        def tick():
            if generation != self._generation or self.asleep:
                return
            self._measure(self._sched.now)
            self._schedule_continuous(self._sched.now + self._cycles(1.0 / self.continuous_rate_hz),
                                      generation)
        self._sched.at(at, tick)

    # -- the measurement ------------------------------------------------------------------------
    def field_counts(self, t_s: float) -> tuple[float, float]:
        """The sensor's X and Y readings at t_s (hard iron included, offsets not removed)."""
        p = self.params
        truth = self.truth_at(t_s)
        h = p.field_counts
        b_ned = (h * math.cos(self._dec), h * math.sin(self._dec), h * self._tan_inc)
        bx, by, _ = ned_to_body(b_ned, truth.roll_rad, truth.pitch_rad, truth.yaw_rad)
        summed = max(1, self.eeprom[EEPROM_SUMMED])
        sigma = h * math.radians(p.heading_noise_deg) * math.sqrt(4.0 / min(summed, 16))
        nx, ny = self._rng.standard_normal(2) if sigma > 0 else (0.0, 0.0)
        return (bx + p.hard_iron_x_counts + sigma * float(nx),
                by + p.hard_iron_y_counts + sigma * float(ny))

    def offsets_counts(self) -> tuple[int, int]:
        e = self.eeprom
        return (_s16(e[EEPROM_X_OFFSET], e[EEPROM_X_OFFSET + 1]),
                _s16(e[EEPROM_Y_OFFSET], e[EEPROM_Y_OFFSET + 1]))

    def _output_value(self, raw_x: float, raw_y: float) -> int:
        mode = self.ram[RAM_OUTPUT_MODE] & 7
        ox, oy = self.offsets_counts()
        if mode == 1:
            return round(raw_x) & 0xFFFF
        if mode == 2:
            return round(raw_y) & 0xFFFF
        if mode == 3:
            return round(raw_x - ox) & 0xFFFF
        if mode == 4:
            return round(raw_y - oy) & 0xFFFF
        heading_deg = math.degrees(math.atan2(-(raw_y - oy), raw_x - ox)) % 360.0
        return round(heading_deg * 10.0) % 3600

    def _measure(self, now: int) -> None:
        raw_x, raw_y = self.field_counts(now / self._fcy)
        value = self._output_value(raw_x, raw_y)
        self.stats["measurements"] += 1
        self._settle(now)
        f = self.fault
        exec_s = f.measure_ms * 1e-3 if f is not None and f.mode == "slow" else EXEC_TIME_S[0x41][2]
        out = value.to_bytes(2, "big")
        if self._stuck_output is not None:
            out = self._stuck_output
        self._pending = (now + self._cycles(exec_s), out)

    def _settle(self, now: int) -> None:
        """Publish a finished measurement into the output register."""
        p = self._pending
        if p is not None and now >= p[0]:
            self._output = p[1]
            self._pending = None

    # -- commands -------------------------------------------------------------------------------
    def _execute(self, data: list[int], now: int) -> None:
        if not data:
            return
        cmd = data[0]
        info = EXEC_TIME_S.get(cmd)
        if info is None or len(data) != 1 + info[1]:
            self.stats["bad_commands"] += 1
            return
        if now < self._busy_until:
            self.stats["ignored_busy"] += 1
            return
        if self.asleep and cmd != 0x57:
            self.stats["ignored_asleep"] += 1
            return
        if self.calibrating and cmd != 0x45:
            self.stats["ignored_busy"] += 1
            return
        self.stats["commands"] += 1
        exec_s = info[2]
        if cmd == 0x41 and self.fault is not None and self.fault.mode == "slow":
            exec_s = self.fault.measure_ms * 1e-3
        self._busy_until = now + self._cycles(exec_s)
        ready = self._busy_until
        # reads answer the last command: a memory byte after 'r'/'g', measurement data otherwise
        self._context_data = cmd not in (0x72, 0x67)
        if cmd == 0x41:                                   # 'A'
            self._measure(now)
        elif cmd in (0x72, 0x67):                         # 'r', 'g'
            memory = self.eeprom if cmd == 0x72 else self.ram
            self._settle(now)
            self._byte_result = (ready, memory[data[1]])
        elif cmd == 0x77:                                 # 'w'
            self.eeprom[data[1]] = data[2]
        elif cmd == 0x47:                                 # 'G'
            self.ram[data[1]] = data[2]
            if data[1] == RAM_OP_MODE:
                self._apply_op_mode(now)
        elif cmd == 0x53:                                 # 'S'
            self.asleep = True
            self._generation += 1
        elif cmd == 0x57:                                 # 'W'
            if self.asleep:
                self.asleep = False
                self._apply_op_mode(ready)
        elif cmd == 0x4C:                                 # 'L'
            self.eeprom[EEPROM_OP_MODE] = self.ram[RAM_OP_MODE]
        elif cmd == 0x43:                                 # 'C'
            self._start_calibration(now)
        elif cmd == 0x45:                                 # 'E'
            self._end_calibration()
        # 'O' (update bridge offsets): busy for 6 ms; the model has no bridge drift to remove

    def _start_calibration(self, now: int) -> None:
        self.calibrating = True
        self._generation += 1
        generation = self._generation
        self._cal = [math.inf, -math.inf, math.inf, -math.inf]
        step = self._cycles(1.0 / self.params.calibration_sample_hz)

        def sample():
            if generation != self._generation or not self.calibrating:
                return
            x, y = self.field_counts(self._sched.now / self._fcy)
            c = self._cal
            c[0], c[1] = min(c[0], x), max(c[1], x)
            c[2], c[3] = min(c[2], y), max(c[3], y)
            self.stats["calibration_samples"] += 1
            self._sched.at(self._sched.now + step, sample)
        self._sched.at(now, sample)

    def _end_calibration(self) -> None:
        self.calibrating = False
        c = self._cal
        if c is not None and c[0] <= c[1]:
            ox = max(-0x8000, min(0x7FFF, round((c[0] + c[1]) / 2)))
            oy = max(-0x8000, min(0x7FFF, round((c[2] + c[3]) / 2)))
            self.eeprom[EEPROM_X_OFFSET:EEPROM_X_OFFSET + 2] = (ox & 0xFFFF).to_bytes(2, "big")
            self.eeprom[EEPROM_Y_OFFSET:EEPROM_Y_OFFSET + 2] = (oy & 0xFFFF).to_bytes(2, "big")
        self._cal = None
        self._apply_op_mode(self._sched.now)

    # -- the I2CSlave protocol (docs/mcu.md) ----------------------------------------------------
    def _end_write(self, cycle: int) -> None:
        if self._write_open:
            self._write_open = False
            data, self._write = self._write, []
            self._execute(data, cycle)

    def i2c_address(self, read, cycle):
        if self.fault is not None and self.fault.mode == "no_ack":
            self.stats["nacked"] = self.stats.get("nacked", 0) + 1
            return False
        self._end_write(cycle)               # a repeated START ends the write before it
        if read:
            self._reading = True
            self._read_i = 0
            self.stats["reads"] += 1
            if self._context_data:
                self._settle(cycle)
                if self._pending is not None:
                    self.stats["early_reads"] += 1
                self._read_bytes = self._output
                self._read_is_data = True
            else:
                ready, value = self._byte_result
                if cycle < ready:
                    self.stats["early_reads"] += 1
                    self._read_bytes = self._output[:1]
                else:
                    self._read_bytes = bytes((value,))
                self._read_is_data = False
        else:
            self._reading = False
            self._write_open = True
            self._write = []
        return True

    def i2c_write(self, byte, cycle):
        self._write.append(byte & 0xFF)
        return True

    def i2c_read(self, cycle):
        i = self._read_i
        self._read_i += 1
        return self._read_bytes[i] if i < len(self._read_bytes) else 0xFF

    def i2c_master_ack(self, ack, cycle):
        pass

    def i2c_stop(self, cycle):
        if self._reading:
            self._reading = False
            was_data = self._read_is_data and self._read_i > 0
            if was_data and self.op_mode == MODE_QUERY and not self.asleep and not self.calibrating:
                self._measure(cycle)
        else:
            self._end_write(cycle)
