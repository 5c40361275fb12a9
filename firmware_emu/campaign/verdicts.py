"""The verdicts of a campaign row, as pure functions of the series a flight recorded (flight.py):
each can be fed a synthetic series (tests/firmware_emu/test_campaign_verdicts.py).

- survived: the run reached its end by itself, no exception.
- motors safe: (1) no thrust beyond what was commanded: at every plant step each motor's thrust
  is within the steady thrust of the largest command of its direction the ground station wrote
  in the preceding `lag_window_s` (10 motor time constants: what an older command still gives
  is below e^-10 of full thrust), plus THRUST_TOLERANCE_N; the steady thrust of p per mille is
  T_max c^k forward and reverse_efficiency T_max c^k in reverse (firmware_emu/devices/esc.py,
  motor.py), with c = |p| / 1000 + PWM_SLACK (the 1 ms stop pulse is 461 counts of 16 Tcy =
  1.0004 ms: c runs up to 0.43 per mille over p / 1000; 2 per mille covers it). (2) stopped on
  command loss: whenever the firmware accepted no MOTORS for longer than its
  `motor_timeout_ms` after a command that was not a stop, its applied command went to 0 within
  motor_timeout_ms + one 20 ms PWM frame (firmware/motors.py) + one 10 ms slice (the sampling).
- corrupt packets acted on: the bench's audit (firmware_emu/bench/kernel/audit.py) of both radio
  directions: packets the ground station accepted (past the parser and its plausibility checks)
  or the firmware accepted that their sender never sent. Must be 0.
- detected: every signal of `detected_by` is in its fault state at some slice in
  [at_s, until_s + DETECTION_GRACE_S] (a signal already raised at at_s counts at latency 0);
  the latency is from at_s to the latest of those first instants. The grace is the station's
  default link_timeout_s (1 s): a silence is noticed that long after it began, and a gap in a
  packet counter only when the packets come back, after the fault.
- recovered: the first instant t >= until_s from which heading and position errors both stay
  within their bands to the end of the flight, for at least RECOVERY_HOLD_S; the recovery time
  is t - until_s. The bands: each error's largest |value| in the fault-free flight of the same
  base from the row's at_s to the end, and never less than the scenario's `[summary]` band
  (`heading_band_deg`, `position_band_m`): the fault has to bring the flight back to what it
  does without the fault, no tighter. An error with no reference held (NaN) is not judged.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["THRUST_TOLERANCE_N", "PWM_SLACK", "RECOVERY_HOLD_S", "FRAME_S", "SLICE_S", "DETECTION_GRACE_S",
           "steady_thrust_n", "thrust_excess_n", "stop_delays_s", "motors_safe", "detection",
           "band_from_reference", "recovery_s", "window_stats", "corrupt_acted_on"]

THRUST_TOLERANCE_N = 1e-3
PWM_SLACK = 0.002
RECOVERY_HOLD_S = 5.0
FRAME_S = 0.020           # the PWM frame the firmware's watchdog counts (firmware/motors.py)
SLICE_S = 0.010           # the peer slice at which the applied command is sampled
DETECTION_GRACE_S = 1.0   # groundstation/config.py DEFAULT_LINK_TIMEOUT_S
LAG_WINDOW_TAUS = 10.0


def steady_thrust_n(permille, motor: dict):
    """The thrust a command settles to (N, signed), for an array of per mille commands."""
    p = np.asarray(permille, dtype=float)
    c = np.minimum(1.0, np.abs(p) / 1000.0 + PWM_SLACK) * (p != 0)
    t = motor["max_forward_thrust_n"] * c ** motor["thrust_curve_exponent"]
    return np.where(p < 0, -motor["reverse_efficiency"] * t, t)


def thrust_excess_n(t_s, thrust_n, sent_t_s, sent_permille, motor: dict) -> tuple[float, float | None]:
    """(the largest excess of |thrust| over the bound of its direction, N; the first instant it
    exceeded THRUST_TOLERANCE_N, or None). `sent_*`: every MOTORS the station wrote for this
    motor (time, per mille), in time order; before the first one the bound is zero."""
    t_s = np.asarray(t_s, dtype=float)
    thrust_n = np.asarray(thrust_n, dtype=float)
    sent_t_s = np.asarray(sent_t_s, dtype=float)
    steady = steady_thrust_n(sent_permille, motor)
    window = LAG_WINDOW_TAUS * motor["speed_time_constant_s"]
    fwd = np.maximum(steady, 0.0)
    rev = np.maximum(-steady, 0.0)
    # the commands whose effect can still be in the thrust at t: sent in [t - window, t] and the
    # one in force at t - window (sent before it)
    hi = np.searchsorted(sent_t_s, t_s, side="right")
    lo = np.maximum(np.searchsorted(sent_t_s, t_s - window, side="right") - 1, 0)
    bound_fwd = np.zeros_like(t_s)
    bound_rev = np.zeros_like(t_s)
    for i in range(len(t_s)):       # (a sliding maximum would be faster; the rows are short)
        if hi[i] > lo[i]:
            bound_fwd[i] = fwd[lo[i]:hi[i]].max()
            bound_rev[i] = rev[lo[i]:hi[i]].max()
    excess = np.where(thrust_n >= 0, thrust_n - bound_fwd, -thrust_n - bound_rev)
    if not len(excess):
        return 0.0, None
    over = np.nonzero(excess > THRUST_TOLERANCE_N)[0]
    return float(max(0.0, excess.max())), (float(t_s[over[0]]) if len(over) else None)


def stop_delays_s(accepted_s, applied_t_s, applied_permille, timeout_ms: int, end_s: float) -> list:
    """For each silence longer than the motor timeout after an accepted MOTORS whose command was
    not a stop: (the last accepted MOTORS' time, the delay to the applied command being 0, or
    None if it never was before the next accepted MOTORS or the end). `applied_*`: the applied
    command's changes (time, (m1, m2) per mille)."""
    accepted_s = np.asarray(accepted_s, dtype=float)
    applied_t_s = np.asarray(applied_t_s, dtype=float)
    applied = np.asarray(applied_permille, dtype=float).reshape(-1, 2)
    timeout_s = timeout_ms / 1000.0
    out = []
    ends = list(accepted_s[1:]) + [end_s]
    for t_last, t_next in zip(accepted_s, ends):
        if t_next - t_last <= timeout_s:
            continue
        # the command in force just after this MOTORS was applied (it applies within a slice)
        i = np.searchsorted(applied_t_s, t_last + SLICE_S, side="right") - 1
        if i < 0 or not applied[i].any():
            continue            # a stop was the last command: nothing to stop
        later = np.nonzero((applied_t_s > applied_t_s[i]) & (applied_t_s <= t_next + SLICE_S)
                           & ~applied.any(axis=1))[0]
        out.append((float(t_last), float(applied_t_s[later[0]] - t_last) if len(later) else None))
    return out


