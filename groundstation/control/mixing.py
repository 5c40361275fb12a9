"""Motor mixing (thesis 5.3, eq 5.28-5.29), the actuator dead band, and manual motor control.

The thesis mixes in percent of each motor's command range (the ESC's 1..2 ms pulse, the relay
giving the sign):

    umotor1(k) = u1(k) + u2(k)      (eq 5.28)
    umotor2(k) = -u1(k) + u2(k)     (eq 5.29)

with u1 (Nm) as a fraction y = u1 / 1.8 Nm of the maximum yaw moment and u2 (N) as a fraction
of one motor's thrust: by default u2 is the forward force of both motors together, so each is
asked for u2 / 2 (`PositionForce`, below, says why; `PER_MOTOR` gives each motor u2). A propeller in reverse gives only `reverse_efficiency` (70 %) of its
forward thrust, so (5.1) the motor turning backward gets |y| and the one turning forward only
0.7 |y|: "a control signal of 0.9 Nm ... backward thrust of 50 % and ... forward thrust of 35 %".
The rule behind both is: command = thrust wanted / the most that motor can give that way; the
same rule scales a reverse u2 by 1 / 0.7. Each sum is then limited to +-100 % (5.3) and the dead
band handled (see `DeadBandPolicy`), and sent as per-mille (the MOTORS packet's i16 -1000..1000,
sign = relay direction).
"""
from __future__ import annotations

import enum
import math
import numbers
from dataclasses import dataclass

from groundstation.control.heading import MAX_YAW_MOMENT_NM
from groundstation.control.position import MAX_FORWARD_THRUST_N, REVERSE_EFFICIENCY

PERMILLE_FULL_SCALE = 1000


def _require_real(name: str, value: object, finite: bool = True) -> None:
    if not (isinstance(value, numbers.Real) and not isinstance(value, bool)):
        raise TypeError(f"{name}: expected a number, got {value!r}")
    if finite and not math.isfinite(value):
        raise ValueError(f"{name}: expected a finite number, got {value!r}")


class DeadBandPolicy(enum.Enum):
    """What the ground station does with commands inside the ESCs' dead band (5.1.3: -5..5 %).

    ZERO (default): send 0. The motor gives no thrust there anyway, so the thrust is the same as
      PASS_THROUGH, but the relay does not flip direction on sub-threshold sign changes of a
      noisy controller output, and the command shown and logged is the thrust actually produced.
    PASS_THROUGH: send what the mixer computed; the ESC ignores it (the thesis's own behaviour:
      its simulation modelled the dead band as a property of the actuator, 5.1.3).
    COMPENSATE: map a nonzero c to sign(c) (d + (1 - d) |c|), so that every nonzero command
      produces thrust. It removes the stick-slip of an integrating loop, but turns tiny noise into
      +-5 % thrust (a relay-like limit cycle) and changes the loop gain the thesis tuned for.
    """

    ZERO = "zero"
    PASS_THROUGH = "pass_through"
    COMPENSATE = "compensate"


class PositionForce(enum.Enum):
    """What the position controller's output u2 (N) is a force of; 5.3 says both.

    TOTAL (default): the forward force of the airship, both motors together; each motor gives
      u2 / 2. 5.3: "the position controller will command a forward thrust of approximately 0.3N
      in order to oppose the drag force of a 1m/s wind" (fig 5.25): a force balance, and the
      drag of 1 m/s on this hull is about 0.2 N.
    PER_MOTOR: each motor gives u2: 5.3's worked example ("0.3N is 14% of the maximum forward
      thrust ... by a motor", 14 % added to both, eq 5.30-5.31), i.e. twice the force, and twice
      every position loop's gain. On the plant the 5 m loop (eq 5.24) then swings about the 1 m
      step with a slowly growing amplitude (+-0.25 m after a minute, +-0.85 m after six), where
      TOTAL holds it within 0.12 m (docs/closed-loop.md).
    The limits follow: 2 x 2.1 N forward and 2 x 1.47 N reverse for TOTAL, one motor's for
    PER_MOTOR (`MixerParameters.position_limits_n`).
    """

    TOTAL = "total"
    PER_MOTOR = "per_motor"


