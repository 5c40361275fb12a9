"""Convert a binary trace to VCD for GTKWave and sigrok / PulseView, with a GTKWave save file.

One file that both read whole. libsigrok 0.5 (Debian's sigrok-cli 0.7, PulseView 0.4) reads
VCD `b` vectors of one digit only: the first multi-bit value (`b100 !`, the IPL going to 4, or a
UART byte) ends its import with "Unexpected vector format!", so the earlier files, which held
the IPL and the UART bytes as `integer` variables, decoded in sigrok only up to the first one
(the first I2C transaction, in a gondola run). Every multi-bit value is therefore a VCD `real`
here: GTKWave shows it as a number, libsigrok 0.5 skips it (identifier and all) and later
libsigrok versions show it as an analog channel. Every 1-bit variable has a name of its own
(sigrok ignores scopes, so two `flag`s would be two channels of one name).

Scopes (GTKWave's tree; sigrok's channels are the 1-bit ones, in this order):
  pins     the MCU's pins, each a real 1-bit waveform:
           U1TX U1RX U2TX U2RX   8N1 frames (start bit 0, 8 data bits LSB first, stop bit 1,
                                 idle 1) at the bit time of the frame's SENDER: the UART's BRG
                                 (16 (UxBRG + 1) cycles) for TX, the far end's baud for RX
                                 (probes.py records the wires); so a baud mismatch is visible.
                                 A trace without the probes draws TX from its BYTE records and
                                 leaves the RX pins out (their received bytes are in `uart`).
           SCL SDA               the I2C bus, bit by bit (i2c.py); where SDA changes in the cycle
                                 SCL falls (hold) the trace knows the order, not the time within
                                 the cycle: in unit "ns" each later pin change of one cycle is
                                 drawn 1 ns after the one before it, so viewers and decoders see
                                 SCL fall before SDA moves (and SDA settle before SCL rises)
           PWM1H.. IC1 RB0.. RF0..   PWM outputs, input capture 1, GPIO (relays, LEDs)
  uart     U1TX_busy (wire); U1TX_byte U1RX_byte ... (real: the byte a UART sent at its start
           bit, received at its stop-bit sample; + 256 on a framing error); U1TX_fifo U2RX_fifo
           ... (real: buffer depth, probes.py)
  irq      <SRC>_IF (flag), <SRC>_ISR (1 from the first instruction to the end of RETFIE),
           <SRC>_wait (the ISR busy-waits), <SRC>_missed (real: flags set again while pending)
  cpu      ipl (real), main_idle, main_wait (wires: main's `yield IDLE` and busy-waits), resets
  events   <MODULE>_<EVENT> (real: the value of each ADC result, I2C byte, capture, OERR ...)

Time: unit="ns" stamps each change at round(cycle x 1e9 / Fcy) ns (timescale 1 ns; exact to
0.5 ns; the default). unit="cycle" stamps it at the cycle number; VCD only knows timescales of
1/10/100 s..fs and Tcy (135.634 ns at 7.3728 MHz) is none of them, so the file still declares
`$timescale 1 ns`, and its header comment, ahead of the timescale, opens with "TIME UNIT = 1
INSTRUCTION CYCLE ... NOT 1 ns" (GTKWave's "ns" axis then reads as cycles; sigrok's decoders
would take every rate for 135.6 times too fast: use unit "ns" for them).

Beside `X.vcd` goes `X.gtkw` (gtkw_save.py): GTKWave opens it (`gtkwave X.gtkw`) with the
signals grouped: interrupts, timers, UARTs, I2C, PWM, GPIO.

A trace that is truncated or corrupt raises reader.TraceFormatError (one line) before the VCD
is opened; so does a value its VCD variable cannot hold (IPL > 7, a pin level other than 0/1, a
UART word > 0x1FF, a frame byte > 0xFF, a FIFO depth below 0), which only a corrupt file holds.

Command line: `python -m firmware_emu.mcu.trace.vcd_export TRACE VCD [--unit ns|cycle] [--no-gtkw]`.
"""
from __future__ import annotations

import argparse
import os
import sys

import numpy as np

from .arrays import TraceArrays
from .gtkw_save import write_gtkw
from .probes import LINE_PREFIX, WAIT_PREFIX
from .reader import TraceFormatError
from .tracer import BAUD_FRACTION, KINDS
from .vcd_writer import VcdWriter