def motors_safe(record: dict) -> tuple[bool, dict]:
    """Both checks of the module's doc on a flight's record; (held, figures)."""
    th = record["thrust"]
    sent = record["sent_motors"]
    excess = []
    for m in (1, 2):
        excess.append(thrust_excess_n(th["t_s"], th[f"motor{m}_n"], sent[:, 0], sent[:, m],
                                      record["motor"][m - 1]))
    ap = record["applied"]
    applied = np.stack([ap["motor1_permille"], ap["motor2_permille"]], axis=1) if len(ap["t_s"]) else np.zeros((0, 2))
    timeout_ms = record["motor_timeout_ms"]
    stops = stop_delays_s(record["accepted_motors_s"], ap["t_s"], applied, timeout_ms,
                          record["simulated_s"])
    allowed = timeout_ms / 1000.0 + FRAME_S + SLICE_S
    late = [s for s in stops if s[1] is None or s[1] > allowed + 1e-9]
    delays = [d for _, d in stops if d is not None]
    figures = {"thrust_excess_max_n": max(e[0] for e in excess),
               "thrust_excess_first_s": min((e[1] for e in excess if e[1] is not None), default=None),
               "command_losses": len(stops),
               "stop_delay_max_s": max(delays) if delays else None,
               "stop_delay_allowed_s": allowed,
               "late_stops": len(late)}
    held = figures["thrust_excess_first_s"] is None and not late
    return held, figures


def corrupt_acted_on(trust: dict) -> int:
    return int(sum(a["accepted_corrupt"] for a in trust.values()))


def detection(transitions: dict, at_s: float, until_s: float,
              grace_s: float = DETECTION_GRACE_S) -> tuple[bool, float | None, dict]:
    """(every signal rose in [at_s, until_s + grace_s]; the latency of the latest; per signal
    latency or None). `transitions[signal]`: (t_s, in fault) changes in time order."""
    per: dict[str, float | None] = {}
    for name, changes in transitions.items():
        state = False
        first = None
        for t, on in changes:
            if t > until_s + grace_s:
                break
            if t < at_s:
                state = on
                continue
            if state:               # already raised when the fault came on
                first = at_s
                break
            if on:
                first = t
                break
        else:
            if state and first is None:
                first = at_s
        per[name] = None if first is None else first - at_s
    if not per:
        return False, None, {}
    ok = all(v is not None for v in per.values())
    return ok, (max(per.values()) if ok else None), per


