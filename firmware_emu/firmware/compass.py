"""The HMC6352 compass on the I2C bus: the start-up RAM write, a reading every 200 ms, and the
RESET_COMPASS sequence, run by an MI2C-interrupt state machine (thesis 4.1.5; REFERENCE sec 3).

Bus: I2C master at 100 kHz, I2CBRG = Fcy/Fscl - Fcy/1111111 - 1 = 66 (DS70135 sec 16), the
compass at 7-bit 0x21 (0x42 write, 0x43 read).

Why a state machine and not the thesis's blocking calls: a reading is two transactions, the
'A' command (START, 0x42, 'A', STOP: 41 half clocks = 0.21 ms) and the 2-byte read 6 ms later
(START, 0x43, byte, ACK, byte, NACK, STOP: 59 half clocks = 0.30 ms). Busy-waiting them inside
T1 (level 3) would hold off U1RX, which sits at level 1 with 5 bytes (434 us at 115200) of
FIFO, for 0.3 ms on top of T1's own work and the higher ISRs: too close. Each master event
instead raises MI2CIF, and the MI2C ISR (level 1, ~30 cycles) checks the event's outcome and
starts the next one. Only T1 starts transactions, at most one per 20 ms tick, which also keeps
every delay the part needs: tick n sends 'A', tick n + 1 (20 ms > 6 ms later) reads it.

The start-up RAM write ('G', 0x74, operational mode: standby with periodic set/reset, so that
each 'A' makes one measurement) runs in main before interrupts are enabled, so it simply
polls MI2CIF after each master event (interrupt disabled) and clears it.

RESET_COMPASS: the HMC6352 has no reset command, so "reset" puts it back into the state the
firmware relies on, one transaction per tick (each longer than the part's command delay):
'W' (wake, in case it sleeps; 100 us), 'G' 0x74 op mode (as at start-up; 70 us), 'G' 0x4E 0x00
(output mode = heading; 70 us), 'O' (update bridge offsets, a set/reset pulse that clears the
magnetisation a strong field such as the motors' may leave; 6 ms). Readings resume at the
next 200 ms slot; until then the heading reads 0xFFFF.

A compass that does not answer (issue 11; the thesis's blocking calls would hang or read
garbage: the rig adds this):
- A NACK anywhere aborts the transaction with a STOP. A bus collision (I2CSTAT.BCL: a line
  held low) ends each master event at once with ACKSTAT = 1, so it fails the same way; the
  driver then clears BCL.
- A transaction still running at the next T1 tick (any of them takes 0.3 ms of a 20 ms tick:
  SCL held low, the master waiting for ever) is abandoned: I2CEN = 0 then 1 resets the module.
  At start-up (interrupts off, polling) each master event is waited for at most
  `I2C_POLL_LIMIT_CYCLES` (1.4 ms, four times the longest event), then abandoned the same way.
  Nothing waits on the compass without a bound.
- A failed transaction is retried at the next tick; after `COMPASS_FAILS_TO_FLAG` (3) failed
  transactions in a row, `compass_ok` = 0 and the heading reads 0xFFFF (until then it holds
  the last good reading, at most 2 ticks older). Once flagged, only the 200 ms schedule tries
  again, once per slot; the first success clears the flag. A compass that stops answering is
  therefore flagged 40-60 ms after its first failed transaction (three attempts on three
  ticks), or about 150 ms when each attempt hangs (an abandoned attempt costs one tick more).
"""
from .. import board
from ..mcu.waits import Until
from . import costs as C
from .isr import isr

I2CBRG_100KHZ = 66
ADDR_W = board.COMPASS_I2C_ADDR7 << 1
ADDR_R = ADDR_W | 1
CMD_GET_DATA = 0x41        # 'A'
CMD_WRITE_RAM = 0x47       # 'G'
CMD_WAKE = 0x57            # 'W'
CMD_UPDATE_OFFSETS = 0x4F  # 'O'
RAM_OP_MODE = 0x74
RAM_OUTPUT_MODE = 0x4E
HEADING_INVALID = 0xFFFF
HEADING_MAX = 3599
COMPASS_FAILS_TO_FLAG = 3          # failed transactions in a row before compass_ok = 0
I2C_POLL_LIMIT_CYCLES = 10_000     # start-up: the longest wait for one master event (1.4 ms)
I2CSTAT_BCL = 1 << 10