__all__ = ["export_vcd", "UART_PINS", "main"]

UART_PINS = ("U1TX", "U1RX", "U2TX", "U2RX")
# the category each exported kind belongs to: one name is one variable, of one category
_CATEGORY = {"FLAG": "irq", "MISSED": "irq", "ISR_ENTER": "irq", "ISR_EXIT": "irq", "IPL": "ipl",
             "SIGNAL": "wire", "BYTE": "byte", "FRAME": "line", "BAUD": "line", "FIFO": "fifo",
             "IDLE": "idle", "WAIT": "wait", "EVENT": "event", "RESET": "reset", "END": "end"}
_MAX = {"IPL": 7, "SIGNAL": 1, "BYTE": 0x1FF, "FRAME": 0xFF}
_ORDER = 16            # a change's order key: record index x 16 (+ bit number for frame edges)
_IDLE_HIGH = ("SCL", "SDA") + UART_PINS


def _check(t):
    """Refuse what only a corrupt trace holds (values out of their variables' range, one name
    used by two kinds of variable)."""
    for kind, top in _MAX.items():
        c, v = t.select(kind)
        bad = np.flatnonzero(v > top)
        if len(bad):
            m = t.mask(kind)
            nid = t.name_id[m][bad[0]]
            raise TraceFormatError(f"{t.path}: {kind} {t.names[nid]} = {v[bad[0]]} at cycle {c[bad[0]]} is "
                                   f"out of range (max {top}): corrupt trace")
    c, v = t.select("BAUD")
    if (v == 0).any():
        raise TraceFormatError(f"{t.path}: BAUD with a bit time of 0 at cycle {c[v == 0][0]}: corrupt trace")
    cat = np.zeros(256, dtype=np.int64)
    cats = sorted(set(_CATEGORY.values()))
    for k, name in _CATEGORY.items():
        cat[KINDS[k]] = 1 + cats.index(name)
    code = cat[t.kind]
    keep = code > 0
    pairs = np.unique(t.name_id[keep].astype(np.int64) * 64 + code[keep])
    ids = pairs // 64
    dup = np.flatnonzero(ids[1:] == ids[:-1])
    if len(dup):
        nid = int(ids[dup[0]])
        a, b = cats[int(pairs[dup[0]] % 64) - 1], cats[int(pairs[dup[0] + 1] % 64) - 1]
        first = int(np.flatnonzero(t.name_id == nid)[0])
        raise TraceFormatError(f"{t.path}: {t.names[nid]} appears as {a} and as {b} "
                               f"(cycle {t.cycle[first]}): corrupt trace")


class _Changes:
    """Every value change, collected as arrays, merged at the end by (time, order)."""

    def __init__(self, t, unit):
        self.t = t
        self.unit = unit
        self.times, self.orders, self.texts = [], [], []
        scale = 1e9 / t.fcy_hz
        self._to_time = (lambda c: np.rint(np.asarray(c, dtype=np.float64) * scale).astype(np.int64)) \
            if unit == "ns" else (lambda c: np.rint(np.asarray(c, dtype=np.float64)).astype(np.int64))

    def add(self, ident, real, cycles, values, orders, offsets=None):
        if not len(cycles):
            return
        times = self._to_time(cycles)
        if offsets is not None and self.unit == "ns":
            times = times + offsets
        self.times.append(times)
        self.orders.append(np.asarray(orders, dtype=np.int64))
        if real:
            self.texts.append(["r%.16g %s" % (v, ident) for v in np.asarray(values).tolist()])
        else:
            self.texts.append([("1" if v else "0") + ident for v in np.asarray(values).tolist()])

    def write(self, w):
        if not self.times:
            return
        times = np.concatenate(self.times)
        orders = np.concatenate(self.orders)
        texts = [s for part in self.texts for s in part]
        order = np.lexsort((orders, times))
        times = times[order]
        # a sub-cycle offset never reaches the next cycle's time, but make the file monotonic
        # whatever happens
        times = np.maximum.accumulate(times)
        w.changes(times.tolist(), [texts[i] for i in order.tolist()])


