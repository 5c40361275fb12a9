"""What the devices see of the plant: `truth_at(t_s)` between the lockstep's plant samples.

The lockstep (lockstep.py) advances the plant one step ahead: when virtual time enters
[t_k, t_k+1] the truth at both ends is already known (the thrust over the step is held from
t_k, so truth(t_k+1) does not depend on anything that happens inside the step). Two policies:

- ``"interpolated"`` (default): every field linearly interpolated between the two samples;
  angles the short way round; `on_ground` from the earlier sample. A 200 Hz ADC scan on a
  50 Hz plant then sees a ramp, not a staircase: no 0..20 ms sample-and-hold delay (10 ms on
  average), and the firmware's 4-scan average is centred on the packet's instant.
- ``"held"``: truth(t_k) for t in [t_k, t_k+1): what a zero-order-hold bench does. Sensors lag
  the plant by 0..one step, as if they all sampled at the step instant.

A few samples of history are kept so that late evaluations (the ADC evaluates a channel's
`volts` at its end-of-conversion event for the earlier hold instant) are answered exactly.
Requests outside the history are answered with its nearest end and counted
(`future_requests`, `stale_requests`): a device asking for the future is a bug.

Devices that need one or two numbers (the gyro's yaw rate, an accelerometer axis, the vane's
wind) ask for a reader of one field instead of a whole Truth: `truth_at.component(field,
index)` returns `fn(t_s)`, the same value to the bit as `truth_at(t_s).<field>[index]` (the
same multiply-add on the same segment, the samples' own values at the ends), counted as one
request like `truth_at`. Building a whole interpolated Truth costs ~6.7 us; one field ~1 us.
"""
from __future__ import annotations

import math
from collections import deque

from plant.dynamics.kinematics import quaternion_from_euler
from plant.truth import Truth, build_truth as _make_truth

__all__ = ["TruthFeed", "TruthAt", "TRUTH_MODES", "contract_truth", "truth_from_fields",
           "CONTRACT_FIELDS", "COMPONENT_FIELDS"]

TRUTH_MODES = ("interpolated", "held")
VECTORS = ("position_ned_m", "velocity_ned_mps", "velocity_body_mps", "rates_body_rps",
           "specific_force_gondola_mps2", "air_velocity_gondola_body_mps", "wind_ned_mps",
           "wind_ground_ned_mps")
SCALARS = ("tether_tension_n",)
ANGLES = ("roll_rad", "yaw_rad")       # wrap at +-pi; pitch stays within +-pi/2
CONTRACT_FIELDS = ("t_s", "position_ned_m", "velocity_ned_mps", "roll_rad", "pitch_rad",
                   "yaw_rad", "velocity_body_mps", "rates_body_rps",
                   "specific_force_gondola_mps2", "air_velocity_gondola_body_mps",
                   "wind_ned_mps", "wind_ground_ned_mps", "tether_tension_n", "on_ground")
TWO_PI = 2.0 * math.pi
# the fields `TruthAt.component` reads on their own: the interpolated ones (on_ground and the
# derived extras only come with a whole Truth)
COMPONENT_FIELDS = VECTORS + SCALARS + ANGLES + ("pitch_rad",)


def truth_from_fields(f, thrust_n: tuple[float, float]) -> Truth:
    """A Truth from the contract's fields (a mapping), with the extras derived the same way
    whichever way the fields came (in-process or over the plant link): `heading_deg` as the
    plant computes it, `thrust_n` as the bench commanded, `quaternion` from the Euler angles."""
    roll, pitch, yaw = f["roll_rad"], f["pitch_rad"], f["yaw_rad"]
    # the fields in Truth's own order (the same object as Truth(...) builds, faster)
    return _make_truth({
        "t_s": f["t_s"], "position_ned_m": tuple(f["position_ned_m"]),
        "velocity_ned_mps": tuple(f["velocity_ned_mps"]), "roll_rad": roll, "pitch_rad": pitch,
        "yaw_rad": yaw, "velocity_body_mps": tuple(f["velocity_body_mps"]),
        "rates_body_rps": tuple(f["rates_body_rps"]),
        "specific_force_gondola_mps2": tuple(f["specific_force_gondola_mps2"]),
        "air_velocity_gondola_body_mps": tuple(f["air_velocity_gondola_body_mps"]),
        "wind_ned_mps": tuple(f["wind_ned_mps"]), "wind_ground_ned_mps": tuple(f["wind_ground_ned_mps"]),
        "tether_tension_n": f["tether_tension_n"], "on_ground": bool(f["on_ground"]),
        "heading_deg": math.degrees(yaw) % 360.0, "thrust_n": (float(thrust_n[0]), float(thrust_n[1])),
        "quaternion": tuple(quaternion_from_euler(roll, pitch, yaw))})


