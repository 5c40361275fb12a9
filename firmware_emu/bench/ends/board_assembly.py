"""The gondola's board as the bench builds it: every device of firmware_emu/devices/ on the pins
of firmware_emu/board.py, the radio links and the camera tracker on the bench's Wires, and the
thesis's firmware (firmware_emu/firmware/) loaded onto the MCU.

The devices are the devices engineer's GondolaDevices (firmware_emu/devices/gondola_devices.py);
this module adds the bench's Wires: UART2 <-> the GPS receiver (or nothing, with --gps), the two
radio links between the gondola's and the ground's ends, the camera tracker's line. Each device
gets its own seed, `device_seed(scenario seed, name)` with the names below, and the bench's
`truth_at`. Parameters come from the scenario's device sections via DeviceConfig.from_scenario
(checked by the devices' loaders, naming the field), and [gondola] for the firmware.

Fault targets (`[[faults.events]]`, bench/faults.py; docs/faults.md): the two radio links, and
one per device, each with its settings dataclass (FAULT_SETTINGS, checked at load, errors naming
`faults.events[i].<field>`). Each device owns its fault state (`device.set_fault(settings | None,
t_s)`); the board routes a target to its device and switches it at scheduler events on whole
cycles, `round(at_s x Fcy)` and `round(until_s x Fcy)`, so a fault starts at the same cycle on
every run.
"""
from __future__ import annotations

from plant.config import ScenarioError

from firmware_emu.devices import (CameraTracker, DeviceConfig, GondolaDevices, RadioFaults,
                                  make_radio)
from firmware_emu.devices.analog_fault import AnalogFault
from firmware_emu.devices.anemometer import AnemometerFault
from firmware_emu.devices.camera_tracker import CameraFault
from firmware_emu.devices.esc import MotorFault
from firmware_emu.devices.gps.faults import GpsFault
from firmware_emu.devices.hmc6352 import CompassFault
from firmware_emu.devices.mcu_faults import McuFault, McuResetInjector
from firmware_emu.devices.wind_vane import WindVaneFault
from firmware_emu.firmware import FirmwareParams, GondolaFirmware

from firmware_emu.bench.ends.board_base import Board

__all__ = ["GondolaBoard", "build_board", "DEVICE_SEED_NAMES", "FAULT_SETTINGS"]

DEVICE_SEED_NAMES = ("gyro", "accelerometer", "wind_vane", "anemometer", "compass", "gps", "esc1",
                     "esc2", "radio-down", "radio-up", "camera")


RADIO_TARGETS = ("radio-down", "radio-up")
#: fault target -> its settings (the keys of a [[faults.events]] besides at_s, until_s, target)
FAULT_SETTINGS = {"radio-down": RadioFaults, "radio-up": RadioFaults, "gps": GpsFault,
                  "compass": CompassFault, "anemometer": AnemometerFault,
                  "wind_vane": WindVaneFault, "gyro": AnalogFault, "accelerometer": AnalogFault,
                  "motor1": MotorFault, "motor2": MotorFault, "mcu": McuFault,
                  "camera": CameraFault}


