"""GondolaFirmware: the thesis's gondola firmware (section 4.1) on the emulated dsPIC30F4011.

    from firmware_emu.mcu import MCU
    from firmware_emu.firmware import GondolaFirmware, FirmwareParams

    mcu = MCU()
    fw = GondolaFirmware(mcu, FirmwareParams())
    fw.load()              # main and the ISRs onto the MCU
    mcu.power_on()
    mcu.run_for(1.0)

The firmware's RAM (the C's globals) is the state of the parts below; `main` re-initialises it
at every reset, as crt0 does. The parts, one concern each:
  boot.py       main: start-up configuration and the LED loop
  telemetry.py  T1: the IMU packet
  analog.py     T2, ADC: the scans and their averages
  anemometer.py IC1, T3: the pulse period
  motors.py     the ESC outputs and relays; PWM: the command watchdog
  uplink.py     U1RX: command parsing and dispatch
  gps.py        U2RX: UBX parsing and the GPS packet
  downlink.py   the TX ring buffer; U1TX: draining it
  compass.py    the HMC6352 driver; MI2C: its bus state machine
"""
from __future__ import annotations

from .. import board
from .analog import AnalogInputs
from .anemometer import Anemometer
from .boot import main_routine
from .compass import CompassDriver
from .downlink import DownlinkRing
from .gps import GpsForwarder
from .hal import Hal
from .isr import declared_isrs
from .motors import Motors
from .params import FirmwareParams
from .telemetry import Telemetry
from .uplink import Uplink


#: The counters the summary tallies across resets (docs/faults.md "link counters across a reset").
CARRIED_COUNTERS = ("cmd_good", "cmd_bad", "gps_good", "gps_bad", "uart1_overruns", "uart2_overruns")


class GondolaFirmware:
    def __init__(self, mcu, params: FirmwareParams | None = None):
        if params is None:
            params = FirmwareParams()
        if not isinstance(params, FirmwareParams):
            raise TypeError(f"GondolaFirmware: params must be a FirmwareParams, got {params!r}")
        self.mcu = mcu
        self.hal = Hal(mcu)
        self.params = params
        #: the "artificially slow ISR" option: routine name -> extra cycles per run
        self.extra_cycles = {params.slow_routine: params.slow_routine_cycles} \
            if params.slow_routine and params.slow_routine_cycles else {}
        self.busy_wait_downlink = params.downlink == "busy_wait"
        self.led_bits = {pin: (f"LAT{pin[1]}", 1 << int(pin[2:]))
                         for pin in (board.LED_GPS_FIX, board.LED_STATUS)}
        # boot information (kept across resets for inspection; the C keeps only reset_cause)
        self.boot_count = 0
        self.rcon_at_boot = None
        self.reset_cause = "unknown"
        self.configured_cycle = None
        # the bench's tally of the link counters over earlier boots (the RAM's restart at reset)
        self.counters_before_reset = dict.fromkeys(CARRIED_COUNTERS, 0)
        self.ring = DownlinkRing(self)
        self.analog = AnalogInputs(self)
        self.anemometer = Anemometer(self)
        self.motors = Motors(self)
        self.compass = CompassDriver(self)
        self.uplink = Uplink(self)
        self.gps = GpsForwarder(self)
        self.telemetry = Telemetry(self)
        self._loaded = False

    # -- loading ---------------------------------------------------------------------------------
    def parts(self) -> tuple:
        """The firmware's parts: one concern each, with its RAM (init_ram) and its `@isr`s."""
        return (self.analog, self.anemometer, self.motors, self.compass, self.uplink, self.gps,
                self.telemetry, self.ring)

    def isrs(self) -> dict:
        """Interrupt source name -> ISR (generator function), from the parts' `@isr` declarations
        (isr.py), each built once with the "artificially slow ISR" option's extra cycles."""
        out = {}
        hal = self.hal
        for part in self.parts():
            for decl in declared_isrs(part):
                if decl.source in out:
                    raise ValueError(f"two ISRs declared for {decl.source}")
                out[decl.source] = decl.bind(part, hal.clear_flag, hal.source(decl.source),
                                             self.extra_cycles.get(decl.source, 0))
        return out

    def load(self) -> "GondolaFirmware":
        """Put main and the ISRs on the MCU (flash them); call before `mcu.power_on()`."""
        self.mcu.load(main_routine(self), self.isrs())
        self._loaded = True
        return self

    def init_ram(self):
        """crt0's work: every global back to its initial value (called by main at each reset)."""
        if self.boot_count:
            now = self.counters()
            for name in CARRIED_COUNTERS:
                self.counters_before_reset[name] += now[name]
        self.configured_cycle = None
        self.ring.init_ram(self.params.tx_ring_bytes)
        for part in (self.analog, self.anemometer, self.motors, self.compass, self.uplink, self.gps,
                     self.telemetry):
            part.init_ram()

    # -- called by the parts ------------------------------------------------------------------------
    def note_overrun(self):
        self.telemetry.uart_overrun_latch = True

    def note_dropped_packet(self):
        self.telemetry.tick_overrun_latch = True

    # -- inspection --------------------------------------------------------------------------------
    def counters_since_power_on(self) -> dict:
        """The link counters over every boot (the bench's tally; the firmware's restart at reset)."""
        now = self.counters()
        return {name: self.counters_before_reset[name] + now[name] for name in CARRIED_COUNTERS}

    def counters(self) -> dict:
        """The firmware's counters since the latest reset (what the IMU packet reports, and more)."""
        up, gps, tel, ring = self.uplink, self.gps, self.telemetry, self.ring
        return {
            "boot_count": self.boot_count,
            "reset_cause": self.reset_cause,
            "ticks": tel.tick,
            "imu_packets_built": tel.packets_built,
            "imu_packets_dropped": tel.packets_dropped,
            "gps_packets_sent": gps.epochs_sent,
            "gps_packets_dropped": gps.epochs_dropped,
            "downlink_bytes_sent": ring.bytes_sent,
            "cmd_good": up.good,
            "cmd_bad": up.bad,
            "commands": dict(up.by_name),
            "gps_good": gps.good,
            "gps_bad": gps.bad,
            "uart1_overruns": up.overruns,
            "uart2_overruns": gps.overruns,
            "motor_timeouts": self.motors.timeouts,
            "compass_readings": self.compass.readings,
            "compass_failures": self.compass.failures,
            "compass_busy_skips": self.compass.busy_skips,
            "anemometer_pulses": self.anemometer.pulses,
            "anemometer_timeouts": self.anemometer.timeouts,
        }