def contract_truth(truth: Truth, thrust_n: tuple[float, float]) -> Truth:
    """The plant's own Truth reduced to what crosses the plant link, extras re-derived."""
    return truth_from_fields(truth.__dict__, thrust_n)    # only the contract's fields are read


def _wrap_pi(a: float) -> float:
    return (a + math.pi) % TWO_PI - math.pi


class _Segment:
    """Truth over [t0, t1]: the two samples and the per-field differences, flattened."""

    __slots__ = ("t0", "t1", "a", "b", "inv_dt", "a_flat", "d_flat", "d_roll", "d_yaw", "d_pitch",
                 "fixed")

    def __init__(self, a: Truth, b: Truth):
        self.a, self.b = a, b
        self.t0, self.t1 = a.t_s, b.t_s
        dt = b.t_s - a.t_s
        self.inv_dt = 1.0 / dt if dt > 0 else 0.0
        # VECTORS then SCALARS, flattened
        self.a_flat = fa = (*a.position_ned_m, *a.velocity_ned_mps, *a.velocity_body_mps, *a.rates_body_rps,
                            *a.specific_force_gondola_mps2, *a.air_velocity_gondola_body_mps,
                            *a.wind_ned_mps, *a.wind_ground_ned_mps, a.tether_tension_n)
        fb = (*b.position_ned_m, *b.velocity_ned_mps, *b.velocity_body_mps, *b.rates_body_rps,
              *b.specific_force_gondola_mps2, *b.air_velocity_gondola_body_mps,
              *b.wind_ned_mps, *b.wind_ground_ned_mps, b.tether_tension_n)
        self.d_flat = tuple([y - x for x, y in zip(fa, fb)])
        self.d_roll = _wrap_pi(b.roll_rad - a.roll_rad)
        self.d_yaw = _wrap_pi(b.yaw_rad - a.yaw_rad)
        self.d_pitch = b.pitch_rad - a.pitch_rad
        self.fixed = {"on_ground": a.on_ground, "thrust_n": a.thrust_n}

    def at(self, t_s: float) -> Truth:
        f = (t_s - self.t0) * self.inv_dt
        if f <= 0.0:
            return self.a
        if f >= 1.0:
            return self.b
        a = self.a
        v = [x + f * d for x, d in zip(self.a_flat, self.d_flat)]
        roll = _wrap_pi(a.roll_rad + f * self.d_roll)
        yaw = _wrap_pi(a.yaw_rad + f * self.d_yaw)
        pitch = a.pitch_rad + f * self.d_pitch
        values = {
            "t_s": t_s, "position_ned_m": (v[0], v[1], v[2]), "velocity_ned_mps": (v[3], v[4], v[5]),
            "roll_rad": roll, "pitch_rad": pitch, "yaw_rad": yaw,
            "velocity_body_mps": (v[6], v[7], v[8]), "rates_body_rps": (v[9], v[10], v[11]),
            "specific_force_gondola_mps2": (v[12], v[13], v[14]),
            "air_velocity_gondola_body_mps": (v[15], v[16], v[17]),
            "wind_ned_mps": (v[18], v[19], v[20]), "wind_ground_ned_mps": (v[21], v[22], v[23]),
            "tether_tension_n": v[24], "heading_deg": math.degrees(yaw) % 360.0,
            "quaternion": quaternion_from_euler(roll, pitch, yaw)}
        values.update(self.fixed)
        return _make_truth(values)


def _flat_offset(field: str) -> int:
    """Where `field` starts in _Segment.a_flat / d_flat."""
    if field in VECTORS:
        return 3 * VECTORS.index(field)
    return 3 * len(VECTORS) + SCALARS.index(field)