class GondolaBoard(Board):
    """The devices and the firmware of one run; what the bench asks of a board."""

    fault_targets = tuple(FAULT_SETTINGS)
    plans_faults = True         # the radios decide a byte's fate when it is announced

    def __init__(self, ctx):
        s = ctx.scenario
        mcu = self.mcu = ctx.mcu
        w = ctx.wires
        config = self.config = DeviceConfig.from_scenario(s.data)
        if not ctx.emulate_gps and "gps" in s.data:
            raise ScenarioError("gps: the scenario configures the emulated receiver, but --gps "
                                "replaces it (drop one or the other)")
        self.devices = GondolaDevices(config, ctx.seed_of, ctx.truth_at).attach(mcu, gps=False)
        self.gps = None
        if ctx.emulate_gps:
            # connect() rather than attach(): the bench has wired UART2 to these Wires already
            self.gps = self.devices.gps.connect(mcu.sched, w.gps, w.gps_tx)
        self.esc1, self.esc2 = self.devices.esc1, self.devices.esc2
        self.radio_down, self.radio_up = make_radio(config.radio, ctx.seed_of)
        self.radio_down.connect(w.radio_down_gondola, w.radio_down_ground)
        self.radio_up.connect(w.radio_up_ground, w.radio_up_gondola)
        self.camera = CameraTracker(config.camera, ctx.seed_of("camera"), ctx.truth_at).attach(mcu.sched, w.camera)
        self.firmware = GondolaFirmware(mcu, FirmwareParams.from_table(s.section("gondola"), "gondola"))
        self.firmware.load()
        self._links = {"radio-down": self.radio_down, "radio-up": self.radio_up}
        d = self.devices
        self.mcu_resets = McuResetInjector(mcu)
        self._fault_devices = {"gps": self.gps, "compass": d.compass, "anemometer": d.anemometer,
                               "wind_vane": d.wind_vane, "gyro": d.gyro,
                               "accelerometer": d.accelerometer, "motor1": self.esc1,
                               "motor2": self.esc2, "mcu": self.mcu_resets, "camera": self.camera}
        self._faulted: set[str] = set()

    # -- what the bench asks ------------------------------------------------------------------------
    def thrust_n(self, t_s: float) -> tuple[float, float]:
        return self.esc1.thrust_n(t_s), self.esc2.thrust_n(t_s)

    def check_fault(self, target: str, settings: dict, label: str) -> None:
        if target == "gps" and self.gps is None:
            raise ScenarioError(f"{label}.target: gps: the emulated receiver is replaced by --gps, "
                                "so it has no faults to inject")
        FAULT_SETTINGS[target].from_table(settings, label)

    def schedule_fault(self, target: str, settings: dict, at_s: float, until_s: float | None) -> None:
        fault = FAULT_SETTINGS[target].from_table(settings, "faults")
        if target in RADIO_TARGETS:
            link = self._links[target]
            if until_s is None:
                link.set_faults(fault, at_s)
            else:
                link.schedule_faults(at_s, until_s, fault)
            return
        device = self._fault_devices[target]
        sched = self.mcu.sched
        fcy = self.mcu.fcy_hz
        self._faulted.add(target)
        sched.at(round(at_s * fcy), lambda: device.set_fault(fault, sched.now / fcy))
        if until_s is not None:
            sched.at(round(until_s * fcy), lambda: device.set_fault(None, sched.now / fcy))

    def uplink_listeners(self) -> list:
        return self.firmware.uplink.listeners

    def stats(self) -> dict:
        out = {"radio-down": dict(self.radio_down.stats), "radio-up": dict(self.radio_up.stats),
               "esc1": dict(self.esc1.stats), "esc2": dict(self.esc2.stats),
               "compass": dict(self.devices.compass.stats),
               "camera": {"frames_valid": self.camera.frames_valid,
                          "frames_invalid": self.camera.frames_invalid},
               "anemometer": {"pulses": self.devices.anemometer.pulses},
               "firmware": self.firmware.counters()}
        if self.gps is not None:
            out["gps"] = dict(self.gps.stats)
        if self._faulted:        # only in runs with device faults (clean runs' summaries stay)
            out["faults"] = self._fault_stats()
        return out

    def _fault_stats(self) -> dict:
        d = self.devices
        out = {}
        for target in sorted(self._faulted):
            if target == "gps":
                out[target] = dict(self.gps.fault_stats)
            elif target == "compass":
                out[target] = {"nacked": d.compass.stats.get("nacked", 0),
                               "bus_collisions": self.mcu.i2c.bus_collisions}
            elif target == "anemometer":
                out[target] = {"spurious_pulses": d.anemometer.spurious_pulses}
            elif target == "camera":
                out[target] = {"frames_not_sent": self.camera.frames_not_sent}
            elif target == "mcu":
                out[target] = {"resets": list(self.mcu_resets.resets)}
            else:
                out[target] = {}
        return out


def build_board(ctx) -> GondolaBoard:
    return GondolaBoard(ctx)