class Saturation(enum.Enum):
    """How the mixer keeps each motor's command within +-100 % (5.3).

    PER_MOTOR (default, the thesis's): "The sum of the two control signals is limited according
      to the maximum and minimum control effort that the actuator possesses": each sum clipped on
      its own, so a saturated u2 takes the yaw moment with it (mix(1.8, 4.2) = (1000, 0): no
      moment left). In fig 5.32's 3 m/s wind the 20 m loop then loses the heading whenever the
      position controller saturates, and limit-cycles (docs/closed-loop.md).
    YAW_PRIORITY (an extension): the yaw moment u1 asks for is kept and u2's share is clipped to
      what the motors have left, [-1 + |y|, 1 - 0.7 |y|] for the yaw fraction y (the forward
      motor carries 0.7 |y|, the reverse one |y|).
    """

    PER_MOTOR = "per_motor"
    YAW_PRIORITY = "yaw_priority"


MOTORS = 2


@dataclass(frozen=True)
class MixerParameters:
    max_yaw_moment_nm: float = MAX_YAW_MOMENT_NM       # 5.1, measured
    max_forward_thrust_n: float = MAX_FORWARD_THRUST_N  # 5.2.4, per motor
    reverse_efficiency: float = REVERSE_EFFICIENCY      # chapter 5 (chapter 2 says 75 %)
    dead_band_pct: float = 5.0                          # 5.1.3
    dead_band_policy: DeadBandPolicy = DeadBandPolicy.ZERO
    position_force: PositionForce = PositionForce.TOTAL
    saturation: Saturation = Saturation.PER_MOTOR

    def __post_init__(self) -> None:
        for name in ("max_yaw_moment_nm", "max_forward_thrust_n"):
            _require_real(name, getattr(self, name))
            if getattr(self, name) <= 0:
                raise ValueError(f"{name}: expected a positive number, got {getattr(self, name)!r}")
        _require_real("reverse_efficiency", self.reverse_efficiency)
        if not 0 < self.reverse_efficiency <= 1:
            raise ValueError(
                f"reverse_efficiency: expected a fraction in (0, 1], got {self.reverse_efficiency!r}")
        _require_real("dead_band_pct", self.dead_band_pct)
        if not 0 <= self.dead_band_pct < 100:
            raise ValueError(f"dead_band_pct: expected 0 <= pct < 100, got {self.dead_band_pct!r}")
        if not isinstance(self.dead_band_policy, DeadBandPolicy):
            raise TypeError(
                f"dead_band_policy: expected one of {[p.value for p in DeadBandPolicy]}, "
                f"got {self.dead_band_policy!r}")
        if not isinstance(self.saturation, Saturation):
            raise TypeError(
                f"saturation: expected one of {[p.value for p in Saturation]}, "
                f"got {self.saturation!r}")
        if not isinstance(self.position_force, PositionForce):
            raise TypeError(
                f"position_force: expected one of {[p.value for p in PositionForce]}, "
                f"got {self.position_force!r}")

    @property
    def motors_per_u2(self) -> int:
        """How many motors share u2 (2 for TOTAL, 1 for PER_MOTOR)."""
        return MOTORS if self.position_force is PositionForce.TOTAL else 1

    def position_limits_n(self) -> tuple[float, float]:
        """(forward, reverse) limits of u2 in N: what the motors sharing it can give (5.2.4)."""
        forward = self.max_forward_thrust_n * self.motors_per_u2
        return forward, self.reverse_efficiency * forward


@dataclass(frozen=True)
class MotorCommand:
    """What goes into a MOTORS packet: signed per-mille of each motor's range."""

    motor1_permille: int
    motor2_permille: int

    def __post_init__(self) -> None:
        for name in ("motor1_permille", "motor2_permille"):
            value = getattr(self, name)
            if not (isinstance(value, numbers.Integral) and not isinstance(value, bool)):
                raise TypeError(f"{name}: expected an integer, got {value!r}")
            if not -PERMILLE_FULL_SCALE <= value <= PERMILLE_FULL_SCALE:
                raise ValueError(f"{name}: expected -1000..1000, got {value!r}")

    @property
    def motor1_pct(self) -> float:
        return self.motor1_permille / 10.0

    @property
    def motor2_pct(self) -> float:
        return self.motor2_permille / 10.0


STOP = MotorCommand(0, 0)


def yaw_fraction(u1_nm: float, params: MixerParameters = MixerParameters()) -> float:
    """u1 as a signed fraction of the maximum yaw moment (5.1: 0.9 Nm -> 50 %)."""
    return u1_nm / params.max_yaw_moment_nm


def thrust_fraction(u2_n: float, params: MixerParameters = MixerParameters()) -> float:
    """Each motor's share of u2 as a signed fraction of its range in its direction (5.3:
    0.3 N -> 7.1 % each with TOTAL, 14 % each with PER_MOTOR)."""
    if params.position_force is PositionForce.TOTAL:
        u2_n = u2_n / MOTORS
    if u2_n >= 0:
        return u2_n / params.max_forward_thrust_n
    return u2_n / (params.reverse_efficiency * params.max_forward_thrust_n)


