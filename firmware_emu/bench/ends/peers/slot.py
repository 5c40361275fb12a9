"""The ground peer's slot: how an in-process peer sees the radio and the camera lines.

Every `slice_s` of virtual time (default 10 ms; a ground station reads its serial ports in
chunks too) the slot hands the peer the bytes whose stop bits completed in the slice, stamped
with the slice's end time:

    peer.feed_radio(data, t_s)      radio-down bytes (ground end of the radio)
    peer.feed_camera(data, t_s)     camera tracker bytes
    out = peer.tick(t_s)            bytes for the radio-up line

and writes `out` into the radio-up line at 115200 from that instant on (queued behind what is
still being sent). The scripted peer and groundstation.core.GroundStation plug in the same way.
A peer is a peers/base.py GroundPeer: those three calls, and what the summary, the audit and
the sweep ask of it (references, stats, ...) with defaults.
"""
from __future__ import annotations

from firmware_emu.bench.kernel.line import LineReceiver, LineSender
from firmware_emu.bench.ends.peers.base import GroundPeer

__all__ = ["GroundPeer", "PeerSlot"]


class PeerSlot:
    def __init__(self, peer, radio_down_wire, camera_wire, radio_up_wire, fcy_hz: int,
                 slice_cycles: int, radio_baud: float = 115200, camera_baud: float = 115200):
        self.peer = peer
        self.fcy_hz = fcy_hz
        self.slice_cycles = slice_cycles
        self.radio_in = LineReceiver(radio_down_wire, radio_baud)
        self.camera_in = LineReceiver(camera_wire, camera_baud)
        self.radio_out = LineSender(radio_up_wire, radio_baud)
        self.slices = 0

    def service(self, cycle: int) -> None:
        t_s = cycle / self.fcy_hz
        peer = self.peer
        data = self.radio_in.take(cycle)
        if data:
            peer.feed_radio(data, t_s)
        data = self.camera_in.take(cycle)
        if data:
            peer.feed_camera(data, t_s)
        out = peer.tick(t_s)
        if out:
            self.radio_out.send(cycle, bytes(out))
        self.slices += 1

    def stats(self) -> dict:
        return {"slices": self.slices, "radio_bytes_in": self.radio_in.bytes,
                "camera_bytes_in": self.camera_in.bytes, "radio_bytes_out": self.radio_out.bytes}