def _segment_reader(field: str, index):
    """fn(segment, f) -> the field's value inside the segment at fraction f in (0, 1), with
    exactly _Segment.at's arithmetic (so the same float)."""
    if field in ANGLES:
        d_name = "d_roll" if field == "roll_rad" else "d_yaw"

        def angle(seg, f):
            return _wrap_pi(getattr(seg.a, field) + f * getattr(seg, d_name))
        return angle
    if field == "pitch_rad":
        return lambda seg, f: seg.a.pitch_rad + f * seg.d_pitch
    k = _flat_offset(field)
    if field in SCALARS:
        return lambda seg, f: seg.a_flat[k] + f * seg.d_flat[k]
    if index is None:
        return lambda seg, f: (seg.a_flat[k] + f * seg.d_flat[k], seg.a_flat[k + 1] + f * seg.d_flat[k + 1],
                               seg.a_flat[k + 2] + f * seg.d_flat[k + 2])
    k += index
    return lambda seg, f: seg.a_flat[k] + f * seg.d_flat[k]


class TruthAt:
    """What devices are handed: `truth_at(t_s) -> Truth`, plus `truth_at.component(field,
    index=None) -> fn(t_s)` for a device that needs one field (index: one element of a vector
    field; None: the whole field, a tuple for a vector) and `truth_at.components(fields) ->
    fn(t_s)` (a tuple of whole fields) for one that needs a few."""

    __slots__ = ("feed",)

    def __init__(self, feed: "TruthFeed"):
        self.feed = feed

    def __call__(self, t_s: float) -> Truth:
        return self.feed._truth_at(t_s)

    def component(self, field: str, index: int | None = None):
        return self.feed.component(field, index)

    def components(self, fields: tuple[str, ...]):
        return self.feed.components(fields)


