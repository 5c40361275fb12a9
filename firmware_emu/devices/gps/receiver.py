"""u-blox ANTARIS 4 receiver (RCB-4H, thesis 3.2.7, 4.1.8) on the gondola's UART2, UBX only.

Output. Navigation epochs fall on multiples of the measurement period in GPS time (iTOW a
multiple of `meas_rate_ms`, 250 ms = 4 Hz by default), from `boot_time_s` on. At each epoch the
receiver samples the truth, computes its solution (navigation.py) and, `output_offset_s` later,
sends the epoch's enabled messages back to back in class/id order (NAV-POSLLH, NAV-SOL,
NAV-VELNED, NAV-TIMEGPS). A message is enabled on this port by its CFG-MSG rate r: it goes out
every r-th solution (0 = off). Messages that do not fit the transmit buffer
(`tx_buffer_bytes`, counted in bytes not yet on the line) are dropped and counted, as a receiver
whose port is too slow for its output does.

Input (UART2 TX -> the receiver's RX), parsed with protocol.ubx.UbxParser; every CFG message is
answered with ACK-ACK or ACK-NAK, `response_delay_s` after it arrived:
- CFG-RATE: measRate >= `min_meas_rate_ms` (ANTARIS 4: 4 Hz at most), navRate = 1 (the only
  value these receivers take), timeRef 0 or 1; the next epoch falls on the new grid.
- CFG-MSG (per-port, 8 bytes), CFG-MSG (this port, 3 bytes), CFG-MSG poll (2 bytes): the
  messages this model produces (NAV-POSLLH, NAV-VELNED, NAV-SOL, NAV-TIMEGPS); others are NAKed
  (a real receiver would accept them and send messages this model cannot).
- CFG-PRT for this port (`port_id`, UART1 of the receiver): 8N1 only (other modes are NAKed:
  a Wire carries 8N1 frames), baud one of 4800..115200, the protocol masks (inUbx off: input is
  ignored from then on; outUbx off: nothing is sent). The new baud applies at once, to the
  ACK-ACK and to everything not yet on the line (u-blox: "host data reception parameters may
  have to be changed to be able to receive future messages, including the acknowledge message
  resulting from the CFG-PRT message"). CFG-PRT for another port is stored and ACKed.
  CFG-PRT poll (1 byte portID, or empty = this port) answers CFG-PRT.
- polls of CFG-RATE and of the NAV messages (empty payloads) answer with the message; polls
  of CFG messages are ACKed after the answer.
- other CFG messages: NAK; anything else: ignored (counted).
Bytes whose baud differs from the receiver's by more than `baud_tolerance` are lost as framing
errors (counted). The receiver is its own power domain: an MCU reset does not touch it.

Fault target `gps`: `set_fault(GpsFault | None, t_s)` (gps/faults.py lists the modes); the
epoch, the output and the restart read it at the cycle they happen.
"""
from __future__ import annotations

from collections import deque
from typing import Callable

from protocol import ubx
from protocol.ubx_messages import BY_NAME

from firmware_emu.devices.gps.faults import GpsFault
from firmware_emu.devices.gps.navigation import OUTPUT_ORDER, Navigator, Solution
from firmware_emu.devices.noise import sequential_generator
from firmware_emu.devices.gps.params import SUPPORTED_BAUDS, GpsParams
from firmware_emu.devices.serial_tx import SerialTransmitter
from firmware_emu.mcu.wire import Wire

__all__ = ["UbloxReceiver"]

MODE_8N1 = 0x08D0          # CFG-PRT mode: 8 data bits, no parity, 1 stop bit (bit 4 reserved = 1)
_MODE_MASK = 0x3EC0        # charLen 7:6, parity 11:9, nStopBits 13:12
_NAV_KEYS = {(BY_NAME[n].msg_class, BY_NAME[n].msg_id): n for n in OUTPUT_ORDER}
_RATE_FIELDS = ("rateDDC", "rateUART1", "rateUART2", "rateUSB", "rateSPI")