def _frame_edges(t, name, pin_records=None):
    """(cycles as float, levels, orders) of a UART pin from its FRAME / BAUD records."""
    m_frame = t.mask("FRAME", name)
    m_baud = t.mask("BAUD", name)
    f_idx = np.flatnonzero(m_frame)
    if not len(f_idx):
        return None
    b_idx = np.flatnonzero(m_baud)
    if not len(b_idx):
        raise TraceFormatError(f"{t.path}: {name} has frames but no BAUD record before them: corrupt trace")
    k = np.searchsorted(b_idx, f_idx) - 1
    if (k < 0).any():
        first = f_idx[k < 0][0]
        raise TraceFormatError(f"{t.path}: FRAME {name} at cycle {t.cycle[first]} comes before its line's "
                               f"BAUD record: corrupt trace")
    bit = t.value[b_idx[k]].astype(np.float64) / BAUD_FRACTION
    return _bit_edges(t.cycle[f_idx].astype(np.float64), t.value[f_idx].astype(np.int64), bit, f_idx)


def _bit_edges(starts, data, bit, rec_idx):
    n = len(starts)
    k = np.arange(10)
    levels = np.empty((n, 10), dtype=np.int8)
    levels[:, 0] = 0
    levels[:, 1:9] = (data[:, None] >> np.arange(8)[None, :]) & 1
    levels[:, 9] = 1
    prev = np.concatenate([np.ones((n, 1), dtype=np.int8), levels[:, :-1]], axis=1)
    change = levels != prev
    cycles = starts[:, None] + k[None, :] * bit[:, None]
    orders = rec_idx[:, None] * _ORDER + k[None, :]
    return cycles[change], levels[change], orders[change]


def _tx_from_bytes(t, uart):
    """A TX pin from a trace without the line probes: BYTE uartN.tx at the start bit and the
    busy signal's fall at the stop bit's end give each frame and its bit time."""
    m = t.mask("BYTE", f"{uart}.tx")
    idx = np.flatnonzero(m)
    if not len(idx):
        return None
    bc, bv = t.select("SIGNAL", f"{uart}.tx_busy")
    falls = np.sort(bc[bv == 0])
    starts = t.cycle[idx]
    j = np.searchsorted(falls, starts, "right")
    ok = j < len(falls)
    bit = np.where(ok, (falls[np.minimum(j, len(falls) - 1)] - starts) / 10.0, 0.0)
    ok &= bit > 0
    return _bit_edges(starts[ok].astype(np.float64), t.value[idx][ok].astype(np.int64), bit[ok], idx[ok])


def _same_cycle_rank(cycles):
    """0 for the first of a run of equal cycles, 1 for the second, ..."""
    n = len(cycles)
    if not n:
        return np.zeros(0, dtype=np.int64)
    start = np.concatenate([[True], cycles[1:] != cycles[:-1]])
    first = np.maximum.accumulate(np.where(start, np.arange(n), 0))
    return np.minimum(np.arange(n) - first, 100)


