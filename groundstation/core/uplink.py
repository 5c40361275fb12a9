"""The ground station's packets to the gondola (docs/architecture.md "The wires": radio-up).

MOTORS carries the current command and its own counter; HEARTBEAT the ground station's clock in
ms and a counter; RESET_PIC and RESET_COMPASS their magic words (a valid-checksum accident
cannot reset anything).

Packets are decided (queued, with the instant they were decided at) as the core's time moves
and handed out by `take()`, the core's tick: repeats decided since the last tick are
coalesced, only the latest MOTORS and the latest HEARTBEAT go out, so a rarely called tick
never bursts stale commands; one-shots (resets) all go, in order. A packet's sequence number
is assigned when it is handed out, so coalescing leaves no gaps.
"""
from __future__ import annotations

import bisect
from typing import Any

from protocol import link

from groundstation.control.mixing import MotorCommand
from groundstation.core.log_sink import LogSink


class Uplink:
    """Encodes uplink packets, keeping each packet type's sequence counter, and the queue of
    packets decided but not yet handed out."""

    def __init__(self) -> None:
        self.motors_seq = 0
        self.heartbeat_seq = 0
        self.sent: dict[str, int] = {"MOTORS": 0, "HEARTBEAT": 0, "RESET_PIC": 0, "RESET_COMPASS": 0}
        # decided but not yet handed out: (t_us, kind, what)
        self._queue: list[tuple[int, str, Any]] = []
        # what was handed out, for the plausibility of the gondola's counters: per take(), the
        # last packet's instant and the totals of packets and bytes up to it (the last minute)
        self._times: list[int] = []
        self._totals: list[tuple[int, int]] = []
        self.packets_out = 0
        self.bytes_out = 0

    def sent_since(self, t0_us: int) -> tuple[int, int]:
        """(packets, bytes) handed out after t0_us (everything, if the record starts later)."""
        i = bisect.bisect_right(self._times, t0_us)
        if i == 0:
            return self.packets_out, self.bytes_out
        packets, nbytes = self._totals[i - 1]
        return self.packets_out - packets, self.bytes_out - nbytes

    def queue(self, kind: str, what: Any, t_us: int) -> None:
        """MOTORS (a MotorCommand), HEARTBEAT (its time in us), or a one-shot's bytes; encoded
        (and logged) when `take` hands it out."""
        self._queue.append((t_us, kind, what))

    queue_one_shot = queue

    def take(self, log: LogSink | None) -> bytes:
        """The bytes to write to the radio now (each packet logged at the instant it was
        decided)."""
        pending = self._queue
        if not pending:
            return b""
        self._queue = []
        last = {kind: i for i, (_, kind, _) in enumerate(pending)}
        out = bytearray()
        for i, (t_us, kind, what) in enumerate(pending):
            if kind == "MOTORS":
                if last[kind] != i:
                    continue
                packet = self.motors(what)
            elif kind == "HEARTBEAT":
                if last[kind] != i:
                    continue
                packet = self.heartbeat(what)
            else:
                packet = what
            out += packet
            self.packets_out += 1
            if log is not None:
                log.write("radio-up", t_us, packet)
        self.bytes_out += len(out)
        times = self._times
        times.append(pending[-1][0])
        self._totals.append((self.packets_out, self.bytes_out))
        if times[0] < times[-1] - 60_000_000 and len(times) > 64:
            keep = bisect.bisect_left(times, times[-1] - 60_000_000) - 1
            del times[:keep], self._totals[:keep]
        return bytes(out)

    def motors(self, command: MotorCommand) -> bytes:
        packet = link.encode("MOTORS", motor1_permille=command.motor1_permille,
                             motor2_permille=command.motor2_permille, seq=self.motors_seq)
        self.motors_seq = (self.motors_seq + 1) & 0xFF
        self.sent["MOTORS"] += 1
        return packet

    def heartbeat(self, t_us: int) -> bytes:
        packet = link.encode("HEARTBEAT", gs_time_ms=(t_us // 1000) & 0xFFFF_FFFF,
                             seq=self.heartbeat_seq)
        self.heartbeat_seq = (self.heartbeat_seq + 1) & 0xFF
        self.sent["HEARTBEAT"] += 1
        return packet

    def reset_pic(self) -> bytes:
        self.sent["RESET_PIC"] += 1
        return link.encode("RESET_PIC", magic=link.RESET_PIC_MAGIC)

    def reset_compass(self) -> bytes:
        self.sent["RESET_COMPASS"] += 1
        return link.encode("RESET_COMPASS", magic=link.RESET_COMPASS_MAGIC)
