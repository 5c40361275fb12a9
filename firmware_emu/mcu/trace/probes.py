"""Probes the bench attaches to a trace: what the MCU's own hooks cannot record.

    tr = mcu.trace_to(path, pwm_edges=True)
    attach_probes(mcu, tr)          # before power-on: the routines are wrapped at (re)start

They add the record kinds 10..15 (tracer.py) and nothing else; the MCU's behaviour is untouched
(a wire listener only reads frames; a wrapped routine yields the values its routine yields, at
the same cycles). Without them a trace is what it always was (the golden traces do not use them).

- The UART pins. Each UART's TX and RX wire (firmware_emu.mcu.wire) is listened to with
  `Wire.connect_raw`: every frame as its SENDER put it on the line (start cycle, byte, baud), so
  the RX pins show the far end's bit timing, not what the UART made of it (a baud mismatch is
  visible). Frames the sender withdraws (`Wire.retract`) are withdrawn from the trace too. Pin
  names: U1TX, U1RX, U2TX, U2RX (the records' names are `line.<pin>`).
- The routines' time. The main loop and every ISR are wrapped (`mcu.load`, `mcu.attach_isr`, the
  MCU's public API) so that each `yield IDLE` of main and each wait object a routine yields (a
  busy-wait: `while (U1STAbits.UTXBF);`) becomes one IDLE / WAIT record with its length. The
  wrappers read the cycle when the routine hands the value over and when the CPU next runs it.
- The UART FIFO depths (FIFO records, signed changes). TX: exact; a byte written while the shift
  register is busy enters the 4-word buffer at the write (the tracer's `uart_byte` call) and
  leaves it at its start bit (a future-stamped record). RX: a word enters at its stop-bit sample
  (exact: the `uart_byte` RX call); the firmware's UxRXREG reads are not hooked (the UART's hot
  path is left alone), so the depth is read back from the UART after every ISR exit and after
  every received word: a fall is drawn at the end of the ISR that read the word, not at the read
  (within that ISR's service time; a read from main is drawn at the next ISR exit). A reset
  empties both.
"""
from types import GeneratorType

from ..waits import IDLE, RESET
from .tracer import BAUD_FRACTION, K

__all__ = ["attach_probes", "LINE_PREFIX", "WAIT_PREFIX"]

LINE_PREFIX = "line."
WAIT_PREFIX = "wait."


def attach_probes(mcu, tracer):
    """Attach every probe of this module to `tracer` (from `mcu.trace_to`). Call it before
    `mcu.power_on()`: the routines run wrapped from their next start."""
    if getattr(tracer, "probes_attached", False):
        raise ValueError("attach_probes: this trace has its probes already")
    tracer.probes_attached = True
    tracer.mark_end = True             # the END record: where the run stopped
    for uart in (mcu.uart1, mcu.uart2):
        n = uart.n
        if uart.tx_wire is not None:
            _LineProbe(tracer, f"U{n}TX", uart.tx_wire)
        if uart.rx_wire is not None:
            _LineProbe(tracer, f"U{n}RX", uart.rx_wire)
    _FifoProbe(tracer, (mcu.uart1, mcu.uart2))
    _wrap_routines(mcu, tracer)


# -- the UART pins ----------------------------------------------------------------------------
class _LineProbe:
    def __init__(self, tracer, pin, wire):
        self.tr = tracer
        self.name = LINE_PREFIX + pin
        self.fcy_hz = wire.fcy_hz
        self._baud = None
        self._bit_fixed = None
        wire.connect_raw(self._on_frame, self._on_retract)

    def _on_frame(self, start, byte, baud):
        tr = self.tr
        if tr.closed:
            return
        if baud != self._baud:
            bit = round(self.fcy_hz / baud * BAUD_FRACTION)
            if bit != self._bit_fixed:
                tr.emit(K["BAUD"], self.name, min(bit, 0xFFFFFFFF), start)
                self._bit_fixed = bit
            self._baud = baud
        tr.emit(K["FRAME"], self.name, byte, start)

    def _on_retract(self, from_cycle):
        tr = self.tr
        if tr.closed:
            return
        ident = tr._id(self.name)
        frame, baud = K["FRAME"], K["BAUD"]
        gone = tr.drop_future(lambda c, k, i: not (i == ident and c >= from_cycle and k in (frame, baud)))
        if gone:
            self._baud = self._bit_fixed = None     # the next frame says its baud again