class TruthFeed:
    """`truth_at(t_s)` over the last `history` plant samples."""

    def __init__(self, mode: str = "interpolated", history: int = 4):
        if mode not in TRUTH_MODES:
            raise ValueError(f"truth mode: expected one of {', '.join(TRUTH_MODES)}, got {mode!r}")
        if history < 2:
            raise ValueError(f"history: need at least 2 samples, got {history}")
        self.mode = mode
        self._samples: deque[Truth] = deque(maxlen=history)
        self._segments: deque[_Segment] = deque(maxlen=history - 1)
        self.future_requests = 0
        self.stale_requests = 0
        self.requests = 0
        # Devices often ask twice for the same instant: the last instant asked for (by either
        # path), and its Truth if that request built one. A repeated instant is not counted
        # again as future or stale.
        self._last_t = None
        self._last_truth = None
        self.truth_at = TruthAt(self)      # the callable handed to devices

    @property
    def newest(self) -> Truth | None:
        return self._samples[-1] if self._samples else None

    def push(self, truth: Truth) -> None:
        """Add the next plant sample (strictly later than the last)."""
        s = self._samples
        if s:
            if not truth.t_s > s[-1].t_s:
                raise ValueError(f"TruthFeed.push: t_s {truth.t_s} is not after {s[-1].t_s}")
            self._segments.append(_Segment(s[-1], truth))
        s.append(truth)
        self._last_t = None
        self._last_truth = None

    def _truth_at(self, t_s: float) -> Truth:
        self.requests += 1
        repeated = t_s == self._last_t
        if repeated and self._last_truth is not None:
            return self._last_truth
        s = self._samples
        if not s:
            raise RuntimeError("truth_at: the plant has not been started")
        if t_s > s[-1].t_s:
            if not repeated:
                self.future_requests += 1
            out = s[-1]
        elif t_s < s[0].t_s:
            if not repeated:
                self.stale_requests += 1
            out = s[0]
        else:
            segs = self._segments
            seg = segs[-1] if segs else None
            i = len(segs) - 1
            while seg is not None and t_s < seg.t0:
                i -= 1
                seg = segs[i]
            if seg is None:
                out = s[-1]
            elif self.mode == "held":
                out = seg.b if t_s >= seg.t1 else seg.a
            else:
                out = seg.at(t_s)
        self._last_t = t_s
        self._last_truth = out
        return out

    def component(self, field: str, index: int | None = None):
        """fn(t_s): `truth_at(t_s).<field>` (`[index]` if given), the same value to the bit,
        without building a Truth; counted like truth_at (requests, future, stale)."""
        of_sample, inside = self._field_access(field, index)
        feed = self
        segments = self._segments
        locate = self._locate
        interpolated = self.mode != "held"
        flat = _flat_index(field, index)
        if flat is not None and interpolated:
            # one element (the gyro's rate, an accelerometer axis): inside the newest step
            # _segment_reader's arithmetic inline
            def read(t_s: float):
                feed.requests += 1
                repeated = t_s == feed._last_t
                if repeated and feed._last_truth is not None:
                    return of_sample(feed._last_truth)
                feed._last_t = t_s
                feed._last_truth = None
                if segments:               # the newest step: the common case
                    seg = segments[-1]
                    f = (t_s - seg.t0) * seg.inv_dt
                    if 0.0 < f < 1.0 and t_s <= seg.t1:
                        return seg.a_flat[flat] + f * seg.d_flat[flat]
                seg, f = locate(t_s, repeated)
                return of_sample(seg) if f is None else seg.a_flat[flat] + f * seg.d_flat[flat]
            return read

        def read(t_s: float):
            feed.requests += 1
            repeated = t_s == feed._last_t
            if repeated and feed._last_truth is not None:
                return of_sample(feed._last_truth)
            feed._last_t = t_s
            feed._last_truth = None
            if interpolated and segments:
                seg = segments[-1]
                f = (t_s - seg.t0) * seg.inv_dt
                if 0.0 < f < 1.0 and t_s <= seg.t1:
                    return inside(seg, f)
            seg, f = locate(t_s, repeated)
            return of_sample(seg) if f is None else inside(seg, f)
        return read

    def components(self, fields: tuple[str, ...]):
        """fn(t_s): the tuple of `truth_at(t_s).<field>` for each of `fields` (whole fields:
        tuples for vectors), each to the bit, one request (counted like truth_at): for a
        device that needs a few fields at one instant (the camera's pose) without a Truth."""
        access = [self._field_access(f, None) for f in fields]
        samplers = [a[0] for a in access]
        insides = [a[1] for a in access]
        feed = self
        locate = self._locate

        def read(t_s: float):
            feed.requests += 1
            repeated = t_s == feed._last_t
            if repeated and feed._last_truth is not None:
                truth = feed._last_truth
                return tuple([of_sample(truth) for of_sample in samplers])
            feed._last_t = t_s
            feed._last_truth = None
            seg, f = locate(t_s, repeated)
            if f is None:
                return tuple([of_sample(seg) for of_sample in samplers])
            return tuple([inside(seg, f) for inside in insides])
        return read

    def _field_access(self, field: str, index):
        """(of_sample(truth), inside(segment, f)): the field (element) of a whole Truth, and
        inside a segment at fraction f in (0, 1). ValueError for a field that is not read alone."""
        if field not in COMPONENT_FIELDS:
            raise ValueError(f"truth component: {field!r} is not one of {', '.join(COMPONENT_FIELDS)}")
        vector = field in VECTORS
        if index is not None and not (vector and index in (0, 1, 2)):
            raise ValueError(f"truth component: {field}[{index!r}]: only a vector field has elements 0..2")
        if index is None:
            def of_sample(truth):
                return getattr(truth, field)
        else:
            def of_sample(truth):
                return getattr(truth, field)[index]
        return of_sample, _segment_reader(field, index)

    def _locate(self, t_s: float, repeated: bool):
        """Where `truth_at(t_s)` finds its value, as _truth_at does, counting a future or stale
        instant unless `repeated`: (a sample, None) or (a segment, the fraction f in (0, 1) of
        t_s in it)."""
        samples = self._samples
        if not samples:
            raise RuntimeError("truth_at: the plant has not been started")
        if t_s > samples[-1].t_s:
            if not repeated:
                self.future_requests += 1
            return samples[-1], None
        if t_s < samples[0].t_s:
            if not repeated:
                self.stale_requests += 1
            return samples[0], None
        segments = self._segments
        i = len(segments) - 1                 # the segment _truth_at would use
        if i < 0:
            return samples[-1], None
        seg = segments[i]
        while t_s < seg.t0:
            i -= 1
            seg = segments[i]
        if self.mode == "held":
            return (seg.b if t_s >= seg.t1 else seg.a), None
        f = (t_s - seg.t0) * seg.inv_dt        # _Segment.at's ends: the samples themselves
        if f <= 0.0:
            return seg.a, None
        if f >= 1.0:
            return seg.b, None
        return seg, f


def _flat_index(field: str, index):
    """The position of a scalar field (or a vector's element) in _Segment.a_flat, or None for
    the angles and whole vectors."""
    if field in SCALARS:
        return _flat_offset(field)
    if field in VECTORS and index is not None:
        return _flat_offset(field) + index
    return None
