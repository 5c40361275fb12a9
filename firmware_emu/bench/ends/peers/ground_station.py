"""The ground station's own core (groundstation.core.GroundStation) as the bench's in-process
ground peer: the whole loop (gondola, plant, camera, controllers) in one deterministic process.

    peer = GroundStationPeer(scenario, log=LogWriter("out/flight.log"))
    Bench(scenario, peer=peer)

- Configuration: the scenario's `[groundstation]` table, read by the ground station's own
  `GroundStationConfig.from_mapping` (one vocabulary, docs/groundstation.md "Configuration"),
  with one default taken from the scenario: a `[groundstation]` without `tether_length_m` gets
  the plant's `[tether].length_m` (the operator configured the tether that is flown; the core's
  own default, 5 m, would pick the wrong position controller on a 20 m tether).
- Time: the core's clock is the bench's virtual time, the instant of the slice being serviced
  (`VirtualClock`); every feed and tick carries that instant too.
- The operator: `[[operator]]` actions (operator.py) run on that clock.
- For summary.json: the references in force (`references(t_s)`: of each controller that is on,
  the heading reference the core holds, compass or filtered vane, and the reference point
  converted from camera axes to NED with the camera's real placement), when each controller's
  reference or switch last changed
  (`reference_epochs()`), the ports' counters (`link_stats()`), and `stats()`.
"""
from __future__ import annotations

import math

from groundstation.cli.commands import apply_core_command
from groundstation.clock import VirtualClock
from groundstation.config import ConfigError, GroundStationConfig
from groundstation.control.mixing import PERMILLE_FULL_SCALE
from groundstation.control.references import HeadingSource
from groundstation.core import GroundStation
from plant.config import ScenarioError

from firmware_emu.devices import DeviceConfig

from firmware_emu.bench.kernel.scenario import Scenario
from firmware_emu.bench.ends.peers.base import GroundPeer
from firmware_emu.bench.ends.peers.operator import HEADING_ACTIONS, POSITION_ACTIONS, operator_from_scenario

__all__ = ["GroundStationPeer", "ground_station_config", "camera_axes_to_ned", "stated_references"]

EPS_S = 1e-9


def ground_station_config(scenario: Scenario) -> GroundStationConfig:
    """`[groundstation]` as the core reads it (ScenarioError naming the field)."""
    table = dict(scenario.section("groundstation"))
    if "tether_length_m" not in table and "length_m" in scenario.section("tether"):
        table["tether_length_m"] = scenario.section("tether")["length_m"]
    try:
        return GroundStationConfig.from_mapping(table)
    except ConfigError as e:
        raise ScenarioError(str(e)) from None


def camera_axes_to_ned(scenario: Scenario):
    """f(x_c, y_c) -> (north, east): a point given in the camera's axes (metres from the image
    centre, x along the camera's x heading, y 90 deg clockwise from it; docs/architecture.md)
    as the ground point under it, with the tracker's real placement (`[camera]`)."""
    cam = DeviceConfig.from_scenario(scenario.data).camera
    h = math.radians(cam.x_heading_deg)
    c, s = math.cos(h), math.sin(h)
    cx, cy = cam.position_ned_m[0], cam.position_ned_m[1]
    return lambda x, y: (cx + x * c - y * s, cy + x * s + y * c)


def stated_references(scenario: Scenario):
    """The references a scenario's `[groundstation]` puts in force from the start, for peers
    that do not report their own (the scripted peer; serve mode's external ground station):
    (heading_reference_deg if the heading source is the compass, else None; the reference point
    in NED). (None, None) without a `[groundstation]` section."""
    if "groundstation" not in scenario.data:
        return None, None
    config = ground_station_config(scenario)
    href = config.heading_reference_deg if config.heading_source is HeadingSource.COMPASS else None
    return href, camera_axes_to_ned(scenario)(*config.position_reference_m)


