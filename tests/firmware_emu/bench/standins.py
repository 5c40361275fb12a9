"""Minimal stand-ins for the board (devices + firmware), for the bench's own tests.

They exercise every path of the bench (lockstep thrust, truth_at, the radio in both directions,
the camera and GPS lines, faults) with behaviour simple enough to predict exactly:
- firmware: T1 every 20 ms sends an IMU packet whose gyro field is the truth's yaw rate (so the
  bytes depend on the plant), U1RX parses uplink packets; a MOTORS packet sets the thrust
  command (per mille of 2 N), which the ESC stand-in returns with no lag.
- radio: each byte is re-sent on the far wire `latency_cycles` later; the "radio-down" fault
  target `drop_every = N` drops every Nth byte.
- camera: a TRACK packet every 20 ms (x = north position in cm, clamped); GPS: a NAV-POSLLH
  frame every 250 ms on the gps wire.
"""
from __future__ import annotations

from firmware_emu.bench.ends.board_base import Board
from firmware_emu.mcu import IDLE
from plant.config import ScenarioError
from protocol import camera as camera_proto
from protocol import link, ubx

RADIO_LATENCY_CYCLES = 7373            # ~1 ms


class Forwarder:
    """One-way radio stand-in between two Wires."""

    def __init__(self, src, dst, latency_cycles=RADIO_LATENCY_CYCLES):
        self.dst = dst
        self.latency = latency_cycles
        self.drop_every = 0
        self.n = 0
        self.dropped = 0
        src.connect(self._frame, self._retract)

    def _frame(self, f):
        self.n += 1
        if self.drop_every and self.n % self.drop_every == 0:
            self.dropped += 1
            return
        self.dst.send(f.start_cycle + self.latency, f.byte, f.baud)

    def _retract(self, from_cycle):
        self.dst.retract(from_cycle + self.latency)


class StandInBoard(Board):
    fault_targets = ("radio-down",)

    def __init__(self, ctx):
        self.ctx = ctx
        mcu = self.mcu = ctx.mcu
        w = ctx.wires
        self.down = Forwarder(w.radio_down_gondola, w.radio_down_ground)
        self.up = Forwarder(w.radio_up_ground, w.radio_up_gondola)
        self.truth_at = ctx.truth_at
        self.command = (0, 0)
        self.cmd_good = 0
        self.cmd_bad = 0
        self.truth_calls = 0
        self._load_firmware()
        fcy = mcu.fcy_hz
        sched = mcu.sched
        self._camera_frame = 0

        def camera():
            t = sched.now / fcy
            tr = ctx.truth_at(t)
            x = min(999, max(0, 500 + round(tr.position_ned_m[0] * 100)))
            pkt = camera_proto.encode(time_ms=round(t * 1000) & 0xFFFFFFFF,
                                      frame=self._camera_frame & 0xFFFF, x_px=x, y_px=500,
                                      vx_px_s=0, vy_px_s=0, valid=1)
            self._camera_frame += 1
            w.camera.send_bytes(sched.now, pkt, 115200)
            sched.after(round(0.02 * fcy), camera)
        sched.at(round(0.005 * fcy), camera)

        self._itow = 0
        if ctx.emulate_gps:
            def gps():
                self._itow += 250
                frame = ubx.encode("NAV-POSLLH", iTOW=self._itow, lon=188644000, lat=-339328000,
                                   height=100000, hMSL=100000, hAcc=4000, vAcc=6000)
                w.gps.send_bytes(sched.now, frame, 57600)
                sched.after(round(0.25 * fcy), gps)
            sched.at(round(0.1 * fcy), gps)

    def _load_firmware(self):
        mcu = self.mcu
        s = mcu.sfr
        u1 = mcu.uart1
        parser = link.LinkParser("up")
        fcy = mcu.fcy_hz
        state = {"seq": 0, "tick": 0}

        def main():
            s.PR1 = 2303
            s.T1CON = 0x8020                  # 20 ms
            s.U1BRG = 3
            s.U1MODE = 0x8000
            s.U1STA = 0x0400
            s.U2BRG = 7
            s.U2MODE = 0x8000
            s.IEC0 = (1 << 3) | (1 << 9)      # T1, U1RX
            s.set_field("IPC0", "T1IP", 3)
            s.set_field("IPC2", "U1RXIP", 5)   # above T1: commands are not lost while T1 sends
            yield 100
            while True:
                yield IDLE

        def t1():
            s.bit.T1IF = 0
            state["tick"] += 1
            t = mcu.sched.now / fcy
            self.truth_calls += 1
            r_dps = self.truth_at(t).rates_body_rps[2] * 57.29577951308232
            gyro = min(1023, max(0, int((2.5 + 0.0125 * r_dps) * 1024 / 5)))
            pkt = link.encode("IMU", seq=state["seq"] & 0xFF, status=0, tick=state["tick"] & 0xFFFF,
                              accel_x_raw=512, accel_y_raw=512, gyro_raw=gyro, gyro_temp_raw=512,
                              vane_raw=0, compass_tenths_deg=0, anemo_period_ticks=0,
                              motor1_permille=self.command[0], motor2_permille=self.command[1],
                              cmd_good=self.cmd_good & 0xFFFF, cmd_bad=self.cmd_bad & 0xFFFF,
                              gps_good=0, gps_bad=0, reset_cause=1, uart_overruns=0)
            state["seq"] += 1
            yield 20
            for b in pkt:
                yield u1.tx_not_full
                u1.write_byte(b)
                yield 4

        def u1rx():
            s.bit.U1RXIF = 0
            while s.read("U1STA") & 1:
                before = parser.stats
                for p in parser.feed(bytes((u1.read_byte(),))):
                    if p.name == "MOTORS":
                        self.command = (p.fields["motor1_permille"], p.fields["motor2_permille"])
                    self.cmd_good += 1
                after = parser.stats
                self.cmd_bad += sum(after[k] - before[k] for k in
                                    ("checksum_errors", "stop_errors", "field_errors"))
                yield 10

        mcu.load(main, {"T1": t1, "U1RX": u1rx})

    def thrust_n(self, t_s):
        return (self.command[0] * 0.002, self.command[1] * 0.002)

    def check_fault(self, target, settings, label):
        for k, v in settings.items():
            if k != "drop_every":
                raise ScenarioError(f"{label}.{k}: unknown setting (known: drop_every)")
            if not isinstance(v, int) or v < 1:
                raise ScenarioError(f"{label}.drop_every: expected an integer >= 1, got {v!r}")

    def set_fault(self, target, settings, t_s):
        self.down.drop_every = 0 if settings is None else settings["drop_every"]

    def stats(self):
        return {"radio_down_dropped": self.down.dropped, "cmd_good": self.cmd_good}
