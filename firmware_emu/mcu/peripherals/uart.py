"""UART1 / UART2 (DS70135 sec 17; dsPIC30F FRM sec 19): 8N1 frames, 4-deep TX and RX FIFOs.

Baud = Fcy / (16 (UxBRG + 1)); a frame is 10 bit times = 160 (UxBRG + 1) cycles.

Transmit, lazily: a UxTXREG write fixes the byte's start cycle at once (now, or when the byte
ahead of it leaves the shift register) and announces the frame on the TX wire; UTXBF and TRMT are
computed from those start cycles on read. The UART is its TX wire's upstream: unless a listener
must hear of each frame as it is written, the frames wait here and go onto the wire in one batch
when a reader of the wire looks (`flush`), or before a retraction or a baud change. No event is spent per byte unless a TX interrupt flag
has to be raised at a byte's hand-over to the shift register (UTXISEL = 0: each hand-over;
UTXISEL = 1: the hand-over that empties the buffer). While U?TXIF is already 1 and the source is
disabled, no further flag events are scheduled (so missed counts of a polled TX flag stay 0).
One hand-over, at most one rise: a pending flag event is the earliest hand-over still to come and
is kept (several bytes written in one cycle each get theirs), and a hand-over that has happened is
never scheduled again (a flag cleared in the cycle of a hand-over stays cleared).

Receive: each frame on the RX wire becomes one event at the receiver's stop-bit sample: frames
arrive in batches (a device announces a whole message), and only the earliest pending frame has
its scheduler entry; the others wait with the insertion numbers taken when they arrived
(`Scheduler.reserve`), so each runs where it would have if all had been scheduled at once. The
receiver samples the line itself, at its own bit time, three times per bit at 16x-clock ticks
`RX_SAMPLE_TICKS` (majority vote), starting at the frame's start edge; so a sender whose baud
differs from the receiver's by more than about 5 % garbles bits and/or reads a 0 stop bit
(FERR): the stop bit's middle sample at 9.5 receiver bit times must fall inside the sender's
stop bit [9, 10) sender bit times, i.e. 0.947 < T_rx / T_tx < 1.053. URXISEL 0x: flag per word;
10: when the FIFO reaches 3 words; 11: when it reaches 4. A word completing while 4 are queued
sets OERR; reception stops until firmware clears OERR, which empties the FIFO (FRM sec 19).
"""
from collections import deque

from ..scheduler import PRIO_PERIPHERAL
from ..waits import Notified, Wait, notify_all
from ..wire import FRAME_BITS

FIFO_DEPTH = 4
RX_SAMPLE_TICKS = (7, 8, 9)  # 16x-clock ticks within a bit where the receiver samples (majority)

STA_URXDA, STA_OERR, STA_FERR, STA_PERR, STA_RIDLE = 1 << 0, 1 << 1, 1 << 2, 1 << 3, 1 << 4
STA_TRMT, STA_UTXBF, STA_UTXEN, STA_UTXISEL = 1 << 8, 1 << 9, 1 << 10, 1 << 15
_STA_CONTROL = STA_UTXISEL | (1 << 11) | STA_UTXEN | (3 << 6) | (1 << 5)   # bits firmware writes


class _TxRoom(Wait):
    """`while (UxSTAbits.UTXBF);` as one event: wake when the oldest queued byte enters the shift register."""
    __slots__ = ("uart", "sched", "queue")

    def __init__(self, uart):
        self.uart = uart
        self.sched = uart.sched
        self.queue = uart._tx_queue

    def _arm(self, cpu, ctx):
        q = self.queue
        now = self.sched.now
        while q and q[0] <= now:
            q.popleft()
        if len(q) < FIFO_DEPTH:
            return True
        return cpu.wake_at(ctx, q[0])


class _TxIdle(Wait):
    """`while (!UxSTAbits.TRMT);`: wake when the last stop bit has gone."""
    __slots__ = ("uart",)

    def __init__(self, uart):
        self.uart = uart

    def _arm(self, cpu, ctx):
        u = self.uart
        if u.sched.now >= u._tx_end:
            return True
        return cpu.wake_at(ctx, u._tx_end)