def export_vcd(trace_path, vcd_path, unit="ns", pin_aliases=None, gtkw=True, named=None):
    """Write `vcd_path` (and, with `gtkw`, the GTKWave save file beside it: same name, `.gtkw`)
    from the trace at `trace_path`. `pin_aliases` ({"RF0": "relay_motor1", ...}) name the board's
    pins in the save file. `named`: the path the VCD will have once complete, when `vcd_path` is
    a temporary name (the save file is written beside, and refers to, that one). Returns the
    paths written."""
    if unit not in ("ns", "cycle"):
        raise ValueError(f"export_vcd: unit must be 'ns' or 'cycle', got {unit!r}")
    t = TraceArrays.load(trace_path)      # checked whole before the VCD is opened
    _check(t)
    fcy = t.fcy_hz
    idx_all = np.arange(len(t), dtype=np.int64) * _ORDER
    tcy = f"Tcy = {1e9 / fcy:.3f} ns"
    if unit == "ns":
        comment = (f"dsPIC30F4011 model trace; Fcy = {fcy} Hz ({tcy}); time unit = 1 ns "
                   f"(each change at round(cycle x 1e9 / Fcy), within 0.5 ns; pin changes of one "
                   f"cycle 1 ns apart, in their order); multi-bit values are VCD reals")
    else:
        comment = (f"TIME UNIT = 1 INSTRUCTION CYCLE (Tcy = {1e9 / fcy:.3f} ns), NOT 1 ns: the "
                   f"$timescale 1 ns below is a placeholder VCD requires; read every ns as one "
                   f"cycle. dsPIC30F4011 model trace; Fcy = {fcy} Hz; multi-bit values are VCD reals")
    ch = _Changes(t, unit)
    layout = []        # (scope, name, real, init, adder) in header order

    def later(scope, name, real, init, fn):
        layout.append((scope, name, real, init, fn))

    # -- pins -----------------------------------------------------------------------------------
    sig_names = t.names_of("SIGNAL", "sig.")
    pins = {}
    probed = t.mask("END").any()          # recorded with the bench's probes: every wire is in it
    for pin in UART_PINS:
        edges = _frame_edges(t, LINE_PREFIX + pin)
        if edges is None and pin.endswith("TX"):
            edges = _tx_from_bytes(t, f"uart{pin[1]}")
        if edges is None and not probed:
            continue                      # an RX pin the trace cannot draw (no probes): left out
        # with the probes every UART pin is drawn, idle (high) when nothing crossed it
        pins[pin] = ("frames", edges if edges is not None else (np.zeros(0), np.zeros(0, dtype=np.int8),
                                                                  np.zeros(0, dtype=np.int64)))
    for name in sig_names:
        pins[name[4:]] = ("signal", name)
    m_sig = t.mask("SIGNAL")
    sig_idx = np.flatnonzero(m_sig & np.isin(t.name_id, [t.ids[n] for n in sig_names]))
    sig_rank = _same_cycle_rank(t.cycle[sig_idx])
    rank_of = dict(zip(sig_idx.tolist(), sig_rank.tolist()))
    for pin in sorted(pins, key=_pin_order):
        kind, what = pins[pin]
        if kind == "frames":
            cycles, levels, orders = what
            later("pins", pin, False, 1, lambda i, c=cycles, lv=levels, o=orders: ch.add(i, False, c, lv, o))
        else:
            m = t.mask("SIGNAL", what)
            ridx = np.flatnonzero(m)
            offsets = np.array([rank_of.get(r, 0) for r in ridx.tolist()], dtype=np.int64)
            later("pins", pin, False, 1 if pin in _IDLE_HIGH else 0,
                  lambda i, r=ridx, off=offsets: ch.add(i, False, t.cycle[r], t.value[r], idx_all[r], off))
    # -- uart -----------------------------------------------------------------------------------
    for n in (1, 2):
        u = f"uart{n}"
        busy = t.mask("SIGNAL", f"{u}.tx_busy")
        if busy.any():
            r = np.flatnonzero(busy)
            later("uart", f"U{n}TX_busy", False, 0, lambda i, r=r: ch.add(i, False, t.cycle[r], t.value[r], idx_all[r]))
        for d in ("tx", "rx"):
            m = t.mask("BYTE", f"{u}.{d}")
            if m.any():
                r = np.flatnonzero(m)
                later("uart", f"U{n}{d.upper()}_byte", True, 0,
                      lambda i, r=r: ch.add(i, True, t.cycle[r], t.value[r], idx_all[r]))
        for d in ("tx", "rx"):
            m = t.mask("FIFO", f"{u}.{d}_fifo")
            if m.any():
                r = np.flatnonzero(m)
                depth = np.cumsum(t.value[r].astype(np.int64).astype(np.uint32).view(np.int32).astype(np.int64))
                if (depth < 0).any():
                    b = int(np.flatnonzero(depth < 0)[0])
                    raise TraceFormatError(f"{t.path}: FIFO {u}.{d}_fifo below 0 at cycle {t.cycle[r[b]]}: "
                                           f"corrupt trace")
                later("uart", f"U{n}{d.upper()}_fifo", True, 0,
                      lambda i, r=r, dp=depth: ch.add(i, True, t.cycle[r], dp, idx_all[r]))
    # -- irq --------------------------------------------------------------------------------------
    irq_names = sorted(set(t.names_of("FLAG", "irq.") + t.names_of("ISR_ENTER", "irq.")
                           + t.names_of("MISSED", "irq.") + t.names_of("ISR_EXIT", "irq.")))
    waits = t.names_of("WAIT", WAIT_PREFIX)
    for name in irq_names:
        src = name[4:]
        m = t.mask("FLAG", name)
        r = np.flatnonzero(m)
        later("irq", f"{src}_IF", False, 0, lambda i, r=r: ch.add(i, False, t.cycle[r], t.value[r] & 1, idx_all[r]))
        r = np.flatnonzero(t.mask(("ISR_ENTER", "ISR_EXIT"), name))
        later("irq", f"{src}_ISR", False, 0,
              lambda i, r=r: ch.add(i, False, t.cycle[r], t.kind[r] == KINDS["ISR_ENTER"], idx_all[r]))
        mine = [w for w in waits if w.split(".")[1] == src]
        if mine:
            later("irq", f"{src}_wait", False, 0, lambda i, names=tuple(mine): _intervals(ch, t, i, "WAIT", names))
        r = np.flatnonzero(t.mask("MISSED", name))
        if len(r):
            later("irq", f"{src}_missed", True, 0,
                  lambda i, r=r: ch.add(i, True, t.cycle[r], np.arange(1, len(r) + 1), idx_all[r]))
    # -- cpu ----------------------------------------------------------------------------------------
    r = np.flatnonzero(t.mask("IPL"))
    later("cpu", "ipl", True, 0, lambda i, r=r: ch.add(i, True, t.cycle[r], t.value[r], idx_all[r]))
    if t.mask("IDLE").any():
        later("cpu", "main_idle", False, 0, lambda i: _intervals(ch, t, i, "IDLE", ("main.idle",)))
    main_waits = tuple(w for w in waits if w.split(".")[1] == "main")
    if main_waits:
        later("cpu", "main_wait", False, 0, lambda i: _intervals(ch, t, i, "WAIT", main_waits))
    r = np.flatnonzero(t.mask("RESET"))
    if len(r):
        later("cpu", "resets", True, 0, lambda i, r=r: ch.add(i, True, t.cycle[r], np.arange(1, len(r) + 1), idx_all[r]))
    # -- events -------------------------------------------------------------------------------------
    for name in t.names_of("EVENT"):
        r = np.flatnonzero(t.mask("EVENT", name))
        later("events", name.replace(".", "_"), True, 0,
              lambda i, r=r: ch.add(i, True, t.cycle[r], t.value[r], idx_all[r]))

    vcd_path = os.fspath(vcd_path)
    with open(vcd_path, "w") as f:
        w = VcdWriter(f, timescale="1 ns", comment=comment, version="airship-rig firmware_emu.mcu")
        declared = []
        for scope, name, real, init, fn in layout:
            i = w.var(scope, name, real, init)
            declared.append((scope, name, real))
            fn(i)
        w.end_header()
        ch.write(w)
    written = [vcd_path]
    if gtkw:
        written.append(write_gtkw(named or vcd_path, declared, pin_aliases or {}))
    return written


