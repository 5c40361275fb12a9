"""Timer1, Timer2, Timer3 and the 32-bit Timer2:Timer3 pair (DS70135 sec 9 and 10).

Lazy: a timer keeps (base count, reference cycle) and computes TMRx at the current cycle on read;
it schedules only its next period match. TMRx counts up on every `prescale`-th cycle; on the tick
after TMRx == PRx it resets to 0 and sets TxIF, so the period is (PRx + 1) x prescale x Tcy
(DS70135 sec 9.1). PRx = 0 holds TMRx at 0 and raises no interrupt. A TMRx write or TON = 0 clears
the prescaler; a TxCON write does not clear TMRx.
"""
from functools import partial

PRESCALE = (1, 8, 64, 256)  # TCKPS<1:0> (DS70135 sec 9: T1CON)


class Counter:
    """One free-running counter of `bits` bits with a period register."""
    __slots__ = ("sched", "on_match", "bits", "wrap", "on", "prescale", "pr", "base", "ref", "handle",
                 "_fire_cb", "match_listeners")

    def __init__(self, sched, on_match, bits=16):
        self.sched = sched
        self.on_match = on_match
        self.bits = bits
        self.wrap = 1 << bits
        self.match_listeners = []
        self._fire_cb = self._fire
        self.reset()

    def reset(self):
        if getattr(self, "handle", None) is not None:
            self.sched.cancel(self.handle)
        self.handle = None
        self.on = False
        self.prescale = 1
        self.pr = self.wrap - 1
        self.base = 0
        self.ref = self.sched.now

    # -- arithmetic --------------------------------------------------------------------------
    def _advance(self, v, ticks):
        pr = self.pr
        if pr == 0:
            return 0 if ticks else v
        if v <= pr:
            return (v + ticks) % (pr + 1)
        to_wrap = self.wrap - v
        if ticks < to_wrap:
            return v + ticks
        return (ticks - to_wrap) % (pr + 1)

    def value(self, now=None):
        if now is None:
            now = self.sched.now
        if not self.on:
            return self.base
        return self._advance(self.base, (now - self.ref) // self.prescale)

    def _rebase(self):
        """Fold elapsed whole ticks into base, keeping the prescaler's phase."""
        if self.on:
            ticks = (self.sched.now - self.ref) // self.prescale
            if ticks:
                self.base = self._advance(self.base, ticks)
                self.ref += ticks * self.prescale

    def _reschedule(self):
        if self.handle is not None:
            self.sched.cancel(self.handle)
            self.handle = None
        if not self.on or self.pr == 0:
            return
        v, pr = self.base, self.pr
        ticks = (pr - v + 1) if v <= pr else (self.wrap - v) + pr + 1
        self.handle = self.sched.push(self.ref + ticks * self.prescale, self._fire_cb)

    def _fire(self):
        now = self.sched.now
        self.base = 0
        self.ref = now
        self.handle = self.sched.push(now + (self.pr + 1) * self.prescale, self._fire_cb)
        self.on_match()
        if self.match_listeners:
            for fn in self.match_listeners:
                fn()

    # -- register-level operations -------------------------------------------------------------
    def configure(self, on, prescale):
        if on and not self.on:
            self.on = True
            self.prescale = prescale
            self.ref = self.sched.now          # prescaler was cleared when TON went to 0
        elif not on and self.on:
            self._rebase()
            self.on = False
            self.prescale = prescale
        else:
            self._rebase()
            self.prescale = prescale
        self._reschedule()

    def write_count(self, v):
        self._rebase()
        self.base = v & (self.wrap - 1)
        self.ref = self.sched.now              # a TMRx write clears the prescaler
        self._reschedule()

    def write_period(self, pr):
        self._rebase()
        self.pr = pr & (self.wrap - 1)
        self._reschedule()

    @property
    def period_cycles(self):
        return (self.pr + 1) * self.prescale


def _check_clock_bits(name, value):
    if value & (1 << 1):
        raise ValueError(f"{name}.TCS = 1 (external clock on TxCK) is not modelled: use the internal Fcy clock")
    if value & (1 << 6):
        raise ValueError(f"{name}.TGATE = 1 (gated accumulation) is not modelled")


class Timer1:
    def __init__(self, sched, ic, sfr):
        self.sfr = sfr
        src = ic["T1"]
        raise_flag = ic.raise_flag
        self.counter = Counter(sched, partial(raise_flag, src))
        sfr.own("TMR1", read=self.counter.value, write=self.counter.write_count)
        sfr.own("PR1", write=self._write_pr)
        sfr.own("T1CON", write=self._write_con)

    def reset(self):
        self.counter.reset()

    def _write_pr(self, v):
        self.sfr.poke("PR1", v)
        self.counter.write_period(v)

    def _write_con(self, v):
        _check_clock_bits("T1CON", v)
        self.sfr.poke("T1CON", v & self.sfr.specs["T1CON"].write_mask)
        self.counter.configure(bool(v & 0x8000), PRESCALE[(v >> 4) & 3])


class Timer23:
    """Timer2 and Timer3 as two 16-bit timers, or (T2CON.T32 = 1) one 32-bit timer whose period
    match raises T3IF (DS70135 sec 10). In 32-bit mode a TMR2 read latches the MSW into TMR3HLD
    and a TMR2 write loads the MSW from TMR3HLD."""

    def __init__(self, sched, ic, sfr):
        self.sched = sched
        self.sfr = sfr
        t2, t3 = ic["T2"], ic["T3"]
        raise_flag = ic.raise_flag
        self.t3_match_listeners = []   # e.g. the ADC's "Timer3 compare" trigger
        self.t2 = Counter(sched, partial(raise_flag, t2))
        self.t3 = Counter(sched, self._t3_match)
        self.t32 = Counter(sched, self._t3_match, bits=32)
        self._raise_t3 = partial(raise_flag, t3)
        self.mode32 = False
        sfr.own("TMR2", read=self._read_tmr2, write=self._write_tmr2)
        sfr.own("TMR3", read=self._read_tmr3, write=self._write_tmr3)
        sfr.own("PR2", write=lambda v: self._write_pr("PR2", v))
        sfr.own("PR3", write=lambda v: self._write_pr("PR3", v))
        sfr.own("T2CON", write=self._write_t2con)
        sfr.own("T3CON", write=self._write_t3con)

    def reset(self):
        self.t2.reset()
        self.t3.reset()
        self.t32.reset()
        self.mode32 = False

    def _t3_match(self):
        self._raise_t3()
        for fn in self.t3_match_listeners:
            fn()

    def tmr2(self, cycle=None):
        """TMR2 at `cycle` (default now), for Input Capture."""
        if self.mode32:
            return self.t32.value(cycle) & 0xFFFF
        return self.t2.value(cycle)

    def tmr3(self, cycle=None):
        if self.mode32:
            return self.t32.value(cycle) >> 16
        return self.t3.value(cycle)

    def _read_tmr2(self):
        if self.mode32:
            v = self.t32.value()
            self.sfr.poke("TMR3HLD", v >> 16)
            return v & 0xFFFF
        return self.t2.value()

    def _write_tmr2(self, v):
        if self.mode32:
            self.t32.write_count((self.sfr.values["TMR3HLD"] << 16) | v)
        else:
            self.t2.write_count(v)

    def _read_tmr3(self):
        return self.tmr3()

    def _write_tmr3(self, v):
        if self.mode32:
            lsw = self.t32.value() & 0xFFFF
            self.t32.write_count((v << 16) | lsw)
        else:
            self.t3.write_count(v)

    def _write_pr(self, name, v):
        self.sfr.poke(name, v)
        if self.mode32:
            self.t32.write_period((self.sfr.values["PR3"] << 16) | self.sfr.values["PR2"])
        elif name == "PR2":
            self.t2.write_period(v)
        else:
            self.t3.write_period(v)

    def _write_t2con(self, v):
        _check_clock_bits("T2CON", v)
        self.sfr.poke("T2CON", v & self.sfr.specs["T2CON"].write_mask)
        on, prescale, t32 = bool(v & 0x8000), PRESCALE[(v >> 4) & 3], bool(v & 0x8)
        if t32 != self.mode32:
            # Entering or leaving 32-bit mode: the halves continue from their current counts.
            if t32:
                lo, hi = self.t2.value(), self.t3.value()
                self.t2.configure(False, self.t2.prescale)
                self.t3.configure(False, self.t3.prescale)
                self.t32.write_period((self.sfr.values["PR3"] << 16) | self.sfr.values["PR2"])
                self.t32.write_count((hi << 16) | lo)
            else:
                v32 = self.t32.value()
                self.t32.configure(False, self.t32.prescale)
                self.t2.write_count(v32 & 0xFFFF)
                self.t3.write_count(v32 >> 16)
                self.t3.configure(bool(self.sfr.values["T3CON"] & 0x8000), PRESCALE[(self.sfr.values["T3CON"] >> 4) & 3])
            self.mode32 = t32
        (self.t32 if t32 else self.t2).configure(on, prescale)

    def _write_t3con(self, v):
        _check_clock_bits("T3CON", v)
        self.sfr.poke("T3CON", v & self.sfr.specs["T3CON"].write_mask)
        if not self.mode32:  # in 32-bit mode T2CON controls the pair; T3CON is ignored
            self.t3.configure(bool(v & 0x8000), PRESCALE[(v >> 4) & 3])
