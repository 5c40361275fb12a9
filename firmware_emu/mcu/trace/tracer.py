"""The event trace writer: fixed 16-byte records streamed to a file in bounded memory.

File: b"MCUTRC1\\n", u32 Fcy, then records `<Q B x H I` = (cycle, kind, id, value). Names are
defined once by a DEF record (id, value = name length) followed by the UTF-8 name padded to
16 bytes, so a reader needs nothing but the file. Records are written in cycle order: a record
stamped in the future (a UART byte announced before its start bit, PWM edges within the period
ahead, I2C bus edges of an operation just started) waits in a small heap until time reaches it.
A record whose value is only known later (the I2C ACK slot: the slave answers when the byte
ends) is reserved at its cycle and filled in later; until then every record at or after that
cycle waits in the heap too, so the file stays in cycle order.
Tracing off costs one `is not None` test at each hook.

Kinds 10..14 come from the bench's probes (probes.py), never from the MCU's own hooks, so a trace
of the bare MCU (the golden traces) has none of them:
  FRAME  a byte as its sender put it on a wire: cycle = its start bit, value = the byte; name
         `line.U1RX` etc. (the wire a UART pin sees)
  BAUD   that wire's bit time from this frame on: value = round(bit cycles x 65536) (fixed point;
         exact for the BRG's 16 (UxBRG + 1) and for 57600 at 7.3728 MHz); written before the
         first FRAME of a line and whenever it changes
  IDLE   the main loop idled (`yield IDLE`): cycle = when it resumed, value = how long (cycles)
  WAIT   a routine busy-waited on a wait object: cycle = when it ran on, value = how long;
         name `wait.<routine>.<what>` (`wait.main.MI2CIF`, `wait.T1.UART1.tx_room`)
  FIFO   a UART FIFO's depth changed: value = the change as a signed 32-bit number; name
         `uart1.tx_fifo` / `uart1.rx_fifo` (probes.py says how exact each is)
  END    the trace was stopped here (`mark_end`; name `trace.end`). Records after it are what was
         already scheduled then: bytes announced for the line, PWM edges of the period begun.
"""
import heapq
import struct

MAGIC = b"MCUTRC1\n"
RECORD = struct.Struct("<QBxHI")
KINDS = {
    "DEF": 0, "FLAG": 1, "MISSED": 2, "ISR_ENTER": 3, "ISR_EXIT": 4, "IPL": 5, "SIGNAL": 6,
    "BYTE": 7, "EVENT": 8, "RESET": 9,
    "FRAME": 10, "BAUD": 11, "IDLE": 12, "WAIT": 13, "FIFO": 14, "END": 15,
}
BAUD_FRACTION = 1 << 16       # BAUD records: bit cycles in 1/65536 cycle
K = KINDS


