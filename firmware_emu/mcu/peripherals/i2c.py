"""I2C master (DS70135 sec 16; dsPIC30F FRM sec 21).

SCL period = (I2CBRG + 1) Tcy + `scl_extra_s`, the data sheet's rate equation
I2CBRG = (Fcy/Fscl - Fcy/1 111 111) - 1 read backwards (the 1/1 111 111 s = 0.9 us term is the
fixed delay it contains; a named parameter). I2CBRG = 0 or 1 is illegal. With H = half an SCL
period, each master event lasts (BRG reloads in the FRM's timing diagrams):
  SEN start 2 H (SDA falls at H, SCL at 2 H); RSEN repeated start 3 H; PEN stop 3 H;
  I2CTRN write 9 clocks = 18 H (8 bits + the slave's ACK, sampled into ACKSTAT);
  RCEN receive 8 clocks = 16 H; ACKEN 1 clock = 2 H (SDA = ACKDT).
Each event clears its control bit and sets MI2CIF when it ends. A slave may hold SCL low
(clock stretching) before a byte: `i2c_stretch_cycles` adds to that byte's time.

Slaves attach by 7-bit address and see the bus as calls at the cycle the bus reaches them:
  i2c_address(read, cycle) -> ack     (the address byte after a START / repeated START, at its end)
  i2c_write(byte, cycle) -> ack        (a data byte written by the master, at its end)
  i2c_read(cycle) -> byte              (a byte the master clocks in, at its start)
  i2c_master_ack(ack, cycle)           (the master's ACK/NACK after a read)
  i2c_stop(cycle)
  i2c_stretch_cycles(cycle) -> int     (optional; extra SCL-low time before the next byte)
An address nobody answers is NACKed (ACKSTAT = 1).

A line held low by a slave (`hold_low("SDA" | "SCL", held)`, the compass's fault target):
- SCL low: the master's baud generator waits for SCL to go high before it counts (clock
  synchronisation, FRM sec 21), so an event started while SCL is held never ends: no MI2CIF,
  its control bit stays set; when SCL is released the event runs its whole length from then.
  Only I2CCON.I2CEN = 0 (a module reset) frees the master meanwhile.
- SDA low: the master cannot drive a 1 (START, a data byte's 1 bits, STOP, a NACK): every event
  but a receive ends after one half SCL period in a bus collision (FRM sec 21, "bus collision"):
  I2CSTAT.BCL set, the event's control bit or TBF cleared, ACKSTAT = 1 (no acknowledge came),
  the module idle, MI2CIF set. Software clears BCL.
`event_end_cycle()` is the cycle the event in progress ends at (None: none, or never), which a
bounded busy-wait on MI2CIF needs (firmware/compass.py).
"""
from ..waits import Notified, notify_all

CON_SEN, CON_RSEN, CON_PEN, CON_RCEN, CON_ACKEN, CON_ACKDT, CON_I2CEN = 1, 2, 4, 8, 16, 32, 1 << 15
ST_TBF, ST_RBF, ST_RW, ST_S, ST_P, ST_I2COV, ST_IWCOL, ST_BCL, ST_TRSTAT, ST_ACKSTAT = (
    1, 2, 4, 8, 16, 64, 128, 1 << 10, 1 << 14, 1 << 15)


class I2CSlave:
    """Base class with the protocol's defaults (ack everything, read 0xFF, no stretching)."""

    def i2c_address(self, read, cycle):
        return True

    def i2c_write(self, byte, cycle):
        return True

    def i2c_read(self, cycle):
        return 0xFF

    def i2c_master_ack(self, ack, cycle):
        pass

    def i2c_stop(self, cycle):
        pass

    def i2c_stretch_cycles(self, cycle):
        return 0


