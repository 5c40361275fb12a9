"""The controllers as the ground station runs them: sampled, switched, mixed (thesis 4.2.5-4.2.7, 5).

At each sample instant the station hands a `ControlInputs`: the latest calibrated measurements
(zero-order hold, as the thesis's simulations sampled the model's outputs, 5.1.3 and 5.2.3),
with anything stale or invalid already replaced by None and the reason given. A controller
steps only when all it needs is there; otherwise:
- it is *waiting* when it has not run since it was switched on or reset (and after a radio
  link loss, which resets both): output zero, state reset, and it starts from the switch-on
  state when its inputs come;
- it is *holding* when it was running and lost its source (rig addition; docs/faults.md): the
  compass flagged by the gondola or stale, the wind vane stuck (vane source), the camera fix
  lost. Its difference equation is not stepped, so nothing winds up. The heading controller's
  output is zero (a yaw moment without a heading could turn the hull anywhere); the position
  controller's output is held at its last value for `position_hold_s`, then zero. When the
  source is back the controller restarts *bumplessly*: its history is set as if the present
  error and the output it was giving had stood for as long as its equation remembers
  (`LimitedDifferenceEquation.resume`), so its first output differs from that output only by
  the response to the present error standing one sample (sum of b times gain times e), never
  by difference terms of errors from before the hold, nor by the full gain times e of a
  reset start.
Each controller's output is held between its own samples (the heading may run at 0.5 s while the
position runs at 1.0 s), and the mixing (eq 5.28-5.29) runs at every instant.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from groundstation.angles import wrap_deg_180
from groundstation.calibration import SensorCalibration
from groundstation.control.frames import CameraAlignment
from groundstation.control.heading import HeadingController, heading_design
from groundstation.control.mixing import STOP, MixerParameters, MotorCommand, MotorCommander, MotorMode
from groundstation.control.position import PositionController
from groundstation.control.references import ControlReferences, HeadingSource

NAN = math.nan

# why a controller that is on is not running
WAIT_LINK = "waiting: radio link lost"
WAIT_COMPASS = "waiting: no compass reading"
WAIT_REFERENCE = "waiting: no heading reference"
WAIT_CAMERA = "waiting: no camera fix"
HOLDING = "holding: "           # + why; a controller that lost its source mid-run
THRUST_OFF = ", thrust off"      # the position controller after position_hold_s
VANE_STUCK = "wind vane stuck"


@dataclass(frozen=True)
class ControlInputs:
    """What one sample sees. None = not available (never received, invalid, or stale)."""

    link_ok: bool
    compass_deg: float | None
    camera_m: tuple[float, float] | None    # camera axes, metres from the image centre
    gps_fix: bool
    compass_problem: str | None = None      # why compass_deg is None
    camera_problem: str | None = None       # why camera_m is None
    vane_stuck: bool = False                # the wind vane's code has not moved (config)


@dataclass(frozen=True)
class ControlSample:
    """One controller instant: what was stepped, with what, and the command it gave."""

    t_us: int
    heading_stepped: bool
    position_stepped: bool
    heading_ref_deg: float
    heading_deg: float
    heading_error_deg: float
    u1_nm: float
    u1_limited: bool
    pos_ref_body_m: tuple[float, float]
    pos_body_m: tuple[float, float]
    pos_error_m: float
    u2_n: float
    u2_limited: bool
    command: MotorCommand
    heading_on: bool
    position_on: bool
    link_ok: bool
    camera_valid: bool
    gps_fix: bool

    def record_fields(self) -> dict:
        """The fields of protocol's CONTROL record (NaN = not available)."""
        flags = 0
        for bit, on in enumerate((self.heading_on, self.position_on, self.link_ok,
                                  self.camera_valid, self.gps_fix, self.u1_limited,
                                  self.u2_limited)):
            flags |= int(on) << bit
        return dict(
            t_s=self.t_us / 1e6, heading_ref_deg=self.heading_ref_deg,
            heading_deg=self.heading_deg, heading_error_deg=self.heading_error_deg,
            u1_nm=self.u1_nm, pos_ref_x_m=self.pos_ref_body_m[0], pos_ref_y_m=self.pos_ref_body_m[1],
            pos_x_m=self.pos_body_m[0], pos_y_m=self.pos_body_m[1], pos_error_m=self.pos_error_m,
            u2_n=self.u2_n, motor1_percent=self.command.motor1_pct,
            motor2_percent=self.command.motor2_pct, flags=flags)