class UART:
    def __init__(self, n, sched, ic, sfr, fcy_hz):
        self.n = n
        self.name = f"UART{n}"
        self.sched = sched
        self.ic = ic
        self.sfr = sfr
        self.fcy_hz = fcy_hz
        self.trace = None
        self.rx_src = ic[f"U{n}RX"]
        self.tx_src = ic[f"U{n}TX"]
        self.tx_src.owner_hook = self._tx_flag_hook
        self.tx_wire = None
        self._tx_eager = False       # put each frame on the TX wire as it is written
        self._tx_out_starts = []     # frames written, not yet on the TX wire (lazy)
        self._tx_out_bytes = bytearray()
        self.rx_wire = None
        self._r = {k: f"U{n}{k}" for k in ("MODE", "STA", "TXREG", "RXREG", "BRG")}
        self._sta = self._r["STA"]
        self._brg = self._r["BRG"]
        self._values = sfr.values
        sfr.own(self._r["MODE"], write=self._write_mode)
        sfr.own(self._r["STA"], read=self._read_sta, write=self._write_sta,
                field_readers={"UTXBF": self._read_utxbf, "URXDA": self._read_urxda,
                               "OERR": self._read_oerr})
        sfr.own(self._r["TXREG"], read=lambda: 0, write=self._write_txreg)
        sfr.own(self._r["RXREG"], read=self._read_rxreg)
        self._tx_queue = deque()
        self.tx_not_full = _TxRoom(self)
        self.tx_idle = _TxIdle(self)
        self._rx_waiters = []
        self.rx_available = Notified(lambda: bool(self._rx_fifo), self._rx_waiters)
        self._rx_done_cb = self._rx_done
        self._tx_flag_cb = self._tx_flag_event
        self.tx_overflows = 0   # writes to a full TX buffer (lost bytes)
        self.rx_overruns = 0    # words lost to OERR
        self.rx_framing_errors = 0
        self._rx_fifo = deque()
        self._rx_pending = deque()   # (sampling start, frame, stop-bit sample cycle, insertion number)
        self._rx_entry = None        # the scheduler entry of the first pending frame
        # frames on the RX wire that a pending or future stop-bit sample may still read, in start
        # order, as (start, byte, baud, end): pruned by time, not by count, since a sender may
        # announce a whole message ahead (devices/serial_tx.py)
        self._recent = deque()
        self._tx_flag_event_h = None   # the pending TX-flag entry (None once it has run) ...
        self._tx_flag_at = None        # ... and its cycle
        self._tx_end = sched.now
        self.reset()

    # -- wiring -----------------------------------------------------------------------------
    def connect(self, tx=None, rx=None):
        """Attach wires: `tx` carries this UART's output, `rx` its input."""
        if tx is not None:
            if self.tx_wire is not None:
                self.flush(None)
            self.tx_wire = tx
            self._tx_eager = False
            tx.set_upstream(self)
        if rx is not None:
            self.rx_wire = rx
            rx.connect_batch(self._on_frames, self._on_frame, self._on_retract)

    def flush(self, cycle=None):
        """Put the frames written so far onto the TX wire (the wire's upstream protocol)."""
        if self._tx_out_bytes:
            starts, data = self._tx_out_starts, bytes(self._tx_out_bytes)
            self._tx_out_starts = []
            self._tx_out_bytes = bytearray()
            self.tx_wire.put_many(starts, data, self._tx_baud)

    def far_end_listens(self):
        """The TX wire has a listener: every frame goes onto it as it is written."""
        self.flush(None)
        self._tx_eager = True

    def reset(self):
        # _tx_end is kept: a byte already in the shift register finishes on the line (as for
        # UTXEN = 0), so the next frame cannot overlap it on the wire
        self._tx_queue.clear()
        self._tx_last_start = -1
        if self._tx_flag_event_h is not None:
            self.sched.cancel(self._tx_flag_event_h)
        self._tx_flag_event_h = None
        self._rx_fifo.clear()
        if self._rx_entry is not None:
            self.sched.cancel(self._rx_entry)
            self._rx_entry = None
        self._rx_pending.clear()
        self._rx_busy_until = 0
        self._oerr = False
        self._last_rx = 0
        self._rx_waiters.clear()
        self.enabled = False
        self.tx_enabled = False
        self._brg_changed()

    # -- configuration ---------------------------------------------------------------------------
    @property
    def bit_cycles(self):
        return 16 * (self.sfr.values[self._r["BRG"]] + 1)

    @property
    def baud(self):
        return self.fcy_hz / self.bit_cycles

    def _brg_changed(self):
        # per-byte constants of UxBRG's current value; the hot paths compare the register with
        # _brg_value and call this when it differs (frames written at the old rate go out first)
        if self._tx_out_bytes:
            self.flush(None)
        self._brg_value = self._values[self._brg]
        bit = self.bit_cycles
        self._bit = bit
        self._tx_baud = self.fcy_hz / bit
        self._rx_done_offset = 9 * bit + RX_SAMPLE_TICKS[-1] * (bit // 16)   # stop-bit sample

    def _write_mode(self, v):
        name = self._r["MODE"]
        if v & 0x8000:
            if v & 0b111:
                raise ValueError(f"{name}: PDSEL={(v >> 1) & 3}, STSEL={v & 1}: only 8N1 (PDSEL=00, STSEL=0) is modelled")
            if v & (1 << 6):
                raise ValueError(f"{name}.LPBACK = 1 (loopback) is not modelled")
            if v & (1 << 5):
                raise ValueError(f"{name}.ABAUD = 1 (auto-baud) is not modelled")
        was = self.enabled
        self.sfr.poke(name, v & self.sfr.specs[name].write_mask)
        self.enabled = bool(v & 0x8000)
        if was and not self.enabled:
            self._abort_tx()
            self._rx_fifo.clear()
            self._oerr = False

    def _write_sta(self, v):
        name = self._r["STA"]
        cur = self.sfr.values[name]
        keep = _STA_CONTROL
        new = (cur & ~keep) | (v & keep)
        self.sfr.poke(name, new)
        if self._oerr and not (v & STA_OERR):
            # FRM sec 19: clearing OERR resets the receive buffer (prior words are lost)
            self._oerr = False
            self._rx_fifo.clear()
        utxen = bool(new & STA_UTXEN)
        if (new ^ cur) & STA_UTXISEL and self.tx_enabled:
            # the other interrupt mode raises the flag at other hand-overs: schedule afresh
            if self._tx_flag_event_h is not None:
                self.sched.cancel(self._tx_flag_event_h)
                self._tx_flag_event_h = None
            self._schedule_tx_flag()
        if utxen and not self.tx_enabled:
            self.tx_enabled = True
            # the buffer is empty when the transmitter is enabled: the TX interrupt condition holds
            self.ic.raise_flag(self.tx_src)
        elif not utxen and self.tx_enabled:
            self.tx_enabled = False
            self._abort_tx()

    def _abort_tx(self):
        # Bytes not yet started are discarded; the byte in the shift register is allowed to finish.
        now = self.sched.now
        q = self._tx_queue
        while q and q[0] <= now:
            q.popleft()
        if q:
            first = q[0]
            q.clear()
            self._tx_end = first
            if self.tx_wire is not None:
                self.flush(None)             # announced: the wire's readers may have heard of them
                self.tx_wire.retract(first)
        if self._tx_flag_event_h is not None:
            self.sched.cancel(self._tx_flag_event_h)
            self._tx_flag_event_h = None

    # -- status ------------------------------------------------------------------------------
    def _read_sta(self):
        v = self.sfr.values[self._sta] & _STA_CONTROL
        now = self.sched.now
        q = self._tx_queue
        while q and q[0] <= now:
            q.popleft()
        if len(q) >= FIFO_DEPTH:
            v |= STA_UTXBF
        if now >= self._tx_end:
            v |= STA_TRMT
        fifo = self._rx_fifo
        if fifo:
            v |= STA_URXDA
            if fifo[0][1]:
                v |= STA_FERR
        if self._oerr:
            v |= STA_OERR
        pend = self._rx_pending
        if not pend or pend[0][0] > now:      # pending frames are in start order
            v |= STA_RIDLE
        return v

    # UxSTA's bits a firmware polls byte by byte, each as _read_sta computes it
    def _read_utxbf(self):
        now = self.sched.now
        q = self._tx_queue
        while q and q[0] <= now:
            q.popleft()
        return 1 if len(q) >= FIFO_DEPTH else 0

    def _read_urxda(self):
        return 1 if self._rx_fifo else 0

    def _read_oerr(self):
        return 1 if self._oerr else 0

    # -- transmit ---------------------------------------------------------------------------
    def _write_txreg(self, v):
        if not (self.enabled and self.tx_enabled):
            return  # writes are ignored while the transmitter is off
        now = self.sched.now
        q = self._tx_queue
        while q and q[0] <= now:
            q.popleft()
        if len(q) >= FIFO_DEPTH:
            self.tx_overflows += 1
            if self.trace is not None:
                self.trace.periph(self.name, "TXOVF", v & 0xFF)
            return
        if self._values[self._brg] != self._brg_value:
            self._brg_changed()
        end = self._tx_end
        start = end if end > now else now
        self._tx_end = end = start + FRAME_BITS * self._bit
        self._tx_last_start = start
        if start > now:
            q.append(start)
        byte = v & 0xFF
        if self._tx_eager:
            self.tx_wire.put(start, byte, self._tx_baud)
        elif self.tx_wire is not None:
            self._tx_out_starts.append(start)
            self._tx_out_bytes.append(byte)
        if self.trace is not None:
            self.trace.uart_byte(self.name, "TX", start, byte, end)
        src = self.tx_src
        if src.flag and not src.enabled:           # _schedule_tx_flag's own first test
            return
        if self._values[self._sta] & STA_UTXISEL:
            # _schedule_tx_flag, inline for UTXISEL = 1 (a drained ring writes ~2000 bytes per
            # virtual second): the flag rises when this byte, the last, enters the shift register
            h = self._tx_flag_event_h
            if h is not None:                      # pending (cleared when it runs)
                if self._tx_flag_at == start:
                    return
                self.sched.cancel(h)
            self._tx_flag_at = start
            self._tx_flag_event_h = self.sched.push(start, self._tx_flag_cb)
        else:
            # UTXISEL = 0: every hand-over raises the flag. A pending event is for an earlier
            # byte's hand-over (starts only grow) and schedules the next one when it runs
            if self._tx_flag_event_h is None:
                self._tx_flag_at = start
                self._tx_flag_event_h = self.sched.push(start, self._tx_flag_cb)

    def _next_tx_flag_cycle(self):
        """Cycle of the next hand-over to the shift register that is still to raise UxTXIF, or
        None. Hand-overs at or before now without a pending event have happened: each raised the
        flag (its event ran) or found it already 1 with the source disabled (no event was spent).
        """
        now = self.sched.now
        if self.sfr.values[self._sta] & STA_UTXISEL:
            last = self._tx_last_start
            return last if last > now else None    # the hand-over that empties the buffer
        for start in self._tx_queue:
            if start > now:
                return start
        return None

    def _schedule_tx_flag(self):
        """Firmware cleared U?TXIF or changed U?TXIE: make sure the next hand-over that should
        raise the flag has its event. An event already pending is kept (it is the earliest: replacing
        it lost a UTXISEL = 0 hand-over); none is scheduled for a hand-over that has happened
        (rescheduling one of this cycle raised the flag twice for one byte)."""
        src = self.tx_src
        if src.flag and not src.enabled:
            return
        if self._tx_flag_event_h is not None:     # pending (cleared when it runs)
            return
        t = self._next_tx_flag_cycle()
        if t is not None:
            self._tx_flag_at = t
            self._tx_flag_event_h = self.sched.push(t, self._tx_flag_cb)

    def _tx_flag_event(self):
        self._tx_flag_event_h = None
        self.ic.raise_flag(self.tx_src)
        now = self.sched.now
        q = self._tx_queue
        while q and q[0] <= now:
            q.popleft()
        if q and not (self.sfr.values[self._sta] & STA_UTXISEL):
            if not self.tx_src.flag or self.tx_src.enabled:
                self._tx_flag_at = q[0]
                self._tx_flag_event_h = self.sched.push(q[0], self._tx_flag_cb)

    def _tx_flag_hook(self):
        # firmware cleared U?TXIF or changed U?TXIE: hand-overs to come may need an event again
        if self.tx_enabled:
            self._schedule_tx_flag()

    # -- receive ----------------------------------------------------------------------------
    def _on_frame(self, start, byte, baud):
        self._on_frames((start,), (byte,), baud)

    def _on_frames(self, starts, data, baud):
        if not self.enabled:
            return
        if self._values[self._brg] != self._brg_value:
            self._brg_changed()
        seq = self.sched.reserve(len(data))
        length = FRAME_BITS * self.fcy_hz / baud
        pend = self._rx_pending
        recent = self._recent
        offset = self._rx_done_offset
        busy = self._rx_busy_until
        for start, byte in zip(starts, data):
            frame = (start, byte, baud, start + length)   # a Frame's fields + end
            if start < busy:
                start = busy     # still sampling the previous frame: the line is seen low later
            if recent:
                # samples still to take begin at the first pending frame's sampling start (or at
                # this one's): a frame that ends by then can no longer be read
                first = pend[0][0] if pend else start
                while recent and recent[0][3] <= first:
                    recent.popleft()
            recent.append(frame)
            busy = done = start + offset
            pend.append((start, frame, done, seq))
            seq += 1
        self._rx_busy_until = busy
        if self._rx_entry is None:
            first = pend[0]
            self._rx_entry = self.sched.push_reserved(first[2], first[3], self._rx_done_cb)

    def _on_retract(self, from_cycle):
        pend = self._rx_pending
        keep = deque(item for item in pend if item[1][0] < from_cycle)   # the frame's start cycle
        if len(keep) != len(pend):
            if self._rx_entry is not None and (not keep or keep[0] is not pend[0]):
                self.sched.cancel(self._rx_entry)
                self._rx_entry = None
            self._rx_pending = keep
            if keep and self._rx_entry is None:
                self._rx_entry = self.sched.push_reserved(keep[0][2], keep[0][3], self._rx_done_cb)
        recent = self._recent                     # withdrawn frames are not on the line
        while recent and recent[-1][0] >= from_cycle:
            recent.pop()
        # the receiver is busy only with the frames that stay: until the last one's stop-bit
        # sample, or (none pending) no longer than now; a withdrawn frame's horizon would delay
        # the replacement's sampling
        if keep:
            self._rx_busy_until = keep[-1][2]
        elif self._rx_busy_until > self.sched.now:
            self._rx_busy_until = self.sched.now

    def _line(self, t):
        """Line level at cycle t from the recent frames (idle high)."""
        for start, byte, baud, _ in self._recent:
            tb = self.fcy_hz / baud
            k = int((t - start) // tb)
            if 0 <= k < FRAME_BITS:
                if k == 0:
                    return 0
                if k == 9:
                    return 1
                return (byte >> (k - 1)) & 1
        return 1

    def _decode(self, start, frame):
        bit = self.bit_cycles
        if frame[0] == start and abs(self.fcy_hz / frame[2] - bit) < 1e-9:
            return frame[1], False
        tick = bit // 16
        bits = []
        for k in range(FRAME_BITS):
            ones = 0
            for j in RX_SAMPLE_TICKS:
                ones += self._line(start + k * bit + j * tick)
            bits.append(1 if ones >= 2 else 0)
        byte = 0
        for i in range(8):
            byte |= bits[1 + i] << i
        return byte, bits[9] == 0

    def _rx_done(self):
        pend = self._rx_pending
        start, frame, _, _ = pend.popleft()
        if pend:
            nxt = pend[0]
            self._rx_entry = self.sched.push_reserved(nxt[2], nxt[3], self._rx_done_cb)
        else:
            self._rx_entry = None
        if not self.enabled or self._oerr:
            return  # reception is stopped while OERR is set
        if self._values[self._brg] != self._brg_value:
            self._brg_changed()
        baud = frame[2]
        if frame[0] == start and (baud == self._tx_baud or abs(self.fcy_hz / baud - self._bit) < 1e-9):
            byte, ferr = frame[1], False            # _decode's fast path: sent at this baud, on time
        else:
            byte, ferr = self._decode(start, frame)
        fifo = self._rx_fifo
        if len(fifo) >= FIFO_DEPTH:
            self._oerr = True
            self.rx_overruns += 1
            if self.trace is not None:
                self.trace.periph(self.name, "OERR", byte)
            return
        fifo.append((byte, ferr))
        if ferr:
            self.rx_framing_errors += 1
        if self.trace is not None:
            self.trace.uart_byte(self.name, "RX", start, byte, self.sched.now, ferr)
        mode = (self.sfr.values[self._sta] >> 6) & 3
        n = len(fifo)
        if mode < 2 or (mode == 2 and n == 3) or (mode == 3 and n == 4):
            self.ic.raise_flag(self.rx_src)
        if self._rx_waiters:
            notify_all(self._rx_waiters)

    def _read_rxreg(self):
        fifo = self._rx_fifo
        if fifo:
            self._last_rx = fifo.popleft()[0]
        return self._last_rx

    # -- convenience for firmware ---------------------------------------------------------------
    def read_byte(self):
        """UxRXREG read (pops the FIFO)."""
        fifo = self._rx_fifo                        # _read_rxreg, inline
        if fifo:
            self._last_rx = fifo.popleft()[0]
        return self._last_rx

    write_byte = _write_txreg     # UxTXREG write (one call: firmware sends bytes by the thousand)