class UbloxReceiver:
    def __init__(self, params: GpsParams = GpsParams(), seed: int = 0,
                 truth_at: Callable | None = None) -> None:
        if truth_at is None:
            raise ValueError("UbloxReceiver: truth_at is required (a function t_s -> plant.Truth)")
        self.params = p = params
        self.truth_at = truth_at
        self.nav = Navigator(p, seed)
        self._power_on_config(p.baud)
        self.last_solution: Solution | None = None
        self.solutions = 0
        self.stats = {"epochs": 0, "messages_sent": 0, "tx_dropped_messages": 0, "acks": 0,
                      "naks": 0, "rx_frames": 0, "rx_ignored": 0, "rx_framing_errors": 0,
                      "baud_changes": 0}
        self._sched = None
        self._epoch_h = None
        self._rx_pending: deque = deque()
        self.fault: GpsFault | None = None
        self._fault_cycle = 0
        self._fault_rng = sequential_generator(seed, "gps.faults")
        self._no_fix_until_cycle = None      # after a restart: no fix before this cycle
        self._generation = 0
        self._restart_cycle = 0
        self.fault_stats = {"bytes_lost": 0, "bytes_corrupted": 0, "restarts": 0}

    def _power_on_config(self, baud: int) -> None:
        """The configuration the receiver starts with (its flash): rates, ports, the parser."""
        p = self.params
        self.meas_rate_ms = p.meas_rate_ms
        self.time_ref = 1
        # CFG-MSG rates per port (DDC, UART1, UART2, USB, SPI); only port_id's matter here
        self.rates = {name: [0] * 5 for name in OUTPUT_ORDER}
        for name, rate in zip(OUTPUT_ORDER, (p.posllh_rate, p.sol_rate, p.velned_rate, p.timegps_rate)):
            self.rates[name][p.port_id] = rate
        # CFG-PRT of every port: (mode, baud, inProtoMask, outProtoMask)
        self.ports = {i: (MODE_8N1, baud, 0x0007, 0x0003) for i in range(5)}
        self.baud = baud
        self.in_ubx = True
        self.out_ubx = True
        self.parser = ubx.UbxParser()

    # -- faults (gps/faults.py) -----------------------------------------------------------------
    fault_settings = GpsFault

    def set_fault(self, fault: GpsFault | None, t_s: float) -> None:
        """Fault target `gps` from now (None: back to normal); a "reset" restarts the receiver now."""
        now = self._sched.now
        if fault is not None and fault.mode == "reset":
            self._restart(now, fault.baud or self.params.baud)
            self.fault = None
            return
        self.fault = fault
        self._fault_cycle = now

    def _restart(self, now: int, baud: int) -> None:
        p = self.params
        self.fault_stats["restarts"] += 1
        if self._epoch_h is not None:
            self._epoch_h.cancel()
            self._epoch_h = None
        self._generation += 1            # the output of an epoch before the restart is void
        self.fault_stats["bytes_lost"] += self.tx.drop_waiting()
        self._power_on_config(baud)
        if self.tx.baud != baud:
            self.tx.set_baud(baud)
        self._restart_cycle = now
        self._no_fix_until_cycle = now + round(p.time_to_first_fix_s * self._fcy)
        self._schedule_next_epoch(now + round(p.boot_time_s * self._fcy))

    def _faulty_solution(self, now: int, t: float, truth) -> Solution:
        f = self.fault
        since_s = (now - self._fault_cycle) / self._fcy
        if f is not None and f.mode == "jump":
            sol = self.nav.solve(t, truth, f.jump_ned_m, f.velocity_jump_ned_mps)
        elif f is not None and f.mode == "drift":
            sol = self.nav.solve(t, truth, tuple(v * since_s for v in f.drift_ned_mps), f.drift_ned_mps)
        else:
            sol = self.nav.solve(t, truth)
        if f is not None and f.mode == "no_fix":
            lost = int(f.sv_loss_per_s * since_s)
            sol = sol._replace(fix=False, no_fix_type=f.fix_type,
                               num_sv=max(min(f.min_num_sv, sol.num_sv), sol.num_sv - lost))
        if self._no_fix_until_cycle is not None and now < self._no_fix_until_cycle:
            ttff = self.params.time_to_first_fix_s
            t_boot = (now - self._restart_cycle) / self._fcy
            sol = sol._replace(fix=False, num_sv=min(3, sol.num_sv, int(4 * t_boot / ttff)) if ttff > 0 else 0)
        return sol

    def _faulty_bytes(self, data: bytes) -> bytes:
        f = self.fault
        rng = self._fault_rng
        if f.mode == "outage":
            self.fault_stats["bytes_lost"] += len(data)
            return b""
        if f.mode == "drop":
            keep = rng.random(len(data)) >= f.drop_probability
            out = bytes(b for b, k in zip(data, keep) if k)
            self.fault_stats["bytes_lost"] += len(data) - len(out)
            return out
        if f.mode == "corrupt":
            flips = rng.random((len(data), 8)) < f.bit_error_rate
            out = bytearray(data)
            for i in flips.any(axis=1).nonzero()[0]:
                mask = sum(1 << k for k in range(8) if flips[i, k])
                out[i] ^= mask
                self.fault_stats["bytes_corrupted"] += 1
            return bytes(out)
        return data

    # -- wiring ---------------------------------------------------------------------------------
    def attach(self, mcu) -> "UbloxReceiver":
        """Power up on two new Wires connected to the MCU's UART2: `tx_wire` (the receiver's
        output, into UART2 RX) and `rx_wire` (UART2's output, into the receiver). A caller that
        wires UART2 itself (taps, hardware in the loop) uses `connect` instead."""
        tx_wire = Wire("gps", mcu.fcy_hz)
        rx_wire = Wire("gps-rx", mcu.fcy_hz)
        mcu.uart2.connect(tx=rx_wire, rx=tx_wire)
        return self.connect(mcu.sched, tx_wire, rx_wire)

    def connect(self, sched, tx_wire: Wire, rx_wire: Wire | None = None) -> "UbloxReceiver":
        """Power up on `sched`, sending on `tx_wire` and listening on `rx_wire`."""
        self._sched = sched
        self._fcy = tx_wire.fcy_hz
        self.tx_wire, self.rx_wire = tx_wire, rx_wire
        self.tx = SerialTransmitter(tx_wire, sched, self.baud)
        if rx_wire is not None:
            rx_wire.connect(self._on_rx_frame, self._on_rx_retract)
        self._power_on_cycle = sched.now
        self._schedule_next_epoch(sched.now + round(self.params.boot_time_s * self._fcy))
        return self

    def _t(self, cycle: int) -> float:
        return (cycle - self._power_on_cycle) / self._fcy

    def _cycle(self, t_s: float) -> int:
        return self._power_on_cycle + round(t_s * self._fcy)

    # -- epochs ---------------------------------------------------------------------------------
    def _schedule_next_epoch(self, not_before_cycle: int) -> None:
        """The first epoch (iTOW a multiple of the measurement period) at or after the cycle."""
        if self._epoch_h is not None:
            self._epoch_h.cancel()
        t_ms = -(-(self._t(not_before_cycle) * 1000.0) // 1)     # whole ms, rounded up
        tow = self.params.start_tow_ms + int(t_ms)
        rate = self.meas_rate_ms
        tow_epoch = -(-tow // rate) * rate
        cycle = self._cycle((tow_epoch - self.params.start_tow_ms) / 1000.0)
        self._epoch_h = self._sched.at(max(cycle, self._sched.now), self._epoch)

    def _epoch(self) -> None:
        self._epoch_h = None
        now = self._sched.now
        t = self._t(now)
        if self.fault is None and self._no_fix_until_cycle is None:
            sol = self.nav.solve(t, self.truth_at(now / self._fcy))
        else:
            sol = self._faulty_solution(now, t, self.truth_at(now / self._fcy))
        self.last_solution = sol
        k = self.solutions
        self.solutions += 1
        self.stats["epochs"] += 1
        port = self.params.port_id
        names = [n for n in OUTPUT_ORDER if self.rates[n][port] and k % self.rates[n][port] == 0]
        if names:
            # queued when the output starts, not at the epoch: bytes are announced on the wire
            # only a message ahead (a UART that is being reset or enabled loses no more)
            self._sched.at(now + round(self.params.output_offset_s * self._fcy),
                           lambda g=self._generation: g == self._generation and self._send_at(
                               b"".join(self.nav.encode(n, sol) for n in names),
                               self._sched.now, count=len(names)))
        self._schedule_next_epoch(now + 1)

    def _send_at(self, data: bytes, cycle: int, count: int = 1) -> None:
        if not self.out_ubx:
            return
        if self.fault is not None:
            data = self._faulty_bytes(data)
            if not data:
                return
        if self.tx.backlog() + len(data) > self.params.tx_buffer_bytes:
            self.stats["tx_dropped_messages"] += count
            return
        self.tx.send(data, cycle)
        self.stats["messages_sent"] += count

    # -- input ----------------------------------------------------------------------------------
    def _on_rx_frame(self, frame) -> None:
        end = frame.start_cycle + round(self.tx_wire.frame_cycles(frame.baud))
        h = self._sched.at(max(end, self._sched.now), lambda f=frame: self._rx_byte(f))
        self._rx_pending.append((frame.start_cycle, h))

    def _on_rx_retract(self, from_cycle: int) -> None:
        keep = deque()
        for start, h in self._rx_pending:
            if start >= from_cycle:
                h.cancel()
            else:
                keep.append((start, h))
        self._rx_pending = keep

    def _rx_byte(self, frame) -> None:
        if self._rx_pending and self._rx_pending[0][0] == frame.start_cycle:
            self._rx_pending.popleft()
        if abs(frame.baud / self.baud - 1.0) > self.params.baud_tolerance:
            self.stats["rx_framing_errors"] += 1
            return
        for f in self.parser.feed(bytes((frame.byte,))):
            self.stats["rx_frames"] += 1
            self._handle(f)

    def _reply(self, data: bytes) -> None:
        self._send_at(data, self._sched.now + round(self.params.response_delay_s * self._fcy))

    def _ack(self, frame, ok: bool) -> None:
        self.stats["acks" if ok else "naks"] += 1
        self._reply(ubx.encode("ACK-ACK" if ok else "ACK-NAK", clsID=frame.msg_class,
                               msgID=frame.msg_id))

    def _handle(self, frame) -> None:
        if not self.in_ubx:
            self.stats["rx_ignored"] += 1
            return
        name, fields = frame.name, frame.fields
        key = (frame.msg_class, frame.msg_id)
        if key in _NAV_KEYS and not frame.payload:              # NAV poll
            sol = self.last_solution or self.nav.solve(self._t(self._sched.now),
                                                       self.truth_at(self._sched.now / self._fcy))
            self._reply(self.nav.encode(_NAV_KEYS[key], sol))
            return
        if frame.msg_class != 0x06:
            self.stats["rx_ignored"] += 1
            return
        if fields is None and name == "CFG-PRT" and not frame.payload:
            name, fields = "CFG-PRT-POLL", {"portID": self.params.port_id}
        if fields is None:
            self._ack(frame, False)
            return
        handler = {
            "CFG-RATE": self._cfg_rate, "CFG-RATE-POLL": self._cfg_rate_poll,
            "CFG-MSG": self._cfg_msg, "CFG-MSG-RATE": self._cfg_msg_rate,
            "CFG-MSG-POLL": self._cfg_msg_poll, "CFG-PRT": self._cfg_prt,
            "CFG-PRT-POLL": self._cfg_prt_poll,
        }.get(name)
        if handler is None:
            self._ack(frame, False)
            return
        handler(frame, fields)

    # -- CFG ------------------------------------------------------------------------------------
    def _cfg_rate(self, frame, f) -> None:
        ok = (f["measRate"] >= self.params.min_meas_rate_ms and f["navRate"] == 1
              and f["timeRef"] in (0, 1))
        if ok:
            self.meas_rate_ms = f["measRate"]
            self.time_ref = f["timeRef"]
            self._schedule_next_epoch(self._sched.now + 1)
        self._ack(frame, ok)

    def _cfg_rate_poll(self, frame, f) -> None:
        self._reply(ubx.encode("CFG-RATE", measRate=self.meas_rate_ms, navRate=1, timeRef=self.time_ref))
        self._ack(frame, True)

    def _message_name(self, f) -> str | None:
        return _NAV_KEYS.get((f["msgClass"], f["msgID"]))

    def _cfg_msg(self, frame, f) -> None:
        name = self._message_name(f)
        if name is not None:
            self.rates[name] = [f[r] for r in _RATE_FIELDS]
        self._ack(frame, name is not None)

    def _cfg_msg_rate(self, frame, f) -> None:
        name = self._message_name(f)
        if name is not None:
            self.rates[name][self.params.port_id] = f["rate"]
        self._ack(frame, name is not None)

    def _cfg_msg_poll(self, frame, f) -> None:
        name = self._message_name(f)
        if name is not None:
            rates = dict(zip(_RATE_FIELDS, self.rates[name]))
            self._reply(ubx.encode("CFG-MSG", msgClass=f["msgClass"], msgID=f["msgID"], **rates))
        self._ack(frame, name is not None)

    def _cfg_prt(self, frame, f) -> None:
        port = f["portID"]
        if port not in self.ports:
            self._ack(frame, False)
            return
        ok = (f["mode"] & _MODE_MASK) == (MODE_8N1 & _MODE_MASK) and f["baudRate"] in SUPPORTED_BAUDS
        if not ok:
            self._ack(frame, False)
            return
        self.ports[port] = (f["mode"], f["baudRate"], f["inProtoMask"], f["outProtoMask"])
        if port == self.params.port_id:
            self.in_ubx = bool(f["inProtoMask"] & 1)
            self.out_ubx = bool(f["outProtoMask"] & 1)
            if f["baudRate"] != self.baud:
                self.baud = f["baudRate"]
                self.tx.set_baud(self.baud)
                self.stats["baud_changes"] += 1
        self._ack(frame, True)

    def _cfg_prt_poll(self, frame, f) -> None:
        port = f["portID"]
        if port not in self.ports:
            self._ack(frame, False)
            return
        mode, baud, inp, out = self.ports[port]
        self._reply(ubx.encode("CFG-PRT", portID=port, txReady=0, mode=mode, baudRate=baud,
                               inProtoMask=inp, outProtoMask=out, flags=0))
        self._ack(frame, True)