# Bus steps: (kind, argument). S start, W write byte, R receive byte, A ack (arg: ack?), P stop.
START, WRITE, RECEIVE, ACK, STOP = "S", "W", "R", "A", "P"


def command(*data):
    return ((START, None), (WRITE, ADDR_W), *((WRITE, b) for b in data), (STOP, None))


GET_DATA = command(CMD_GET_DATA)
READ_HEADING = ((START, None), (WRITE, ADDR_R), (RECEIVE, None), (ACK, True), (RECEIVE, None),
                (ACK, False), (STOP, None))
ACKSTAT = 1 << 15


class CompassDriver:
    def __init__(self, fw):
        self.fw = fw
        self.hal = fw.hal
        self.sfr = fw.hal.sfr
        self.src = fw.hal.source("MI2C")
        self.i2c = fw.mcu.i2c             # for the bounded busy-wait only (its event's end)
        self.period = fw.params.compass_period_ticks
        self.op_mode = fw.params.compass_op_mode
        self.reset_jobs = (command(CMD_WAKE), command(CMD_WRITE_RAM, RAM_OP_MODE, self.op_mode),
                           command(CMD_WRITE_RAM, RAM_OUTPUT_MODE, 0x00), command(CMD_UPDATE_OFFSETS))
        self.init_ram()

    def init_ram(self):
        self.heading_tenths = HEADING_INVALID
        self.ok = False
        self.job = None            # the transaction in progress
        self.job_name = ""
        self.step = 0
        self.failed = False
        self.received = []
        self.measurement_pending = False
        self.reset_queue = []
        self.reset_requested = False
        self.fail_streak = 0       # failed transactions in a row
        self.retry = None          # (name, job) to try again at the next tick
        # statistics (for tests and the bench; the C keeps the first three)
        self.readings = 0
        self.failures = 0
        self.busy_skips = 0
        self.aborts = 0            # transactions abandoned (the bus never finished)

    # -- start-up (main, interrupts off) -------------------------------------------------------------
    def configure(self):
        s = self.sfr
        s.write("I2CBRG", I2CBRG_100KHZ)
        s.write("I2CCON", 0x8000)      # I2CEN; 7-bit addresses, slew-rate control on
        yield 2 * C.SFR_WRITE

    def startup_ram_write(self):
        """Generator: 'G' 0x74 <op mode>, polling MI2CIF after each bus event. Returns ok."""
        ok = yield from self._blocking(command(CMD_WRITE_RAM, RAM_OP_MODE, self.op_mode))
        self.ok = ok
        return ok

    def _blocking(self, job):
        flag = self.src
        ok = True
        for kind, arg in job:
            if not ok and kind != STOP:
                continue
            self._issue(kind, arg)
            yield C.I2C_STEP
            # for (n = LIMIT; !IFS0bits.MI2CIF && n; n--);  the event is over, or given up
            deadline = self.hal.cpu.sched.now + I2C_POLL_LIMIT_CYCLES
            end = self.i2c.event_end_cycle()
            if end is None or end > deadline:
                yield Until(deadline)
                self._abandon()
                yield C.COMPASS_ABANDON
                ok = False
                break
            yield flag.flag_set
            self.hal.clear_flag(flag)          # IFS0bits.MI2CIF = 0
            if kind == WRITE and self.sfr.read("I2CSTAT") & ACKSTAT:
                ok = False
        if not ok:
            self.failures += 1
            self.fail_streak += 1
            self._clear_collision()
        return ok

    def _abandon(self):
        """I2CEN = 0, then 1: the module's reset, the only way out of an event that never ends."""
        self.aborts += 1
        self.sfr.write("I2CCON", 0)
        self.sfr.write("I2CCON", 0x8000)
        self.hal.clear_flag(self.src)

    def _clear_collision(self):
        stat = self.sfr.read("I2CSTAT")
        if stat & I2CSTAT_BCL:
            self.sfr.write("I2CSTAT", stat & ~I2CSTAT_BCL)

    # -- requests -----------------------------------------------------------------------------------
    def request_reset(self):
        """From U1RX (a RESET_COMPASS packet): T1 runs the sequence from its next tick."""
        self.reset_requested = True

    def on_tick(self, tick):
        """Called by T1 after the IMU packet is queued: start this tick's transaction, if any.
        Returns the cycles the decision costs."""
        if self.reset_requested:
            self.reset_requested = False
            self.reset_queue = list(self.reset_jobs)
            self.measurement_pending = False
            self.heading_tenths = HEADING_INVALID
            self.ok = False
        if self.job is not None and not self.src.flag:
            # a transaction takes 0.3 ms: its bus event still running a tick after it began (and
            # not merely waiting for this ISR: MI2CIF clear) never will end (SCL held low):
            # abandon it, a failed attempt
            self._abandon()
            stuck_name, stuck_job = self.job_name, self.job
            self.job = None
            self._failed(stuck_name, stuck_job)
            return C.T1_COMPASS_SCHEDULE + C.COMPASS_BUSY_TEST + C.COMPASS_ABANDON
        if self.reset_queue:
            name, job = "reset", self.reset_queue[0]
        elif self.retry is not None:
            name, job = self.retry
        else:
            phase = (tick - 1) % self.period
            if phase == 0:
                name, job = "A", GET_DATA
            elif phase == 1 and self.measurement_pending:
                name, job = "read", READ_HEADING
            else:
                return C.T1_COMPASS_SCHEDULE + C.COMPASS_BUSY_TEST
        if self.job is not None:
            self.busy_skips += 1               # the bus is still busy: this tick's work is lost
            if name == "A":
                self.measurement_pending = False
            return C.T1_COMPASS_SCHEDULE + C.COMPASS_BUSY_TEST
        if name == "reset":
            self.reset_queue.pop(0)
        self.retry = None
        self._start(job, name)
        return C.T1_COMPASS_SCHEDULE + C.COMPASS_BUSY_TEST + C.CALL_RETURN

    # -- the state machine ---------------------------------------------------------------------------
    def _start(self, job, name):
        self.job = job
        self.job_name = name
        self.step = 0
        self.failed = False
        self.received = []
        if name == "A":
            self.measurement_pending = False
        self._issue(*job[0])

    def _issue(self, kind, arg):
        s = self.sfr
        if kind == START:
            s.I2CCON.SEN = 1
        elif kind == WRITE:
            s.write("I2CTRN", arg)
        elif kind == RECEIVE:
            s.I2CCON.RCEN = 1
        elif kind == ACK:
            s.I2CCON.ACKDT = 0 if arg else 1
            s.I2CCON.ACKEN = 1
        else:
            s.I2CCON.PEN = 1

    @isr("MI2C", prologue=C.SMALL_ISR_PROLOGUE)
    def mi2c_isr(self):
        job = self.job
        if job is not None:
            kind, _ = job[self.step]
            if kind == WRITE and self.sfr.read("I2CSTAT") & ACKSTAT:
                self.failed = True             # NACK: stop the transaction here
                self.step = len(job) - 1
                self._issue(STOP, None)
            elif kind == RECEIVE:
                self.received.append(self.sfr.read("I2CRCV"))
                self.step += 1
                self._issue(*job[self.step])
            elif kind == STOP:
                self._finish()
            else:
                self.step += 1
                self._issue(*job[self.step])
        yield C.MI2C_STEP + C.SMALL_ISR_EPILOGUE

    def _failed(self, name, job):
        """A transaction failed: retried at the next tick, flagged after COMPASS_FAILS_TO_FLAG."""
        self.failures += 1
        self.fail_streak += 1
        self._clear_collision()
        if name == "A":
            self.measurement_pending = False
        if self.fail_streak >= COMPASS_FAILS_TO_FLAG:
            self.ok = False
            self.heading_tenths = HEADING_INVALID
            self.measurement_pending = False
            self.retry = None
            self.reset_queue = []              # a reset that cannot get through is given up
        elif name == "reset":
            self.reset_queue.insert(0, job)    # the same step again
        else:
            self.retry = (name, job)

    def _finish(self):
        name = self.job_name
        job = self.job
        self.job = None
        if self.failed:
            self._failed(name, job)
            return
        self.fail_streak = 0
        if name == "A":
            self.measurement_pending = True
        elif name == "read":
            self.measurement_pending = False
            if self.reset_queue or self.reset_requested:
                return                         # a reset began meanwhile: this reading is void
            msb, lsb = self.received
            value = msb << 8 | lsb
            if value <= HEADING_MAX:
                self.heading_tenths = value
                self.ok = True
                self.readings += 1
            else:
                self.heading_tenths = HEADING_INVALID
                self.ok = False
                self.failures += 1