class GroundStationPeer(GroundPeer):
    def __init__(self, scenario: Scenario, log=None):
        self.scenario = scenario
        self.config = ground_station_config(scenario)
        self.actions = operator_from_scenario(scenario)
        self._to_ned = camera_axes_to_ned(scenario)
        self._now_s = 0.0
        self.core = GroundStation(self.config, VirtualClock(lambda: self._now_s), log)
        self.core.add_packet_listener(self._on_packet)
        self._next_action = 0
        self.operator_log: list[dict] = []
        self._epochs = {"heading": 0.0, "position": 0.0}
        self.last_imu: dict | None = None

    # -- the slot's interface --------------------------------------------------------------------
    def feed_radio(self, data: bytes, t_s: float) -> None:
        self._now_s = t_s
        self.core.feed_radio(data, t_s)

    def feed_camera(self, data: bytes, t_s: float) -> None:
        self._now_s = t_s
        self.core.feed_camera(data, t_s)

    def tick(self, t_s: float) -> bytes:
        self._now_s = t_s
        actions = self.actions
        while self._next_action < len(actions) and actions[self._next_action].at_s <= t_s + EPS_S:
            self._act(actions[self._next_action], t_s)
            self._next_action += 1
        return self.core.tick(t_s)

    def add_packet_listener(self, listener) -> bool:
        """`listener(port, packet, t_s)` for each packet the core accepts (the bench's audit)."""
        self.core.add_packet_listener(listener)
        return True

    def _on_packet(self, port: str, packet, t_s: float) -> None:
        if packet.name == "IMU":
            self.last_imu = packet.fields

    def _act(self, action, t_s: float) -> None:
        entry = {"at_s": action.at_s, "t_s": t_s, "command": action.text}
        try:
            apply_core_command(self.core, action.command)
        except ValueError as e:
            entry["refused"] = str(e)
        else:
            name = action.command.name
            if name in HEADING_ACTIONS:
                self._epochs["heading"] = t_s
            if name in POSITION_ACTIONS:
                self._epochs["position"] = t_s
        self.operator_log.append(entry)

    # -- for the summary --------------------------------------------------------------------------
    def references(self, t_s: float):
        """(heading reference, reference point in NED) of the controllers that are on (None for
        one that is off: its reference is not being held)."""
        loop = self.core.loop
        refs = loop.references
        href = refs.heading_reference_deg() if loop.heading_on else None
        pref = None
        if loop.position_on:
            x, y = refs.position_reference_m
            pref = self._to_ned(x, y)
        return href, pref

    def saturation(self) -> tuple[bool, bool, bool]:
        """As of the latest controller sample: (u1 at its yaw-moment limit, u2 at its thrust
        limit, a motor commanded at +-100 %); for the sweep's saturation seconds."""
        s = self.core.loop.last_sample
        if s is None:
            return False, False, False
        c = s.command
        full = max(abs(c.motor1_permille), abs(c.motor2_permille)) >= PERMILLE_FULL_SCALE
        return s.u1_limited, s.u2_limited, full

    def reference_epochs(self) -> dict:
        return dict(self._epochs)

    def link_stats(self) -> dict:
        snap = self.core.snapshot()
        return {"radio": _parser_like(snap.radio_counters), "camera": _parser_like(snap.camera_counters)}

    def stats(self) -> dict:
        snap = self.core.snapshot()
        return {"kind": "groundstation",
                "config": self.config.to_dict(),
                "sent": dict(snap.sent),
                "operator": list(self.operator_log),
                "link": {"radio": snap.link.radio, "camera": snap.link.camera,
                         "radio_losses": snap.link.radio_losses,
                         "camera_losses": snap.link.camera_losses},
                "heading": {"on": snap.heading.on, "state": snap.heading.state,
                            "design": snap.heading.design, "reference_deg": snap.heading.reference,
                            "output_nm": snap.heading.output},
                "position": {"on": snap.position.on, "state": snap.position.state,
                             "design": snap.position.design,
                             "reference_m": list(snap.position_reference_m),
                             "output_n": snap.position.output},
                "motors": {"mode": snap.motors.mode, "motor1_pct": snap.motors.motor1_pct,
                           "motor2_pct": snap.motors.motor2_pct},
                "camera_x_heading_deg": snap.camera_x_heading_deg,
                "events": len(snap.events)}


def _parser_like(c) -> dict:
    """A port's PortCounters in the shape summary.link_counts reads (a parser's stats)."""
    return {"frames": c.good, "checksum_errors": c.checksum_errors, "length_errors": c.length_errors,
            "stop_errors": c.stop_errors, "field_errors": c.field_errors, "truncated": c.truncated,
            "messages": dict(c.per_message), "bytes_in": c.bytes_in,
            "bytes_skipped": c.bytes_skipped, "sequence_gaps": c.sequence_gaps,
            "missed_packets": c.missed_packets}