class I2C:
    def __init__(self, sched, ic, sfr, fcy_hz, scl_extra_s=1 / 1_111_111):
        self.sched = sched
        self.ic = ic
        self.sfr = sfr
        self.fcy_hz = fcy_hz
        self.scl_extra_s = scl_extra_s
        self.src = ic["MI2C"]
        self.trace = None
        self.slaves = {}
        self._waiters = []
        self.idle = Notified(self._is_idle, self._waiters)
        self._handle = None
        self._ack_slot = None
        self.transactions = 0
        self.held_low = set()        # bus lines a slave holds low ("SDA", "SCL")
        self._stalled = None         # (halves, stretch) of an event waiting for SCL
        self.bus_collisions = 0
        sfr.own("I2CCON", write=self._write_con)
        sfr.own("I2CTRN", write=self._write_trn)
        sfr.own("I2CRCV", read=self._read_rcv)
        sfr.own("I2CSTAT", write=self._write_stat)
        self.reset()

    def attach(self, address7, slave):
        if not 0 <= address7 <= 0x7F:
            raise ValueError(f"I2C.attach: address must be a 7-bit value, got {address7!r}")
        if address7 in self.slaves:
            raise ValueError(f"I2C.attach: address 0x{address7:02X} already has a slave")
        self.slaves[address7] = slave

    def hold_low(self, line, held):
        """A slave holds `line` ("SDA" or "SCL") low (held) or lets it go."""
        if line not in ("SDA", "SCL"):
            raise ValueError(f"I2C.hold_low: line must be SDA or SCL, got {line!r}")
        if held:
            self.held_low.add(line)
            return
        self.held_low.discard(line)
        if line == "SCL" and self._stalled is not None and self._op is not None:
            halves, stretch = self._stalled
            self._stalled = None
            self._begin(self._op, halves, stretch)

    def event_end_cycle(self):
        """The cycle the master event in progress ends at; None if none is, or it never ends."""
        return self._handle.cycle if self._handle is not None else None

    def reset(self):
        if self._handle is not None:
            self._handle.cancel()
        self._handle = None
        self._stalled = None
        self._fill_ack_slot(1)       # a byte cut short: nobody pulled SDA low
        self._op = None
        self._expect_address = False
        self._target = None
        self._reading = False
        self._waiters.clear()

    # -- timing ------------------------------------------------------------------------------
    def half_period_cycles(self):
        brg = self.sfr.values["I2CBRG"] & 0x1FF
        if brg < 2:
            raise ValueError(f"I2CBRG = {brg} is illegal (DS70135 sec 16: values 0 and 1 are not allowed)")
        return ((brg + 1) + self.fcy_hz * self.scl_extra_s) / 2

    def scl_hz(self):
        return self.fcy_hz / (2 * self.half_period_cycles())

    def _is_idle(self):
        return self._op is None

    def _begin(self, op, halves, stretch=0):
        h = self.half_period_cycles()
        now = self.sched.now
        self._op = op
        if self.held_low:
            if "SCL" in self.held_low:
                self._handle = None
                self._stalled = (halves, stretch)
                return None
            if op != "RCEN":
                self._handle = self.sched.at(now + max(1, round(h)), self._collide)
                return None
        dur = stretch + round(halves * h)
        self._handle = self.sched.at(now + dur, self._end)
        if self.trace is not None:
            self._emit_bus(op, now + stretch, h)
        return now + dur

    # -- registers ----------------------------------------------------------------------------
    def _status(self, set_bits=0, clear_bits=0):
        v = self.sfr.values["I2CSTAT"]
        self.sfr.poke("I2CSTAT", (v & ~clear_bits) | set_bits)

    def _write_stat(self, v):
        # only IWCOL, I2COV (and BCL) are writable by software
        keep = ST_IWCOL | ST_I2COV | (1 << 10)
        cur = self.sfr.values["I2CSTAT"]
        self.sfr.poke("I2CSTAT", (cur & ~keep) | (v & keep))

    def _write_con(self, v):
        old = self.sfr.values["I2CCON"]
        spec = self.sfr.specs["I2CCON"]
        if not v & CON_I2CEN:
            self.sfr.poke("I2CCON", v & spec.write_mask & ~0x1F)
            self.reset()
            return
        start_bits = (v & ~old) & 0x1F
        if self._op is not None or not old & CON_I2CEN:
            # a master event is in progress (or the module was just enabled): control bits cannot start one
            self.sfr.poke("I2CCON", (v & spec.write_mask & ~0x1F) | (old & 0x1F))
            return
        self.sfr.poke("I2CCON", v & spec.write_mask)
        if start_bits & CON_SEN:
            self._begin("SEN", 2)
        elif start_bits & CON_RSEN:
            self._begin("RSEN", 3)
        elif start_bits & CON_PEN:
            self._begin("PEN", 3)
        elif start_bits & CON_RCEN:
            slave = self._target if self._reading else None
            now = self.sched.now
            stretch = slave.i2c_stretch_cycles(now) if slave is not None and hasattr(slave, "i2c_stretch_cycles") else 0
            self._rx_byte = slave.i2c_read(now) & 0xFF if slave is not None else 0xFF
            self._begin("RCEN", 16, stretch)
        elif start_bits & CON_ACKEN:
            self._begin("ACKEN", 2)

    def _write_trn(self, v):
        if not self.sfr.values["I2CCON"] & CON_I2CEN:
            return
        if self._op is not None:
            self._status(ST_IWCOL)   # write collision: the byte is not sent
            return
        self.sfr.poke("I2CTRN", v & 0xFF)
        self._status(ST_TBF | ST_TRSTAT)
        slave = self._target if not self._expect_address else None
        now = self.sched.now
        stretch = slave.i2c_stretch_cycles(now) if slave is not None and hasattr(slave, "i2c_stretch_cycles") else 0
        self._tx_byte = v & 0xFF
        self._begin("TRN", 18, stretch)

    def _read_rcv(self):
        self._status(clear_bits=ST_RBF)
        return self.sfr.values["I2CRCV"]

    # -- completion ---------------------------------------------------------------------------
    def _collide(self):
        """A bus collision (SDA held low): the event is abandoned, the module idle."""
        self._handle = None
        self._op = None
        self.bus_collisions += 1
        con = self.sfr.values["I2CCON"]
        self.sfr.poke("I2CCON", con & ~(CON_SEN | CON_RSEN | CON_PEN | CON_ACKEN))
        self._status(ST_BCL | ST_ACKSTAT, ST_TBF | ST_TRSTAT)
        self._target = None
        self._expect_address = False
        if self.trace is not None:
            self.trace.periph("I2C", "BCL", 0)
        self.ic.raise_flag(self.src)
        if self._waiters:
            notify_all(self._waiters)

    def _end(self):
        self._handle = None
        op = self._op
        self._op = None
        now = self.sched.now
        con = self.sfr.values["I2CCON"]
        if op == "SEN" or op == "RSEN":
            self.sfr.poke("I2CCON", con & ~(CON_SEN | CON_RSEN))
            self._status(ST_S, ST_P)
            self._expect_address = True
            self.transactions += op == "SEN"
        elif op == "PEN":
            self.sfr.poke("I2CCON", con & ~CON_PEN)
            self._status(ST_P, ST_S)
            if self._target is not None:
                self._target.i2c_stop(now)
            self._target = None
            self._expect_address = False
        elif op == "TRN":
            byte = self._tx_byte
            if self._expect_address:
                self._expect_address = False
                self._target = self.slaves.get(byte >> 1)
                self._reading = bool(byte & 1)
                ack = self._target.i2c_address(self._reading, now) if self._target is not None else False
                if not ack:
                    self._target = None
            elif self._target is not None and not self._reading:
                ack = self._target.i2c_write(byte, now)
            else:
                ack = False
            self._status(ST_ACKSTAT if not ack else 0, ST_TBF | ST_TRSTAT | (0 if not ack else ST_ACKSTAT))
            self._fill_ack_slot(0 if ack else 1)
            if self.trace is not None:
                self.trace.periph("I2C", "TX" if ack else "TX_NACK", byte)
        elif op == "RCEN":
            self.sfr.poke("I2CCON", con & ~CON_RCEN)
            if self.sfr.values["I2CSTAT"] & ST_RBF:
                self._status(ST_I2COV)    # previous byte not read: overflow, the new byte is not stored
            else:
                self.sfr.poke("I2CRCV", self._rx_byte)
                self._status(ST_RBF)
            if self.trace is not None:
                self.trace.periph("I2C", "RX", self._rx_byte)
        elif op == "ACKEN":
            self.sfr.poke("I2CCON", con & ~CON_ACKEN)
            if self._target is not None:
                self._target.i2c_master_ack(not con & CON_ACKDT, now)
        self.ic.raise_flag(self.src)
        if self._waiters:
            notify_all(self._waiters)

    # -- bus waveform for traces ----------------------------------------------------------------
    def _fill_ack_slot(self, level):
        if self._ack_slot is not None:
            tracer, tok = self._ack_slot
            self._ack_slot = None
            tracer.fill(tok, level)

    def _emit_bus(self, op, t0, h):
        sig = self.trace.signal

        def at(k):
            return int(round(t0 + k * h))
        if op == "SEN":
            sig("SDA", 1, at(0)); sig("SCL", 1, at(0)); sig("SDA", 0, at(1)); sig("SCL", 0, at(2))
        elif op == "RSEN":
            sig("SDA", 1, at(0)); sig("SCL", 1, at(1)); sig("SDA", 0, at(2)); sig("SCL", 0, at(3))
        elif op == "PEN":
            sig("SDA", 0, at(0)); sig("SCL", 1, at(1)); sig("SDA", 1, at(2))
        elif op == "ACKEN":
            sig("SDA", 1 if self.sfr.values["I2CCON"] & CON_ACKDT else 0, at(0))
            sig("SCL", 1, at(1)); sig("SCL", 0, at(2))
        else:
            byte = self._tx_byte if op == "TRN" else self._rx_byte
            nbits = 9 if op == "TRN" else 8
            for i in range(nbits):
                if i < 8:
                    sig("SDA", (byte >> (7 - i)) & 1, at(2 * i))
                else:
                    # the ACK slot: the slave answers when the byte ends (_end), so its level is
                    # reserved here and filled there: low = ACK, high (released) = NACK
                    self._ack_slot = (self.trace, self.trace.reserve_signal("SDA", at(2 * i)))
                sig("SCL", 1, at(2 * i + 1))
                sig("SCL", 0, at(2 * i + 2))