class Tracer:
    def __init__(self, path, sched, fcy_hz, flush_bytes=1 << 16):
        self.sched = sched
        self.path = path
        self._f = open(path, "wb")
        self._f.write(MAGIC + struct.pack("<I", fcy_hz))
        self._buf = bytearray()
        self._flush_bytes = flush_bytes
        self._ids = {}
        self._future = []
        self._holds = []          # reserved records not yet filled: [cycle, seq, kind, id]
        self._hold_min = None     # earliest reserved cycle (None: no holds)
        self._seq = 0
        self._last_cycle = 0      # the cycle of the last record written (never goes back)
        self.records = 0
        self.late_records = 0     # records asked for before the last one written (drawn at it)
        self.on_close = []        # fn() called by close() before the last records go out
        self.mark_end = False     # close() writes an END record (after on_close's records)
        # probes.py listens here: fn(...) after the hook of the same name has written its records
        self.after_isr_exit = []      # fn(src)
        self.after_uart_byte = []     # fn(uart, direction, start, byte, end)
        self.after_reset = []         # fn(cause)
        self.closed = False

    # -- low level ---------------------------------------------------------------------------
    def _id(self, name):
        i = self._ids.get(name)
        if i is None:
            i = len(self._ids) + 1
            if i > 0xFFFF:
                raise OverflowError("trace: more than 65535 names")
            self._ids[name] = i
            raw = name.encode()
            self._buf += RECORD.pack(0, K["DEF"], i, len(raw))
            self._buf += raw + b"\0" * (-len(raw) % 16)
        return i

    def emit(self, kind, name, value, cycle=None):
        now = self.sched.now
        if cycle is None:
            cycle = now
        i = self._id(name)
        if cycle > now or (self._hold_min is not None and cycle >= self._hold_min):
            self._seq += 1
            heapq.heappush(self._future, (cycle, self._seq, kind, i, value))
            return
        fut = self._future
        buf = self._buf
        while fut and fut[0][0] <= cycle:
            c, _, k, fi, v = heapq.heappop(fut)
            buf += RECORD.pack(c, k, fi, v)
            self.records += 1
        if cycle < self._last_cycle:
            # a probe's record for an instant already written (never the MCU's own: they are
            # stamped now or later): kept, at the last cycle, so the file stays in cycle order
            self.late_records += 1
            cycle = self._last_cycle
        self._last_cycle = cycle
        buf += RECORD.pack(cycle, kind, i, value & 0xFFFFFFFF)
        self.records += 1
        if len(buf) >= self._flush_bytes:
            self._f.write(buf)
            buf.clear()

    def reserve(self, kind, name, cycle):
        """Reserve the record (kind, name) at `cycle`, ordered as if emitted now; its value comes
        with fill(). Returns the token fill() takes."""
        self._seq += 1
        tok = [cycle, self._seq, kind, self._id(name)]
        self._holds.append(tok)
        self._hold_min = min(h[0] for h in self._holds)
        return tok

    def fill(self, tok, value):
        if self.closed or tok not in self._holds:
            return
        self._holds.remove(tok)
        self._hold_min = min((h[0] for h in self._holds), default=None)
        heapq.heappush(self._future, (tok[0], tok[1], tok[2], tok[3], value & 0xFFFFFFFF))

    def drop_future(self, keep):
        """Withdraw records still waiting in the heap (stamped after now) for which
        `keep(cycle, kind, name_id)` is false; returns how many went."""
        before = len(self._future)
        self._future = [e for e in self._future if keep(e[0], e[2], e[3])]
        heapq.heapify(self._future)
        return before - len(self._future)

    def close(self):
        if self.closed:
            return
        for fn in list(self.on_close):
            fn()
        if self.mark_end:
            self.emit(K["END"], "trace.end", 0)
        for tok in list(self._holds):
            self.fill(tok, 1)        # never answered (trace stopped mid-byte): drawn as released
        buf = self._buf
        while self._future:
            c, _, k, fi, v = heapq.heappop(self._future)
            if c < self._last_cycle:
                self.late_records += 1
                c = self._last_cycle
            self._last_cycle = c
            buf += RECORD.pack(c, k, fi, v & 0xFFFFFFFF)
            self.records += 1
        self._f.write(buf)
        buf.clear()
        self._f.close()
        self.closed = True

    # -- hooks the MCU calls ------------------------------------------------------------------
    def flag(self, src, value):
        self.emit(K["FLAG"], "irq." + src.name, value)

    def missed(self, src):
        self.emit(K["MISSED"], "irq." + src.name, 1)

    def isr_enter(self, src):
        self.emit(K["ISR_ENTER"], "irq." + src.name, 1)

    def isr_exit(self, src):
        self.emit(K["ISR_EXIT"], "irq." + src.name, 0)
        for fn in self.after_isr_exit:
            fn(src)

    def ipl(self, value):
        self.emit(K["IPL"], "cpu.ipl", value)

    def signal(self, name, level, cycle=None):
        self.emit(K["SIGNAL"], "sig." + name, level, cycle)

    def reserve_signal(self, name, cycle):
        return self.reserve(K["SIGNAL"], "sig." + name, cycle)

    def uart_byte(self, uart, direction, start, byte, end, ferr=False):
        base = f"{uart.lower()}.{direction.lower()}"
        if direction == "TX":
            self.emit(K["BYTE"], base, byte, start)
            self.emit(K["SIGNAL"], base + "_busy", 1, start)
            self.emit(K["SIGNAL"], base + "_busy", 0, end)
        else:
            self.emit(K["BYTE"], base, byte | (0x100 if ferr else 0))
        for fn in self.after_uart_byte:
            fn(uart, direction, start, byte, end)

    def periph(self, module, event, value):
        self.emit(K["EVENT"], f"{module}.{event}", value)

    def reset(self, cause):
        self.emit(K["RESET"], "mcu.reset." + cause, 1)
        for fn in self.after_reset:
            fn(cause)