# -- the UART FIFOs ---------------------------------------------------------------------------
class _FifoProbe:
    def __init__(self, tracer, uarts):
        self.tr = tracer
        self.uarts = {u.name: u for u in uarts}
        self.rx_depth = {u.name: 0 for u in uarts}
        self.tx_depth = {u.name: 0 for u in uarts}
        self.tx_pending = {u.name: [] for u in uarts}   # start cycles of buffered bytes, in order
        self.rx_names = {u.name: f"{u.name.lower()}.rx_fifo" for u in uarts}
        self.tx_names = {u.name: f"{u.name.lower()}.tx_fifo" for u in uarts}
        tracer.after_uart_byte.append(self._on_byte)
        tracer.after_isr_exit.append(self._on_exit)
        tracer.after_reset.append(self._on_reset)
        for u in uarts:
            if u.tx_wire is not None:
                u.tx_wire.connect_raw(_ignore, lambda c, name=u.name: self._on_tx_retract(name, c))

    def _delta(self, name, d, cycle=None):
        if d:
            self.tr.emit(K["FIFO"], name, d & 0xFFFFFFFF, cycle)

    def _on_byte(self, uart, direction, start, byte, end):
        if direction == "TX":
            now = self.tr.sched.now
            pending = self.tx_pending[uart]
            while pending and pending[0] <= now:
                pending.pop(0)
            if start > now:      # into the buffer now, out to the shift register at its start bit
                pending.append(start)
                self._delta(self.tx_names[uart], 1)
                self._delta(self.tx_names[uart], -1, start)
        else:
            self._sample(uart)

    def _sample(self, name):
        fifo = getattr(self.uarts[name], "_rx_fifo", None)
        if fifo is None:
            return
        n = len(fifo)
        d = n - self.rx_depth[name]
        if d:
            self.rx_depth[name] = n
            self._delta(self.rx_names[name], d)

    def _on_exit(self, src):
        for name in self.uarts:
            self._sample(name)

    def _on_tx_retract(self, name, from_cycle):
        tr = self.tr
        if tr.closed:
            return
        pending = self.tx_pending[name]
        gone = [c for c in pending if c >= from_cycle]
        if not gone:
            return
        self.tx_pending[name] = [c for c in pending if c < from_cycle]
        ident = tr._id(self.tx_names[name])
        fifo = K["FIFO"]
        tr.drop_future(lambda c, k, i: not (i == ident and k == fifo and c >= from_cycle))
        self._delta(self.tx_names[name], -len(gone))

    def _on_reset(self, cause):
        for name in self.uarts:
            d = self.rx_depth[name]
            if d:
                self.rx_depth[name] = 0
                self._delta(self.rx_names[name], -d)


def _ignore(start, byte, baud):
    pass


# -- the routines -----------------------------------------------------------------------------
def _wait_label(v):
    """A wait object's name in the trace: what it waits for, in the datasheet's words."""
    src = getattr(v, "source", None)
    if src is not None:
        return f"{src.name}IF"                      # FlagWait: while (!IFSxbits.SRCIF);
    uart = getattr(v, "uart", None)
    kind = type(v).__name__.strip("_")
    if uart is not None:
        return f"{uart.name}.{_snake(kind)}"        # _TxRoom -> UART1.tx_room
    return _snake(kind)


def _snake(name):
    out = []
    for i, ch in enumerate(name):
        if ch.isupper() and i:
            out.append("_")
        out.append(ch.lower())
    return "".join(out)


def _wrap_routines(mcu, tracer):
    main = mcu._main
    if main is not None:
        mcu.load(_traced_routine(main, tracer, "main", idle=True))
    for src in mcu.irq.sources.values():
        if src.isr is not None:
            mcu.attach_isr(src.name, _traced_routine(src.isr, tracer, src.name, idle=False))


def _traced_routine(fn, tracer, routine, idle):
    """A routine like `fn` whose IDLE yields and waits are recorded. `fn()` is called eagerly, so
    a routine that is not a generator is refused by the CPU exactly as before."""
    def start():
        inner = fn()
        if inner.__class__ is not GeneratorType and not hasattr(inner, "send"):
            return inner
        return _run(inner, tracer, routine, idle)
    start.__wrapped__ = fn
    return start


def _run(inner, tracer, routine, idle):
    sched = tracer.sched
    step = inner.__next__ if hasattr(inner, "__next__") else (lambda: inner.send(None))
    wait_kind, idle_kind = K["WAIT"], K["IDLE"]
    prefix = f"{WAIT_PREFIX}{routine}."
    open_interval = None        # (kind, name, start) while the routine is away
    labels = {}

    def close_interval():
        kind, name, t0 = open_interval
        now = sched.now
        if now > t0 and not tracer.closed:
            tracer.emit(kind, name, min(now - t0, 0xFFFFFFFF))

    def at_close():
        if open_interval is not None:
            close_interval()
    tracer.on_close.append(at_close)
    try:
        while True:
            try:
                v = step()
            except StopIteration:
                return
            if v.__class__ is int or v is RESET:
                yield v
                continue
            if v is IDLE:
                if not idle:
                    yield v                          # the CPU refuses it, as before
                    continue
                open_interval = (idle_kind, "main.idle", sched.now)
            elif getattr(v, "_arm", None) is not None:
                key = type(v), id(getattr(v, "source", None) or getattr(v, "uart", None))
                label = labels.get(key)
                if label is None:
                    label = labels[key] = prefix + _wait_label(v)
                open_interval = (wait_kind, label, sched.now)
            else:
                yield v                              # refused by the CPU, as before
                continue
            try:
                yield v
            finally:
                close_interval()
                open_interval = None
    finally:
        if at_close in tracer.on_close:
            tracer.on_close.remove(at_close)
        inner.close()