def _intervals(ch, t, ident, kind, names):
    """A wire that is 1 over each IDLE / WAIT record's interval (the record is stamped at the
    interval's end, its value the length)."""
    m = t.mask(kind) & np.isin(t.name_id, [t.ids[n] for n in names])
    r = np.flatnonzero(m)
    if not len(r):
        return
    end = t.cycle[r]
    start = end - t.value[r].astype(np.int64)
    order = np.arange(len(t), dtype=np.int64)[r] * _ORDER
    ch.add(ident, False, np.concatenate([start, end]), np.concatenate([np.ones(len(r)), np.zeros(len(r))]),
           np.concatenate([order, order + 1]))


def _pin_order(pin):
    """UART pins, I2C, PWM, input capture, then the ports in name order."""
    if pin in UART_PINS:
        return (0, UART_PINS.index(pin), "")
    if pin in ("SCL", "SDA"):
        return (1, 0 if pin == "SCL" else 1, "")
    if pin.startswith("PWM"):
        return (2, 0, pin)
    if pin.startswith("IC"):
        return (3, 0, pin)
    return (4, 0, pin)


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m firmware_emu.mcu.trace.vcd_export",
                                description="Convert an MCU event trace (mcu.trace_to) to VCD for GTKWave "
                                            "and sigrok/PulseView, with a GTKWave save file beside it.")
    p.add_argument("trace", help="binary trace file written by mcu.trace_to()")
    p.add_argument("vcd", help="VCD file to write")
    p.add_argument("--unit", choices=("ns", "cycle"), default="ns",
                   help="time axis: nanoseconds (default) or instruction cycles (the VCD still declares "
                        "$timescale 1 ns; its header comment says 1 unit = 1 Tcy)")
    p.add_argument("--no-gtkw", action="store_true", help="do not write the GTKWave save file (VCD.gtkw)")
    args = p.parse_args(argv)
    try:
        export_vcd(args.trace, args.vcd, unit=args.unit, gtkw=not args.no_gtkw)
    except (TraceFormatError, OSError) as e:
        print(f"vcd_export: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