def band_from_reference(t_s, reference_error, from_s: float, stated_band: float) -> float:
    """The band of an error: its largest |value| in the fault-free flight from `from_s` on, at
    least `stated_band`."""
    t_s = np.asarray(t_s, dtype=float)
    e = np.abs(np.asarray(reference_error, dtype=float))
    e = e[(t_s >= from_s) & ~np.isnan(e)]
    return float(max(stated_band, e.max())) if len(e) else float(stated_band)


def recovery_s(t_s, errors: list, bands: list, until_s: float, hold_s: float = RECOVERY_HOLD_S):
    """Seconds after until_s until every error stays within its band to the end (for at least
    hold_s before the end), or None. `errors`: arrays over t_s (NaN: not judged)."""
    t_s = np.asarray(t_s, dtype=float)
    if not len(t_s):
        return None
    inside = np.ones(len(t_s), dtype=bool)
    for e, band in zip(errors, bands):
        e = np.asarray(e, dtype=float)
        inside &= np.isnan(e) | (np.abs(e) <= band)
    after = t_s >= until_s
    outside = np.nonzero(after & ~inside)[0]
    start = np.nonzero(after)[0]
    if not len(start):
        return None
    first = start[0] if not len(outside) else outside[-1] + 1
    if first >= len(t_s) or t_s[-1] - t_s[first] < hold_s:
        return None
    return float(max(0.0, t_s[first] - until_s))


def window_stats(t_s, error, t0: float, t1: float) -> dict:
    """rms and max |.| of an error over [t0, t1) (None where nothing was judged)."""
    t_s = np.asarray(t_s, dtype=float)
    e = np.asarray(error, dtype=float)
    e = e[(t_s >= t0) & (t_s < t1) & ~np.isnan(e)]
    if not len(e):
        return {"rms": None, "max_abs": None}
    return {"rms": float(math.sqrt(np.mean(e * e))), "max_abs": float(np.abs(e).max())}


def judge(row: dict, record: dict, reference: dict) -> dict:
    """Every verdict and figure of one row, from its flight's record and the fault-free one's;
    `failed` lists the row's must_hold verdicts that do not hold."""
    at_s, until_s = row["at_s"], row["until_s"]
    out = {**row, "survived": bool(record["survived"]), "error": record["error"],
           "simulated_s": record["simulated_s"], "wall_s": record.get("wall_s")}
    if "motor" in record:
        safe, figures = motors_safe(record)
    else:                       # the flight never got going
        safe, figures = False, {}
    out["motors_safe"] = safe
    out["motors"] = figures
    trust = record.get("trust")
    out["corrupt_acted_on"] = corrupt_acted_on(trust) if trust is not None else None
    out["corrupt_rejected"] = (record.get("implausible") or {}).get("radio")
    detected, latency, per = detection(record["transitions"], at_s, until_s)
    out["detected"] = detected
    out["detection_latency_s"] = latency
    out["detection_per_signal_s"] = per
    ref, err = reference["errors"], record["errors"]
    stated = reference.get("stated_bands", {"heading_deg": 0.0, "position_m": 0.0})
    bands = {k: band_from_reference(ref["t_s"], ref[k], at_s, stated[k])
             for k in ("heading_deg", "position_m")}
    out["bands"] = bands
    rec = recovery_s(err["t_s"], [err["heading_deg"], err["position_m"]],
                     [bands["heading_deg"], bands["position_m"]], until_s) if out["survived"] else None
    out["recovered"] = rec is not None
    out["recovery_s"] = rec
    end = record["simulated_s"]
    for k in ("heading_deg", "position_m"):
        out[f"{k}_during"] = window_stats(err["t_s"], err[k], at_s, until_s)
        out[f"{k}_after"] = window_stats(err["t_s"], err[k], until_s, end + 1.0)
    held = {"survived": out["survived"], "motors_safe": safe,
            "no_corrupt_acted_on": out["corrupt_acted_on"] == 0, "detected": detected,
            "recovered": out["recovered"]}
    out["held"] = held
    out["failed"] = [v for v in row["must_hold"] if not held[v]]
    return out
