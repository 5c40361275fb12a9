"""What the bench asks of an in-process ground peer, with the defaults a peer that has nothing
to say gets (python-can's BusABC is the model: the bench calls every method, a peer overrides
what it has, and nobody probes with getattr).

The slot's three calls (`feed_radio`, `feed_camera`, `tick`: peers/slot.py) must be given; the
rest is for the summary, the trust audit and the sweep:

    references(t_s)        (heading reference deg | None, (x_m, y_m) NED | None) in force
    reference_epochs()     {"heading": t_s, "position": t_s}: the last reference change, or None
    add_packet_listener(f) f(port, packet, t_s) for each packet the peer accepts; returns False
                           if it accepts none (then the bench keeps no downlink audit)
    link_stats()           {"radio": parser-like counters, "camera": ...}
    last_imu               the latest IMU packet's fields (the firmware's own counters), or None
    saturation()           (yaw moment, thrust, a motor) at their limits, or None (no controllers)
    stats()                the peer's part of summary.json, or None
    core                   the ground station's core when the peer hosts one (its log), or None
"""
from __future__ import annotations

__all__ = ["GroundPeer"]


class GroundPeer:
    core = None
    last_imu: dict | None = None

    def feed_radio(self, data: bytes, t_s: float) -> None:
        raise NotImplementedError(f"{type(self).__name__}.feed_radio")

    def feed_camera(self, data: bytes, t_s: float) -> None:
        raise NotImplementedError(f"{type(self).__name__}.feed_camera")

    def tick(self, t_s: float) -> bytes:
        raise NotImplementedError(f"{type(self).__name__}.tick")

    def references(self, t_s: float):
        return None, None

    def reference_epochs(self) -> dict | None:
        return None

    def add_packet_listener(self, listener) -> bool:
        return False

    def link_stats(self) -> dict:
        return {}

    def saturation(self) -> tuple[bool, bool, bool] | None:
        return None

    def stats(self) -> dict | None:
        return None
