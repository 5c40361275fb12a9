"""The bench: the MCU with its firmware and board devices, the plant in lockstep, the radio and
camera lines and whatever is at their far ends, all on one virtual clock.

    bench = Bench(scenario)                       # the scripted peer, the in-process plant
    bench.run()                                   # fast: virtual time as fast as it goes
    summary = bench.summary(wall_s)
    bench.close()

The wiring (docs/gondola.md "Wiring"):

    UART1 TX --radio-down@gondola--> [radio link down] --radio-down--> ground end
    UART1 RX <--radio-up------------ [radio link up]   <--radio-up@ground-- ground end
    UART2 RX <--gps--  GPS receiver (or --gps FILE|PORT) --gps-tx--> UART2 TX
    camera tracker --camera--> ground end
    ESCs: thrust_n(t_s) --lockstep--> plant --truth_at(t_s)--> every device

The ground end is an in-process peer in a PeerSlot (fast mode and `run --realtime`: the ground
station's core or the scripted peer, peers/registry.py) or the pseudo-terminals of serve mode
(serve.py).

Time moves in `run()`'s loop: `mcu.run_until(next stop)`, where the stops are the peer slot's
slices (10 ms, on the virtual grid, so a paced run feeds its peer exactly as a fast one) and,
when a pacer is given, its slices too (wall-clock locking; I/O services run there). Every
service sees the lines exactly up to its cycle.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Callable

from firmware_emu import board as wiring
from firmware_emu.mcu import MCU, Clock, Wire
from firmware_emu.mcu.trace.probes import attach_probes
from firmware_emu.mcu.trace.vcd_export import export_vcd
from groundstation.flightlog.partial_file import finish_partial, partial_path
from plant.config import plant_from_scenario
from protocol import link, ubx

from firmware_emu.bench.kernel.faults import FaultSchedule, faults_from_scenario
from firmware_emu.bench.ends.hil_gps import UbxReplay, gps_source_kind
from firmware_emu.bench.kernel.line import LineReceiver
from firmware_emu.bench.kernel.lockstep import Lockstep, step_cycles_for
from firmware_emu.bench.kernel.pacer import Pacer
from firmware_emu.bench.kernel.params import bench_params_from_table
from firmware_emu.bench.kernel.audit import PacketAudit
from firmware_emu.bench.ends.peers import PeerSlot
from firmware_emu.bench.ends.peers.ground_station import stated_references
from firmware_emu.bench.ends.peers.registry import make_peer
from firmware_emu.bench.ends.plant_driver import InProcessPlant, PtyPlant
from firmware_emu.bench.kernel.scenario import Scenario
from firmware_emu.bench.kernel.seeds import device_seed
from firmware_emu.bench.outputs.summary import ErrorStats, interrupt_table, link_counts, summary_params_from_table
from firmware_emu.bench.kernel.taps import Tap
from firmware_emu.bench.kernel.truth_feed import TruthFeed

__all__ = ["Bench", "Wires", "BoardContext", "PLANT_MODES"]

PLANT_MODES = ("inprocess", "pty")
# the board's names for the MCU's pins, shown in the VCD's GTKWave save file (board.py)
PIN_ALIASES = {wiring.RELAY_MOTOR1: "relay_motor1", wiring.RELAY_MOTOR2: "relay_motor2",
               wiring.LED_GPS_FIX: "led_gps_fix", wiring.LED_STATUS: "led_status",
               wiring.PWM_MOTOR1: "esc1", wiring.PWM_MOTOR2: "esc2", "IC1": "anemometer",
               "U1TX": "to_radio", "U1RX": "from_radio", "U2TX": "to_gps", "U2RX": "from_gps",
               "SCL": "compass_scl", "SDA": "compass_sda"}


@dataclass
class Wires:
    """Every serial line of the rig (firmware_emu.mcu.Wire), by stream name."""

    radio_down_gondola: Wire     # UART1 TX -> radio
    radio_up_gondola: Wire       # radio -> UART1 RX
    radio_down_ground: Wire      # radio -> ground station
    radio_up_ground: Wire        # ground station -> radio
    gps: Wire                    # GPS receiver -> UART2 RX
    gps_tx: Wire                 # UART2 TX -> GPS receiver
    camera: Wire                 # camera tracker -> ground station

    @classmethod
    def create(cls, fcy_hz: int) -> "Wires":
        return cls(*(Wire(n, fcy_hz) for n in ("radio-down@gondola", "radio-up", "radio-down",
                                               "radio-up@ground", "gps", "gps-tx", "camera")))

    def by_stream(self) -> dict[str, tuple[Wire, float]]:
        r, g = wiring.RADIO_BAUD, wiring.GPS_BAUD
        return {"radio-down": (self.radio_down_ground, r), "radio-down@gondola": (self.radio_down_gondola, r),
                "radio-up": (self.radio_up_gondola, r), "radio-up@ground": (self.radio_up_ground, r),
                "gps": (self.gps, g), "gps-tx": (self.gps_tx, g), "camera": (self.camera, r)}


@dataclass
class BoardContext:
    """What the board (devices + firmware) is built from."""

    mcu: MCU
    scenario: Scenario
    truth_at: Callable
    wires: Wires
    seed_of: Callable[[str], int]     # device name -> its seed
    emulate_gps: bool                 # False: --gps drives the gps wire instead


class Bench:
    def __init__(self, scenario: Scenario, *, plant: str = "inprocess", peer=None,
                 ground: str = "peer", make_board: Callable | None = None,
                 taps: dict[str, str] | None = None, vcd: str | None = None,
                 gps: str | None = None, timeline: str | None = None, trace: str | None = None):
        """`ground`: "peer" (an in-process peer in the PeerSlot; `peer` defaults to the one
        `--peer auto` picks: the scripted peer for `[[script]]`, else the ground station's core
        for `[groundstation]`) or "external" (serve mode attaches ptys to the ground ends).
        `make_board(BoardContext)`: builds devices and firmware (default: the gondola's).
        `vcd`, `timeline`: write the MCU's waveforms (VCD + GTKWave save file) and its interrupt
        timeline (Chrome trace-event JSON) at close(), from the event trace kept at `trace`
        (default: the VCD's, else the timeline's name + ".mcutrace"); `trace` alone keeps just
        the trace (firmware_emu.testing reads it)."""
        if plant not in PLANT_MODES:
            raise ValueError(f"--plant: expected one of {', '.join(PLANT_MODES)}, got {plant!r}")
        self.scenario = scenario
        self.params = bench_params_from_table(scenario.section("bench"))
        plant_setup = plant_from_scenario(scenario.data, scenario.seed)    # the plant's sections, checked here
        #                                                       whichever process will fly them
        self.mcu = MCU(Clock(wiring.CRYSTAL_HZ, wiring.PLL))
        fcy = self.fcy_hz = self.mcu.fcy_hz
        step_cycles_for(self.params.plant_step_s, fcy)
        self.slice_cycles = step_cycles_for(self.params.peer_slice_s, fcy, "bench.peer_slice_s")
        self.wires = Wires.create(fcy)
        self.mcu.uart1.connect(tx=self.wires.radio_down_gondola, rx=self.wires.radio_up_gondola)
        self.mcu.uart2.connect(tx=self.wires.gps_tx, rx=self.wires.gps)
        self.feed = TruthFeed(self.params.truth)
        self.faults = FaultSchedule(faults_from_scenario(scenario))
        # the GPS line: emulated receiver, or a log / a port
        self.gps_spec = gps
        self.gps_replay = None
        self.gps_port = None
        if gps is not None:
            if gps_source_kind(gps) == "file":
                self.gps_replay = UbxReplay(gps, self.mcu.sched, self.wires.gps, fcy)
            else:
                from firmware_emu.bench.ends.hil_gps import SerialGps
                self.gps_port = SerialGps(gps, self.wires.gps, self.wires.gps_tx, fcy)
        if make_board is None:
            from firmware_emu.bench.ends.board_assembly import build_board as make_board
        ctx = BoardContext(self.mcu, scenario, self.feed.truth_at, self.wires,
                           lambda name: device_seed(scenario.seed, name), gps is None)
        self.board = make_board(ctx)
        self.faults.check(self.board)
        # the ground end
        self.ground = ground
        self.peer = None
        self.slot = None
        epochs = None
        if ground == "peer":
            self.peer = peer if peer is not None else make_peer("auto", scenario)
            self.slot = PeerSlot(self.peer, self.wires.radio_down_ground, self.wires.camera,
                                 self.wires.radio_up_ground, fcy, self.slice_cycles)
            refs = self.peer.references
            epochs = self.peer.reference_epochs
        elif ground == "external":
            static = stated_references(scenario)
            refs = lambda t_s: static    # noqa: E731
        else:
            raise ValueError(f"ground: expected 'peer' or 'external', got {ground!r}")
        self.summary_params = summary_params_from_table(scenario.section("summary"))
        self.errors = ErrorStats(refs if refs is not None else (lambda t_s: (None, None)),
                                 self.summary_params, epochs)
        # the trust audit: packets each receiver accepted against what its sender sent
        self.audits: dict[str, PacketAudit] = {}
        now = lambda: self.mcu.sched.now     # noqa: E731
        if self.peer is not None:
            down = None                 # made only for a peer that reports what it accepts

            def delivered(port, packet, t_s):
                if port == "radio":
                    down.delivered(packet)
            if self.peer.add_packet_listener(delivered):
                down = self.audits["radio-down"] = PacketAudit(
                    "radio-down", self.wires.radio_down_gondola, wiring.RADIO_BAUD,
                    link.LinkParser("down"), now, fcy)
        uplink_listeners = self.board.uplink_listeners()
        if uplink_listeners is not None:
            up = self.audits["radio-up"] = PacketAudit(
                "radio-up", self.wires.radio_up_ground, wiring.RADIO_BAUD,
                link.LinkParser("up"), now, fcy)
            uplink_listeners.append(up.delivered)
        # monitors: the bench's own view of the GPS line (the peer does not see it)
        self._gps_monitor = LineReceiver(self.wires.gps, wiring.GPS_BAUD)
        self._gps_parser = ubx.UbxParser()
        # taps and trace
        self.taps = []
        streams = self.wires.by_stream()
        for stream, path in (taps or {}).items():
            wire, baud = streams[stream]
            self.taps.append(Tap(stream, wire, baud, path))
        self.vcd = vcd
        self.timeline = timeline
        self.trace_path = trace or next((p + ".mcutrace" for p in (vcd, timeline) if p), None)
        self._trace_path = None
        # the plant
        self.plant_mode = plant
        self.plant = (InProcessPlant(scenario, self.params.plant_step_s) if plant == "inprocess"
                      else PtyPlant(scenario, self.params.plant_step_s))
        self.lockstep = Lockstep(self.mcu.sched, fcy, self.plant, self.params.plant_step_s,
                                 self.feed, self.board.thrust_n,
                                 hull_length_m=plant_setup.params.airship.length_m)
        self.lockstep.recorders.append(self.errors.record)
        self.services: list[Callable[[int], None]] = []     # run at every pacer slice (I/O)
        if self.gps_port is not None:      # a live receiver is read at every slice, in any paced mode
            self.services.append(self.gps_port.service)
        self._next_slice = self.slice_cycles
        self.started = False
        self.closed = False

    # -- running -----------------------------------------------------------------------------------
    def start(self) -> None:
        if self.started:
            return
        self.started = True
        if self.trace_path is not None:
            self._trace_path = self.trace_path
            tr = self.mcu.trace_to(self._trace_path, pwm_edges=True)     # the ESC pulses too
            attach_probes(self.mcu, tr)       # UART pins, FIFO depths, idle and busy-waits
        self.lockstep.start()            # truth for [0, step] before anything can ask
        self.faults.start(self.mcu.sched, self.fcy_hz, self.board)
        if self.gps_replay is not None:
            self.gps_replay.start()
        self.mcu.power_on()

    @property
    def now_cycle(self) -> int:
        return self.mcu.sched.now

    @property
    def now_s(self) -> float:
        return self.mcu.sched.now / self.fcy_hz

    def run(self, duration_s: float | None = None, pacer: Pacer | None = None,
            stop: Callable[[], bool] | None = None) -> None:
        """Run to `duration_s` of virtual time (default: the scenario's; None with `stop`:
        until `stop()` says so). With a pacer, locked to the wall clock."""
        self.start()
        if duration_s is None and stop is None:
            duration_s = self.scenario.duration_s
        end = None if duration_s is None else round(duration_s * self.fcy_hz)
        sched = self.mcu.sched
        run_until = self.mcu.run_until
        pace_cycles = None
        next_pace = None
        if pacer is not None:
            # pacing stops need not be exact: they change when things happen on the wall clock,
            # never what happens on virtual time
            pace_cycles = max(1, round(pacer.slice_s * self.fcy_hz))
            next_pace = (sched.now // pace_cycles + 1) * pace_cycles
            if pacer.start_wall is None:
                pacer.start(self.now_s)
        slot = self.slot
        audits = list(self.audits.values())
        while True:
            now = sched.now
            if end is not None and now >= end:
                break
            if stop is not None and stop():
                break
            nxt = self._next_slice
            if next_pace is not None and next_pace < nxt:
                nxt = next_pace
            if end is not None and end < nxt:
                nxt = end
            if pacer is not None:
                pacer.wait_until(nxt / self.fcy_hz)
            run_until(nxt)
            if nxt == self._next_slice:
                if slot is not None:
                    slot.service(nxt)
                for audit in audits:        # on the slice grid, whatever the pacing
                    audit.drain()
                self._next_slice += self.slice_cycles
            if nxt == next_pace:
                for s in self.services:
                    s(nxt)
                next_pace += pace_cycles
            self._drain(nxt)

    def _drain(self, cycle: int) -> None:
        for tap in self.taps:
            tap.flush(cycle)
        data = self._gps_monitor.take(cycle)
        if data:
            self._gps_parser.feed(data)

    # -- results -----------------------------------------------------------------------------------
    def summary(self, wall_s: float | None = None, mode: str = "fast", pacer: Pacer | None = None) -> dict:
        mcu = self.mcu
        st = mcu.stats()
        simulated_s = mcu.sched.now / self.fcy_hz
        peer_links = self.peer.link_stats() if self.peer is not None else {}
        imu = self.peer.last_imu if self.peer is not None else None
        links = {
            "radio-down": {"bytes_sent_by_gondola": self.wires.radio_down_gondola.frames_sent,
                           "bytes_at_ground": self.wires.radio_down_ground.frames_sent},
            "radio-up": {"bytes_sent_by_ground": self.wires.radio_up_ground.frames_sent,
                         "bytes_at_gondola": self.wires.radio_up_gondola.frames_sent},
            "camera": {"bytes": self.wires.camera.frames_sent},
            "gps": {"bytes": self.wires.gps.frames_sent, "monitor": link_counts(self._gps_parser.stats)},
        }
        if "radio" in peer_links:
            links["radio-down"]["peer"] = link_counts(peer_links["radio"])
        if "camera" in peer_links:
            links["camera"]["peer"] = link_counts(peer_links["camera"])
        if imu is not None:   # the firmware's own counts, as its latest IMU packet reported them
            links["radio-up"]["firmware"] = {"good": imu["cmd_good"], "bad": imu["cmd_bad"]}
            links["gps"]["firmware"] = {"good": imu["gps_good"], "bad": imu["gps_bad"],
                                        "uart_overruns": imu["uart_overruns"]}
            fw = self.board.firmware
            if fw is not None and fw.boot_count > 1:
                # the PIC reset: its counters restarted; the bench's tally goes on
                total = fw.counters_since_power_on()
                links["radio-up"]["firmware"] = {
                    "good": total["cmd_good"], "bad": total["cmd_bad"], "resets": fw.boot_count - 1,
                    "since_reset": links["radio-up"]["firmware"]}
                links["gps"]["firmware"] = {
                    "good": total["gps_good"], "bad": total["gps_bad"],
                    "uart_overruns": total["uart1_overruns"] + total["uart2_overruns"],
                    "resets": fw.boot_count - 1, "since_reset": links["gps"]["firmware"]}
        out = {
            "scenario": {"name": self.scenario.name, "description": self.scenario.description,
                         "seed": self.scenario.seed, "duration_s": self.scenario.duration_s,
                         "file": str(self.scenario.path) if self.scenario.path else None,
                         "overrides": list(self.scenario.overrides)},
            "mode": mode,
            "simulated_s": simulated_s,
            "wall_s": wall_s,
            "real_time_factor": (simulated_s / wall_s) if wall_s else None,
            "plant": {"driver": self.plant_mode, "step_s": self.params.plant_step_s,
                      "steps": self.lockstep.k, "truth": self.params.truth,
                      "truth_requests": self.feed.requests,
                      "truth_future_requests": self.feed.future_requests,
                      "truth_stale_requests": self.feed.stale_requests},
            "errors": self.errors.to_dict(),
            "links": links,
            "interrupts": interrupt_table(st, {"U1RX": mcu.uart1.rx_overruns,
                                               "U2RX": mcu.uart2.rx_overruns}),
            "cpu": {"load": st.cpu_load, "idle_share": st.idle_share, "max_nesting": st.max_nesting,
                    "elapsed_cycles": st.elapsed_cycles, "fcy_hz": st.fcy_hz},
            "overruns": {"uart1_oerr": mcu.uart1.rx_overruns, "uart2_oerr": mcu.uart2.rx_overruns,
                         "uart1_ferr": mcu.uart1.rx_framing_errors, "uart2_ferr": mcu.uart2.rx_framing_errors,
                         "uart1_tx_overflows": mcu.uart1.tx_overflows,
                         "uart2_tx_overflows": mcu.uart2.tx_overflows,
                         "missed_interrupts": sum(s.missed for s in st.sources.values())},
            "trust": {name: a.stats for name, a in self.audits.items()},
            "faults": self.faults.stats(),
            "board": self.board.stats(),
            "peer": self.peer.stats() if self.peer is not None else None,
            "taps": {t.stream: {"file": os.path.basename(t.path), "bytes": t.bytes} for t in self.taps},
        }
        if self.gps_replay is not None:
            out["gps_source"] = self.gps_replay.stats()
        elif self.gps_port is not None:
            out["gps_source"] = self.gps_port.stats()
        if pacer is not None:
            out["pacer"] = pacer.stats()
        return out

    def close(self) -> None:
        if self.closed:
            return
        self.closed = True
        now = self.mcu.sched.now
        for tap in self.taps:
            tap.close(now)
        try:
            self.plant.close()
        finally:
            if self.gps_port is not None:
                self.gps_port.close()
            if self._trace_path is not None:
                self.mcu.stop_trace()
                if self.vcd is not None:
                    export_vcd(self._trace_path, partial_path(self.vcd), pin_aliases=PIN_ALIASES,
                               named=self.vcd)
                    finish_partial(self.vcd)
                if self.timeline is not None:
                    from firmware_emu.mcu.trace.perfetto_export import export_timeline
                    export_timeline(self._trace_path, partial_path(self.timeline),
                                    entry_latency_cycles=self.mcu.cpu.entry_latency_cycles)
                    finish_partial(self.timeline)
            self.board.close()

