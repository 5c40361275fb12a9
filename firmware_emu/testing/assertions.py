"""Timing assertions with a tolerance and a message that says what moved and by how much.

    assert_period(t.irq("T1"), 147456, tol_cycles=0)
        T1 period 147457 cycles at event 812, expected 147456 +- 0 (request at cycle 119758465,
        16.243 s; 1 of 1499 periods outside)
    assert_latency(t.irq("U2RX"), max_cycles=400, percentile=99)
        U2RX latency p99 412 cycles > 400 (max 530 at cycle 7408816, 1.005 s; 1400 runs)
    assert_no_overrun(t, "UART2")
    assert_no_missed(t.irq("T1"))
    assert_delay(start_cycle, end_cycle, max_s=0.5, what="motor stop after the last command", fcy_hz=...)
    assert_bytes(line.data[:7], b"\\xb5\\x62\\x01\\x02\\x1c\\x00...", what="U2RX")

Each raises AssertionError (pytest shows the message as the failure); each returns what it
measured, so a test can print or reuse it. "event k" counts from 0: the k-th request, the one
that ended the period that moved.
"""
from __future__ import annotations

import numpy as np

from .irq_timing import percentile as _percentile

__all__ = ["assert_period", "assert_latency", "assert_service", "assert_no_overrun", "assert_no_missed",
           "assert_delay", "assert_bytes", "assert_within"]


def _at(cycle, fcy_hz):
    return f"cycle {int(cycle)}, {cycle / fcy_hz:.6g} s"


def assert_period(irq, expected_cycles, tol_cycles=0, of="requests"):
    """Every period of `irq` (an IrqTiming) within expected +- tol cycles. `of`: "requests" (flag
    rises: the hardware's period) or "entries" (ISR entries: the period with latency jitter).
    Returns the periods."""
    times = irq.requests if of == "requests" else irq.entries
    periods = np.diff(times)
    if len(periods) == 0:
        raise AssertionError(f"{irq.source} period: fewer than 2 {of} in the trace ({len(times)})")
    off = np.abs(periods - expected_cycles) > tol_cycles
    if off.any():
        k = int(np.flatnonzero(off)[0])
        label = "period" if of == "requests" else "entry period"
        raise AssertionError(
            f"{irq.source} {label} {int(periods[k])} cycles at event {k + 1}, expected {expected_cycles} "
            f"+- {tol_cycles} ({of[:-1]} at {_at(times[k + 1], irq.fcy_hz)}; moved by "
            f"{int(periods[k]) - expected_cycles:+d}; {int(off.sum())} of {len(periods)} periods outside)")
    return periods


def _percentile_check(irq, values, label, max_cycles, percentile):
    if not len(values):
        raise AssertionError(f"{irq.source} {label}: no ISR runs in the trace")
    v = _percentile(values, percentile)
    if v > max_cycles:
        worst = int(np.argmax(values))
        tag = "max" if percentile == 100 else f"p{percentile:g}"
        raise AssertionError(
            f"{irq.source} {label} {tag} {v} cycles > {max_cycles} (max {int(values[worst])} at "
            f"{_at(irq.entries[worst], irq.fcy_hz)}; {int((values > max_cycles).sum())} of {len(values)} "
            f"runs over)")
    return v


def assert_latency(irq, max_cycles, percentile=100):
    """The latency (request to the ISR's first instruction) at `percentile` (nearest rank; 100 =
    the worst) <= max_cycles. Returns that latency."""
    lat = irq.latencies[irq.latencies >= 0]
    return _percentile_check(irq, lat, "latency", max_cycles, percentile)


def assert_service(irq, max_cycles, percentile=100):
    """The ISR's own cycles per run (nested ISRs excluded) at `percentile` <= max_cycles."""
    done = ~irq.cut
    return _percentile_check(irq, irq.service[done], "service time", max_cycles, percentile)


def assert_no_overrun(trace, uart):
    """No receive overrun (OERR) on `uart` ("UART1" / "UART2") in the trace."""
    ev = trace.events(f"{uart}.OERR")
    if len(ev):
        raise AssertionError(f"{uart} receive overrun (OERR) at {_at(ev.cycles[0], trace.fcy_hz)}: "
                             f"{len(ev)} words lost in the trace")
    return 0


def assert_no_missed(irq):
    """No flag raised again while still pending (a lost interrupt)."""
    if len(irq.missed):
        raise AssertionError(f"{irq.source} missed {len(irq.missed)} interrupts (flag set again while "
                             f"pending), the first at {_at(irq.missed[0], irq.fcy_hz)}")
    return 0


def assert_delay(start_cycle, end_cycle, *, fcy_hz, max_s=None, min_s=None, what="delay"):
    """`end - start` (cycles) within [min_s, max_s] seconds. Returns the delay in seconds."""
    if end_cycle is None:
        raise AssertionError(f"{what}: never happened (from {_at(start_cycle, fcy_hz)})")
    d = (end_cycle - start_cycle) / fcy_hz
    if max_s is not None and d > max_s:
        raise AssertionError(f"{what} {d * 1e3:.3f} ms > {max_s * 1e3:g} ms (late by {(d - max_s) * 1e3:.3f} ms; "
                             f"from {_at(start_cycle, fcy_hz)} to {_at(end_cycle, fcy_hz)})")
    if min_s is not None and d < min_s:
        raise AssertionError(f"{what} {d * 1e3:.3f} ms < {min_s * 1e3:g} ms (early by {(min_s - d) * 1e3:.3f} ms; "
                             f"from {_at(start_cycle, fcy_hz)} to {_at(end_cycle, fcy_hz)})")
    return d


def assert_bytes(actual, expected, what="bytes"):
    """Two byte strings equal; else the first differing byte, both values and both lengths."""
    actual, expected = bytes(actual), bytes(expected)
    if actual == expected:
        return actual
    n = min(len(actual), len(expected))
    k = next((i for i in range(n) if actual[i] != expected[i]), n)
    if k < n:
        raise AssertionError(f"{what} differ at byte {k}: 0x{actual[k]:02X}, expected 0x{expected[k]:02X} "
                             f"({len(actual)} bytes, expected {len(expected)})")
    raise AssertionError(f"{what}: {len(actual)} bytes, expected {len(expected)} (equal up to byte {n})")


def assert_within(value, expected, tol, what="value", unit="cycles"):
    """|value - expected| <= tol."""
    if abs(value - expected) > tol:
        raise AssertionError(f"{what} {value:g} {unit}, expected {expected:g} +- {tol:g} "
                             f"(moved by {value - expected:+g})")
    return value