def mix_fractions(u1_nm: float, u2_n: float,
                  params: MixerParameters = MixerParameters()) -> tuple[float, float]:
    """Eq 5.28-5.29 in fractions of each motor's range, before limiting (for display)."""
    _require_real("u1_nm", u1_nm, finite=True)
    _require_real("u2_n", u2_n, finite=True)
    y = yaw_fraction(u1_nm, params)
    p = thrust_fraction(u2_n, params)
    if params.saturation is Saturation.YAW_PRIORITY:
        a = min(abs(y), 1.0)
        p = min(max(p, a - 1.0), 1.0 - params.reverse_efficiency * a)
    return _yaw_share(y, params) + p, _yaw_share(-y, params) + p


def mix(u1_nm: float, u2_n: float, params: MixerParameters = MixerParameters()) -> MotorCommand:
    """Heading and position controller outputs -> the motors' per-mille commands."""
    c1, c2 = mix_fractions(u1_nm, u2_n, params)
    return MotorCommand(_to_permille(c1, params), _to_permille(c2, params))


def manual(motor1_pct: float, motor2_pct: float) -> MotorCommand:
    """The operator's own command per motor in percent (sign = direction), sent as given.

    No dead-band handling: an operator probing the actuators (system identification, 5.1.1)
    must get exactly what was typed; out-of-range values are refused, not clipped.
    """
    permille = []
    for name, pct in (("motor1_pct", motor1_pct), ("motor2_pct", motor2_pct)):
        _require_real(name, pct, finite=True)
        if not -100.0 <= pct <= 100.0:
            raise ValueError(f"{name}: expected -100..100 %, got {pct!r}")
        permille.append(_round_half_away(pct * 10.0))
    return MotorCommand(*permille)


class MotorMode(enum.Enum):
    CONTROLLERS = "controllers"
    MANUAL = "manual"


class MotorCommander:
    """Chooses the motors' command: the mixed controller outputs, or the operator's manual one.

    A controller that is off contributes 0 (pass None). Switching to manual keeps the last
    manual command, which starts as STOP.
    """

    def __init__(self, params: MixerParameters = MixerParameters()) -> None:
        self.params = params
        self.mode = MotorMode.CONTROLLERS
        self.manual_command = STOP
        self._mixed_inputs: tuple[float | None, float | None] | None = None
        self._mixed = STOP

    def set_manual(self, motor1_pct: float, motor2_pct: float) -> MotorCommand:
        """Enter manual mode with this command."""
        self.manual_command = manual(motor1_pct, motor2_pct)
        self.mode = MotorMode.MANUAL
        return self.manual_command

    def use_controllers(self) -> None:
        self.mode = MotorMode.CONTROLLERS

    def command(self, u1_nm: float | None, u2_n: float | None) -> MotorCommand:
        if self.mode is MotorMode.MANUAL:
            return self.manual_command
        inputs = (u1_nm, u2_n)
        if inputs != self._mixed_inputs:   # the core asks at every 10 Hz repeat: mix once
            self._mixed = mix(0.0 if u1_nm is None else u1_nm, 0.0 if u2_n is None else u2_n,
                              self.params)
            self._mixed_inputs = inputs
        return self._mixed


def _yaw_share(fraction: float, params: MixerParameters) -> float:
    # 5.1: the motor turning forward is scaled to the reverse one's weaker thrust
    return fraction * params.reverse_efficiency if fraction > 0 else fraction


def _to_permille(fraction: float, params: MixerParameters) -> int:
    fraction = min(1.0, max(-1.0, fraction))  # 5.3: limited to the actuator's range
    permille = _round_half_away(fraction * PERMILLE_FULL_SCALE)
    dead_band_permille = params.dead_band_pct * 10.0
    policy = params.dead_band_policy
    if policy is DeadBandPolicy.ZERO:
        return 0 if abs(permille) < dead_band_permille else permille
    if policy is DeadBandPolicy.COMPENSATE and permille != 0:
        # rescale 0 < |c| <= 1 onto d < |c'| <= 1 (done on the rounded value, so float noise
        # around zero is not amplified into a dead-band-sized kick)
        magnitude = dead_band_permille + abs(permille) * (1.0 - dead_band_permille / 1000.0)
        return int(math.copysign(_round_half_away(magnitude), permille))
    return permille


def _round_half_away(value: float) -> int:
    """Round half away from zero: symmetric for the two motors' signs (unlike round())."""
    return int(math.copysign(math.floor(abs(value) + 0.5), value))