class ControlLoop:
    """Heading and position controllers, their references, the camera alignment and the mixer."""

    def __init__(self, *, heading_ts_s: float, tether_length_m: float,
                 heading_source: HeadingSource, heading_reference_deg: float | None,
                 position_reference_m: tuple[float, float], calibration: SensorCalibration,
                 mixer: MixerParameters, heading_on: bool = False, position_on: bool = False,
                 position_hold_s: float = 0.0) -> None:
        self.heading = HeadingController(heading_design(heading_ts_s))
        self.position = PositionController(tether_length_m, *mixer.position_limits_n())
        self.references = ControlReferences(heading_source, position_reference_m,
                                            heading_reference_deg)
        self.alignment = CameraAlignment(calibration.camera_x_heading_deg)
        self.commander = MotorCommander(mixer)
        self.heading_on = heading_on
        self.position_on = position_on
        self.heading_state = "running" if heading_on else "off"
        self.position_state = "running" if position_on else "off"
        self.u1_nm: float | None = None     # held output, None when not commanding
        self.u2_n: float | None = None
        self.last_sample: ControlSample | None = None
        self.position_hold_us = int(round(position_hold_s * 1e6))
        # stepped since its last reset (a loss then holds rather than waits), holding now
        self._heading_live = self._position_live = False
        self._heading_holding = self._position_holding = False
        self._position_hold_since_us = 0

    # -- switching --------------------------------------------------------------------------
    def set_heading_on(self, on: bool) -> None:
        """Switching on starts from the reset state (no stale history); off stops commanding."""
        self.heading.reset()
        self.u1_nm = None
        self._heading_live = self._heading_holding = False
        self.heading_on = bool(on)
        self.heading_state = "running" if on else "off"
        if on:
            self.commander.use_controllers()

    def set_position_on(self, on: bool) -> None:
        self.position.reset()
        self.u2_n = None
        self._position_live = self._position_holding = False
        self.position_on = bool(on)
        self.position_state = "running" if on else "off"
        if on:
            self.commander.use_controllers()

    def set_heading_ts(self, ts_s: float) -> None:
        """A new design means a new state: the old one's history means nothing to it."""
        self.heading = HeadingController(heading_design(ts_s))
        self.u1_nm = None
        self._heading_live = self._heading_holding = False

    def set_tether_length(self, tether_length_m: float) -> None:
        self.position = PositionController(tether_length_m,
                                           *self.commander.params.position_limits_n())
        self.u2_n = None
        self._position_live = self._position_holding = False

    def set_manual(self, motor1_pct: float, motor2_pct: float) -> MotorCommand:
        """The operator takes over: both controllers are switched off (they would otherwise
        keep integrating an error they do not act on, and kick when given back control)."""
        command = self.commander.set_manual(motor1_pct, motor2_pct)
        self.set_heading_on(False)
        self.set_position_on(False)
        return command

    @property
    def manual(self) -> bool:
        return self.commander.mode is MotorMode.MANUAL

    def drop_to_safe(self) -> None:
        """Link lost: controllers reset and not commanding; a manual command falls to STOP."""
        self.heading.reset()
        self.position.reset()
        self.u1_nm = None
        self.u2_n = None
        self._heading_live = self._heading_holding = False
        self._position_live = self._position_holding = False
        if self.manual:
            self.commander.manual_command = STOP

    def command(self, link_ok: bool) -> MotorCommand:
        """The motor command to send now."""
        if self.manual:
            return self.commander.manual_command
        if not link_ok:
            return STOP
        return self.commander.command(self.u1_nm, self.u2_n)

    # -- sampling ---------------------------------------------------------------------------
    def sample(self, t_us: int, inputs: ControlInputs, heading_due: bool,
               position_due: bool) -> ControlSample:
        refs = self.references
        heading_deg = inputs.compass_deg
        heading_ref = refs.heading_reference_deg()
        heading_stepped = position_stepped = False

        if heading_due and self.heading_on:
            hold = None
            if not inputs.link_ok:
                reason = WAIT_LINK
            elif heading_deg is None:
                reason, hold = WAIT_COMPASS, inputs.compass_problem or "no compass reading"
            elif inputs.vane_stuck and refs.heading_source is HeadingSource.WIND_VANE:
                reason, hold = WAIT_REFERENCE, VANE_STUCK
            elif heading_ref is None:
                reason = WAIT_REFERENCE
            else:
                reason = None
            if reason is None:
                assert heading_deg is not None and heading_ref is not None
                if self._heading_holding:       # bumpless: from the output it gave, zero
                    self.heading.resume(heading_ref, heading_deg, 0.0)
                    self._heading_holding = False
                self.u1_nm = self.heading.step(heading_ref, heading_deg)
                heading_stepped = True
                self._heading_live = True
                self.heading_state = "running"
            elif hold is not None and self._heading_live:
                self._heading_holding = True    # not stepped: no wind-up; output safe (zero)
                self.u1_nm = None
                self.heading_state = HOLDING + hold
            else:
                self._wait_heading(reason)

        pos_body = pos_ref_body = (NAN, NAN)
        if heading_deg is not None:
            x_ref, y_ref = refs.position_reference_m
            pos_ref_body = self.alignment.to_body_m(x_ref, y_ref, heading_deg)
            if inputs.camera_m is not None:
                pos_body = self.alignment.to_body_m(*inputs.camera_m, heading_deg)
        pos_error = pos_ref_body[0] - pos_body[0]   # eq 4.5 is linear: rotate(ref - pos)

        if position_due and self.position_on:
            hold = None
            if not inputs.link_ok:
                reason = WAIT_LINK
            elif heading_deg is None:
                reason, hold = WAIT_COMPASS, inputs.compass_problem or "no compass reading"
            elif inputs.camera_m is None:
                reason, hold = WAIT_CAMERA, inputs.camera_problem or "no camera fix"
            else:
                reason = None
            if reason is None:
                if self._position_holding:      # bumpless: from the output it is giving
                    self.position.resume(pos_error, 0.0 if self.u2_n is None else self.u2_n)
                    self._position_holding = False
                self.u2_n = self.position.step(pos_error)
                position_stepped = True
                self._position_live = True
                self.position_state = "running"
            elif hold is not None and self._position_live:
                if not self._position_holding:  # not stepped: no wind-up; output held a while
                    self._position_holding = True
                    self._position_hold_since_us = t_us
                if t_us - self._position_hold_since_us >= self.position_hold_us:
                    self.u2_n = None
                self.position_state = HOLDING + hold + (THRUST_OFF if self.u2_n is None else "")
            else:
                self._wait_position(reason)

        command = self.command(inputs.link_ok)
        heading_error = (self.heading.last_error_deg if heading_stepped
                         else _wrapped_error(heading_ref, heading_deg))
        sample = ControlSample(
            t_us=t_us, heading_stepped=heading_stepped, position_stepped=position_stepped,
            heading_ref_deg=NAN if heading_ref is None else heading_ref,
            heading_deg=NAN if heading_deg is None else heading_deg,
            heading_error_deg=NAN if heading_error is None else heading_error,
            # protocol's CONTROL: NaN for a controller that is off; one that is on but waiting
            # commands zero, so 0
            u1_nm=(NAN if not self.heading_on else 0.0 if self.u1_nm is None else self.u1_nm),
            u1_limited=self.u1_nm is not None and self.heading.saturated,
            pos_ref_body_m=pos_ref_body, pos_body_m=pos_body, pos_error_m=pos_error,
            u2_n=(NAN if not self.position_on else 0.0 if self.u2_n is None else self.u2_n),
            u2_limited=self.u2_n is not None and self.position.saturated,
            command=command, heading_on=self.heading_on, position_on=self.position_on,
            link_ok=inputs.link_ok, camera_valid=inputs.camera_m is not None,
            gps_fix=inputs.gps_fix)
        self.last_sample = sample
        return sample

    def _wait_heading(self, reason: str) -> None:
        if self.heading_state == "running" or self.u1_nm is not None:
            self.heading.reset()
        self.u1_nm = None
        self._heading_live = self._heading_holding = False
        self.heading_state = reason

    def _wait_position(self, reason: str) -> None:
        if self.position_state == "running" or self.u2_n is not None:
            self.position.reset()
        self.u2_n = None
        self._position_live = self._position_holding = False
        self.position_state = reason

    @property
    def heading_holding(self) -> bool:
        return self._heading_holding

    @property
    def position_holding(self) -> bool:
        return self._position_holding


def _wrapped_error(ref: float | None, heading: float | None) -> float | None:
    if ref is None or heading is None:
        return None
    return wrap_deg_180(ref - heading)
