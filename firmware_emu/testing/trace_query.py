"""The query API over an MCU event trace: numpy arrays in cycles (and seconds on request).

    from firmware_emu.testing import Trace
    t = Trace.load("out/trace.vcd.mcutrace")      # or run.trace from the airship_rig fixture
    t.irq("T1").periods                            # cycles between T1's requests
    t.irq("U2RX").latencies                        # request -> first ISR instruction, per run
    t.line("U2RX").data                            # the GPS bytes as the receiver sent them
    t.pin("PWM1H").pulses()                        # ESC pulses: (rises, widths)
    t.peripheral("UART2").events["OERR"]           # register events of a peripheral
    t.seconds(cycles), t.cycles(seconds)

Per interrupt source (irq_timing.IrqTiming): requests, vectors, entries, exits, periods,
latencies, service times, preemptions and nesting depth. Per peripheral: its flags (rise, clear,
missed) and its register events (EVENT records: ADC results, OERR, TXOVF, I2C bytes, captures).
Per line (serial_lines.SerialLine): the bytes with their start-bit and stop-bit cycles, as the
sender put them on the wire; per UART (`received`): what its receiver took in. Main's idle time
and every routine's busy-waits, the CPU load per window, the UART FIFO depths, the IPL.

Everything is loaded once (mcu/trace/arrays.py, 15 bytes a record) and computed vectorised; a
10-minute gondola trace has about ten million records.
"""
from __future__ import annotations

import os

import numpy as np

from firmware_emu.mcu.irq_table import IRQS
from firmware_emu.mcu.trace.arrays import TraceArrays
from firmware_emu.mcu.trace.cpu_time import idle_intervals, load_windows, wait_intervals
from firmware_emu.mcu.trace.isr_instances import DEFAULT_ENTRY_LATENCY_CYCLES, isr_instances
from firmware_emu.mcu.trace.probes import LINE_PREFIX
from firmware_emu.mcu.trace.tracer import BAUD_FRACTION

from .irq_timing import IrqTiming
from .serial_lines import SerialLine
from .waveforms import EventSeries, FlagSeries, Intervals, Peripheral, PinWaveform

__all__ = ["Trace", "TraceQueryError", "PERIPHERAL_SOURCES"]

# the interrupt sources of each peripheral (DS70135 sec 5) and the prefix of its EVENT names
PERIPHERAL_SOURCES = {
    "UART1": ("U1RX", "U1TX"), "UART2": ("U2RX", "U2TX"), "I2C": ("MI2C", "SI2C"), "ADC": ("ADC",),
    "IC1": ("IC1",), "PWM": ("PWM",), "TIMER1": ("T1",), "TIMER2": ("T2",), "TIMER3": ("T3",),
}
_IDLE_HIGH = ("SCL", "SDA")


class TraceQueryError(LookupError):
    """A query names something the trace does not hold (the message says what it holds)."""


