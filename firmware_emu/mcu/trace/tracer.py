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
"""
import heapq
import struct

MAGIC = b"MCUTRC1\n"
RECORD = struct.Struct("<QBxHI")
KINDS = {
    "DEF": 0, "FLAG": 1, "MISSED": 2, "ISR_ENTER": 3, "ISR_EXIT": 4, "IPL": 5, "SIGNAL": 6,
    "BYTE": 7, "EVENT": 8, "RESET": 9,
}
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
        self.records = 0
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

    def close(self):
        if self.closed:
            return
        for tok in list(self._holds):
            self.fill(tok, 1)        # never answered (trace stopped mid-byte): drawn as released
        buf = self._buf
        while self._future:
            c, _, k, fi, v = heapq.heappop(self._future)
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

    def periph(self, module, event, value):
        self.emit(K["EVENT"], f"{module}.{event}", value)

    def reset(self, cause):
        self.emit(K["RESET"], "mcu.reset." + cause, 1)