class Trace:
    def __init__(self, arrays: TraceArrays, entry_latency_cycles=DEFAULT_ENTRY_LATENCY_CYCLES):
        self.arrays = arrays
        self.path = arrays.path
        self.fcy_hz = arrays.fcy_hz
        self.entry_latency_cycles = entry_latency_cycles
        self._runs = None
        self._irq = {}

    @classmethod
    def load(cls, path, entry_latency_cycles=DEFAULT_ENTRY_LATENCY_CYCLES) -> "Trace":
        """`entry_latency_cycles`: the MCU's (DsPIC30F4011(entry_latency_cycles=...), default 4);
        the fixture passes the run's own."""
        return cls(TraceArrays.load(os.fspath(path)), entry_latency_cycles)

    # -- time ----------------------------------------------------------------------------------
    @property
    def end_cycle(self):
        """Where the trace was stopped (its END record; else its last record)."""
        c, _ = self.arrays.select("END")
        return int(c[0]) if len(c) else self.arrays.last_cycle

    @property
    def duration_s(self):
        return self.end_cycle / self.fcy_hz

    def seconds(self, cycles):
        return np.asarray(cycles, dtype=np.float64) / self.fcy_hz

    def cycles(self, seconds):
        return np.rint(np.asarray(seconds, dtype=np.float64) * self.fcy_hz).astype(np.int64)

    # -- interrupts ----------------------------------------------------------------------------
    @property
    def runs(self):
        """Every ISR run (mcu/trace/isr_instances.py), computed once."""
        if self._runs is None:
            self._runs = isr_instances(self.arrays, self.entry_latency_cycles)
        return self._runs

    @property
    def sources(self):
        """The interrupt sources the trace mentions, in natural order."""
        a = self.arrays
        names = set()
        for kind in ("FLAG", "MISSED", "ISR_ENTER"):
            names.update(n[4:] for n in a.names_of(kind, "irq."))
        return sorted(names, key=lambda n: IRQS.get(n, 1000))

    def irq(self, source) -> IrqTiming:
        if source not in self._irq:
            if source not in self.sources:
                known = ", ".join(self.sources) or "none"
                raise TraceQueryError(f"the trace has no interrupt source {source!r} (it has {known})")
            self._irq[source] = IrqTiming(self, source)
        return self._irq[source]

    def ipl(self):
        """(cycles, IPL) at each change."""
        c, v = self.arrays.select("IPL")
        return c, v.astype(np.int64)

    @property
    def max_nesting(self):
        return int(self.runs.depth.max()) if len(self.runs) else 0

    # -- peripherals ---------------------------------------------------------------------------
    def events(self, name) -> EventSeries:
        """A peripheral event series by its trace name: "UART2.OERR", "ADC.AN0", "I2C.TX"."""
        c, v = self.arrays.select("EVENT", name)
        return EventSeries(name, c, v.astype(np.int64))

    def peripheral(self, name) -> Peripheral:
        """Its interrupt flags and its register events (all EVENT records named `name.*`)."""
        sources = PERIPHERAL_SOURCES.get(name, (name,) if name in IRQS else ())
        events = self.arrays.names_of("EVENT", name + ".")
        if not sources and not events:
            raise TraceQueryError(f"no peripheral {name!r}: try one of {', '.join(PERIPHERAL_SOURCES)}")
        p = Peripheral(name)
        for s in sources:
            c, v = self.arrays.select("FLAG", "irq." + s)
            p.flags[s] = FlagSeries(s, c[v == 1], c[v == 0], self.arrays.select("MISSED", "irq." + s)[0])
        for e in events:
            p.events[e[len(name) + 1:]] = self.events(e)
        return p

    # -- lines and pins --------------------------------------------------------------------------
    def line(self, pin) -> SerialLine:
        """The frames on a UART pin ("U1TX", "U1RX", "U2TX", "U2RX") as their sender put them on
        the wire. A trace without the bench's probes has the TX pins only (from its BYTE records)."""
        a = self.arrays
        name = LINE_PREFIX + pin
        fi = np.flatnonzero(a.mask("FRAME", name))
        if len(fi):
            bi = np.flatnonzero(a.mask("BAUD", name))
            k = np.searchsorted(bi, fi) - 1
            bit = a.value[bi[np.maximum(k, 0)]].astype(np.float64) / BAUD_FRACTION
            return SerialLine(pin, self.fcy_hz, a.cycle[fi], a.value[fi], bit)
        if pin in ("U1TX", "U2TX"):
            uart = f"uart{pin[1]}"
            bi = np.flatnonzero(a.mask("BYTE", f"{uart}.tx"))
            if len(bi) or a.mask("END").any():
                bc, bv = a.select("SIGNAL", f"{uart}.tx_busy")
                falls = np.sort(bc[bv == 0])
                starts = a.cycle[bi]
                j = np.minimum(np.searchsorted(falls, starts, "right"), max(len(falls) - 1, 0))
                bit = (falls[j] - starts) / 10.0 if len(falls) else np.zeros(len(starts))
                return SerialLine(pin, self.fcy_hz, starts, a.value[bi], bit)
        if a.mask("END").any():                    # recorded with the probes: nothing crossed it
            return SerialLine(pin, self.fcy_hz, [], [], [])
        if pin not in ("U1TX", "U1RX", "U2TX", "U2RX"):
            raise TraceQueryError(f"no line {pin!r}: the UART pins are U1TX, U1RX, U2TX, U2RX")
        raise TraceQueryError(f"the trace has no frames for {pin}: the RX pins are recorded by the "
                              f"bench's probes (Bench(trace=...), mcu.trace.probes.attach_probes)")

    def received(self, uart):
        """What a UART's receiver took in ("UART1" or 1): bytes, FERR, stop-bit sample cycles."""
        from .serial_lines import ReceivedBytes
        n = uart if isinstance(uart, int) else int(str(uart)[-1])
        c, v = self.arrays.select("BYTE", f"uart{n}.rx")
        return ReceivedBytes(f"UART{n}", self.fcy_hz, c, v)

    def pin(self, name) -> PinWaveform:
        """A pin's level changes: "PWM1H", "SCL", "IC1", "RD3", or a UART pin (drawn from its
        frames)."""
        a = self.arrays
        c, v = a.select("SIGNAL", "sig." + name)
        if len(c):
            return PinWaveform(name, c, v, 1 if name in _IDLE_HIGH else 0)
        if name in ("U1TX", "U1RX", "U2TX", "U2RX"):
            ln = self.line(name)
            if not len(ln):
                return PinWaveform(name, [], [], 1)
            n = len(ln)
            levels = np.empty((n, 10), dtype=np.int64)
            levels[:, 0] = 0
            levels[:, 1:9] = (ln.bytes[:, None].astype(np.int64) >> np.arange(8)) & 1
            levels[:, 9] = 1
            times = np.rint(ln.start_cycles[:, None] + np.arange(10) * ln.bit_cycles[:, None]).astype(np.int64)
            return PinWaveform(name, times.ravel(), levels.ravel(), 1)
        known = [n[4:] for n in a.names_of("SIGNAL", "sig.")]
        raise TraceQueryError(f"the trace has no pin {name!r} (it has {', '.join(known + ['U1TX', 'U1RX', 'U2TX', 'U2RX'])})")

    # -- the CPU's time ------------------------------------------------------------------------------
    def main_idle(self) -> Intervals:
        iv = idle_intervals(self.arrays, self.runs)
        if iv is None:
            raise TraceQueryError("the trace has no IDLE records: main's time is recorded by the bench's probes")
        return Intervals(iv[0], iv[1])

    def busy_waits(self, routine=None) -> Intervals:
        """Busy-waits (`while (U1STAbits.UTXBF);`) of `routine` ("main", "T1") or all; labels
        say routine and what was waited for ("main.MI2CIF", "T1.UART1.tx_room")."""
        labels, s, e = wait_intervals(self.arrays, routine)
        return Intervals(s, e, labels)

    def cpu_load(self, window_cycles=None, window_s=None):
        """(window start cycles, load 0..1) per window (default 10 ms): 1 - idle share, as the
        summary's `cpu.load`; a trace without IDLE records gives the share of time in ISRs."""
        if window_cycles is None:
            window_cycles = round((window_s if window_s is not None else 0.010) * self.fcy_hz)
        starts, load, _ = load_windows(self.arrays, self.runs, int(window_cycles), end=self.end_cycle)
        return starts, load

    def fifo(self, uart, direction):
        """(cycles, depth) of a UART FIFO ("UART2", "RX") at each change (probes.py)."""
        n = uart if isinstance(uart, int) else int(str(uart)[-1])
        c, v = self.arrays.select("FIFO", f"uart{n}.{direction.lower()}_fifo")
        return c, np.cumsum(v.view(np.int32).astype(np.int64))

    def records(self, kind=None, name=None):
        """Raw access: (cycles, values) of the records of `kind` (and `name`)."""
        if kind is None:
            return self.arrays.cycle, self.arrays.value
        return self.arrays.select(kind, name)

    def __repr__(self):
        return f"<Trace {self.path}: {len(self.arrays)} records, {self.duration_s:.3f} s>"
