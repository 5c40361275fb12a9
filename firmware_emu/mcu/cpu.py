"""The CPU: routines as generators, IPL, preemption, nesting, NSTDIS, DISI, latency, accounting.

A routine (the main loop or an ISR) is a Python generator. `yield n` costs n instruction cycles;
a higher-priority interrupt may preempt it part-way and it resumes later with the rest. Register
accesses between yields take effect at the cycle where the preceding yields have ended (a routine
that does `yield 10; sfr.write(...)` writes at its start + 10 cycles plus any time it was preempted).

Interrupt processing (DS70135 sec 5; dsPIC30F FRM sec 6): a request is taken when its priority is
above the CPU's IPL (levels 1..6 also masked while DISI counts). The CPU stacks the old IPL, raises
IPL to the source's priority (to 7 when INTCON1.NSTDIS = 1), spends `entry_latency_cycles` before the
ISR's first instruction, and `retfie_cycles` after its last; RETFIE restores the IPL. Requests raised
in the same cycle are arbitrated together (highest priority, then natural order = lower IRQ number).

What an interrupt costs here (docs/mcu.md, "The hot path"): the request (`request`, one pass over
the few sources whose flag, enable and priority are all set) and the entry (the stack, the
IPL, one scheduler entry for the entry latency), the first instruction (`_begin`: the latency
histogram, a fresh generator), the body (`_run`: each `yield n` advances time itself when nothing
is due before its end, else it leaves one scheduler entry), RETFIE and the return (`_exit`, the
next request or the routine below). Time is accounted by subtraction, not per slice: an ISR's
service time is its duration minus the durations of the ISRs nested in it; idle time runs from
the main loop's `yield IDLE` to the next entry; the main loop has the rest.
"""
from functools import partial
from types import GeneratorType

from .scheduler import PRIO_CPU
from .waits import IDLE, RESET

# context states
RUN, COST, PREEMPTED, WAITING, IDLE_STATE, HALTED = range(6)
# ISR phases
ENTRY, BODY, RETFIE = range(3)


IN_SLOT = "in the scheduler's CPU slot"   # Context.wait_handle of a wake-up kept there


class NoISRError(RuntimeError):
    pass


class Context:
    """One routine on the CPU's stack: the main loop (source None) or an ISR in service."""
    __slots__ = ("source", "gen", "state", "phase", "end", "remaining", "satisfied",
                 "wait_handle", "prev_ipl", "flag_cycle", "entry_cycle", "acct_start", "nested")

    def __init__(self, source, gen, phase, prev_ipl=0, flag_cycle=0, entry_cycle=0):
        self.source = source
        self.gen = gen
        self.state = RUN
        self.phase = phase
        self.end = 0
        self.remaining = 0          # cycles of a cost still to pay after a preemption
        self.satisfied = False      # a wait's condition came true while something ran above
        self.wait_handle = None     # the pending wake-up of a wait with a known end (or IN_SLOT)
        self.prev_ipl = prev_ipl
        self.flag_cycle = flag_cycle
        self.entry_cycle = entry_cycle
        self.acct_start = entry_cycle   # accounting: where this routine's duration counts from
        self.nested = 0             # accounting: cycles of the ISRs nested directly in this one


class _SendDriven:
    """A routine object with send() but no __next__ (e.g. a coroutine), driven as an iterator."""
    __slots__ = ("obj",)

    def __init__(self, obj):
        self.obj = obj

    def __iter__(self):
        return self

    def __next__(self):
        return self.obj.send(None)

    def close(self):
        self.obj.close()


def _routine(gen, what, fn):
    """The routine as something `for` can drive (generators are already), or a TypeError naming
    `what` and the function `fn` that returned `gen`."""
    if gen.__class__ is GeneratorType:
        return gen
    if not hasattr(gen, "send"):
        raise TypeError(f"{what} must be a generator function (use `yield`), got {fn!r}")
    return gen if hasattr(gen, "__next__") else _SendDriven(gen)


class CPU:
    def __init__(self, scheduler, ic, sfr, entry_latency_cycles=4, retfie_cycles=3):
        if entry_latency_cycles < 0 or retfie_cycles < 0:
            raise ValueError("CPU: entry_latency_cycles and retfie_cycles must be >= 0")
        self.sched = scheduler
        self.ic = ic
        ic.cpu = self
        self._requests = ic.requests       # sources with flag, enable and priority > 0
        self.sfr = sfr
        self.entry_latency_cycles = entry_latency_cycles
        self.retfie_cycles = retfie_cycles
        self.trace = None
        self.on_reset_instruction = None   # set by the MCU
        self.main_fn = None
        self.stack = []                    # never rebound: the hot paths keep a reference
        self.ipl = 0
        self.threshold = 0
        self.nstdis = 0
        self._disi_until = 0
        self._disi_event = None
        self.idle_cycles = 0               # closed idle periods
        self._idle_since = 0               # start of the idle period in progress, or None
        self._isr_cycles = 0               # durations of the ISRs entered from main level
        self.max_nesting = 0
        self._stats_origin = 0
        # scheduler callbacks, bound once; a COST entry's callback is chosen by the phase it ends
        self._begin_cb = self._begin
        self._resume_cb = self._resume
        self._retfie_cb = self._retfie_done
        self._wake_top_cb = self._wake_top
        self._phase_cb = (self._begin_cb, self._resume_cb, self._retfie_cb)   # ENTRY, BODY, RETFIE
        sfr.own("SR", read=self._read_sr, write=self._write_sr)
        sfr.own("INTCON1", write=self._write_intcon1)
        sfr.own("INTCON2", read=self._read_intcon2)
        sfr.own("DISICNT", read=self._read_disicnt, write=self._write_disicnt)

    # -- firmware ---------------------------------------------------------------------------
    def attach_isr(self, source_name, isr):
        """`isr` is a zero-argument generator function; a fresh generator runs at each entry."""
        if not callable(isr):
            raise TypeError(f"attach_isr({source_name!r}): expected a generator function, got {isr!r}")
        self.ic[source_name].isr = isr

    def start(self, main_fn):
        """(Re)start the main loop at the current cycle with an empty interrupt stack."""
        self.main_fn = main_fn
        gen = main_fn() if main_fn is not None else None
        ctx = Context(None, _routine(gen, "main", main_fn) if gen is not None else None, BODY)
        stack = self.stack
        stack.clear()
        stack.append(ctx)
        self._set_ipl(0)
        if ctx.gen is None:
            ctx.state = HALTED
            return
        self._end_idle()
        self._run(ctx)

    def halt(self):
        """Drop every routine (used by reset): close generators, cancel their entries. The time of
        ISRs dropped in service is neither the main loop's nor any source's service time."""
        now = self.sched.now
        stack = self.stack
        if len(stack) > 1:
            self._isr_cycles += now - stack[1].acct_start
        self.sched.clear_cpu()
        for ctx in stack:
            if ctx.wait_handle is not None and ctx.wait_handle is not IN_SLOT:
                self.sched.cancel(ctx.wait_handle)
            ctx.state = HALTED
            if ctx.gen is not None:
                ctx.gen.close()
        stack.clear()
        if self._idle_since is None:
            self._idle_since = now
        if self._disi_event is not None:
            self.sched.cancel(self._disi_event)
            self._disi_event = None
        self._disi_until = 0
        self.nstdis = 0
        self.ipl = 0
        self.threshold = 0

    def disi(self, n):
        """The DISI #n instruction: mask priority levels 1..6 for n + 1 cycles (DS70135 sec 5)."""
        if not 0 <= n <= 0x3FFF:
            raise ValueError(f"DISI #{n}: count must be 0..16383 (14-bit DISICNT)")
        self._set_disi(self.sched.now + n + 1)

    @property
    def disi_active(self):
        return self.sched.now < self._disi_until

    # -- wake-ups from wait objects ---------------------------------------------------------------
    def wake(self, ctx):
        if ctx.state != WAITING:
            return
        ctx.wait_handle = None
        stack = self.stack
        if stack and stack[-1] is ctx:
            ctx.state = RUN
            self._run(ctx)
        else:
            ctx.satisfied = True

    def wake_at(self, ctx, cycle):
        """For a wait that knows the cycle its condition becomes true. Returns True (time already
        advanced to `cycle`) when nothing can happen before then, else schedules the wake-up."""
        sched = self.sched
        stack = self.stack
        if cycle <= sched.runon and stack and stack[-1] is ctx:
            sched.now = cycle
            return True
        if stack and stack[-1] is ctx:
            sched.set_cpu(cycle, self._wake_top_cb)
            ctx.wait_handle = IN_SLOT
        else:
            ctx.wait_handle = sched.push(cycle, partial(self.wake, ctx), PRIO_CPU)
        return False

    def _wake_top(self):
        self.wake(self.stack[-1])

    # -- arbitration ------------------------------------------------------------------------
    def _best_pending(self):
        """The request to take now, or None: the interrupt controller keeps the requests in the
        order they are taken (priority, then natural order); the first must beat the threshold."""
        reqs = self._requests
        return reqs[0] if reqs and reqs[0].priority > self.threshold else None

    def request(self, src=None):
        """Arbitrate now and take the best request if it beats the threshold: `src` raised a
        request (its flag, enable or priority changed with all three set), or (None) the IPL or
        DISI changed, or an ISR returned."""
        stack = self.stack
        if not stack:
            return
        sched = self.sched
        now = sched.now
        top = stack[-1]
        if top.phase == ENTRY and top.entry_cycle == now and top.source is not None:
            # Requests of one cycle are arbitrated together: undo this cycle's entry, choose again.
            sched.clear_cpu()
            stack.pop()
            top.source.ctx = top
            self._set_ipl(top.prev_ipl)
        elif src is not None and src.priority <= self.threshold:
            return
        reqs = self._requests
        if not reqs or reqs[0].priority <= self.threshold:
            if stack[-1] is not top:
                self._resume_top()
            return
        # the entry (DS70135 sec 5): the routine on top is preempted where it stands
        src = reqs[0]
        if src.isr is None:
            raise NoISRError(
                f"cycle {now}: interrupt {src.name} (IRQ {src.irq}, priority {src.priority}) was taken but "
                f"no ISR is attached (the part would jump to the default interrupt vector)")
        top = stack[-1]
        st = top.state
        if st == COST:
            sched.clear_cpu()
            top.remaining = top.end - now
            top.state = PREEMPTED
        elif st == WAITING and top.wait_handle is IN_SLOT:
            top.wait_handle = sched.cpu_to_heap(partial(self.wake, top))
        depth = len(stack)
        if depth == 1:
            self._end_idle()
        ctx = src.ctx
        if ctx is None:                 # in service already (re-entered), or dropped by a reset
            ctx = Context(src, None, ENTRY, self.ipl, src.flag_cycle, now)
        else:                           # its context, reused: back in src.ctx when it returns
            src.ctx = None
            ctx.phase = ENTRY
            ctx.prev_ipl = self.ipl
            ctx.flag_cycle = src.flag_cycle
            ctx.entry_cycle = ctx.acct_start = now
            ctx.nested = 0
        stack.append(ctx)
        if depth > src.max_nesting:
            src.max_nesting = depth
        if depth > self.max_nesting:
            self.max_nesting = depth
        self._set_ipl(7 if self.nstdis else src.priority)
        ctx.state = COST
        ctx.end = end = now + self.entry_latency_cycles
        sched.set_cpu(end, self._begin_cb)

    # -- running routines -------------------------------------------------------------------------
    def _begin(self):
        """The entry latency has passed: the ISR's first instruction runs now."""
        ctx = self.stack[-1]
        src = ctx.source
        lat = self.sched.now - ctx.flag_cycle
        src.latency[lat] += 1
        src.count += 1
        ctx.phase = BODY
        ctx.state = RUN
        if self.trace is not None:
            self.trace.isr_enter(src)
        gen = src.isr()
        ctx.gen = gen if gen.__class__ is GeneratorType else _routine(gen, f"ISR {src.name}", src.isr)
        self._run(ctx)

    def _resume(self):
        """A cost of the routine on top has been paid: continue it."""
        ctx = self.stack[-1]
        ctx.state = RUN
        self._run(ctx)

    def _retfie_done(self):
        self._exit(self.stack[-1])

    def _run(self, ctx):
        """Run `ctx` until it must wait for time, a condition or an ISR. `ctx` is on top of the
        stack when this starts; a register write of its own may take an interrupt at once, and
        then what it yields next waits until that ISR has returned (`on_top` is False)."""
        sched = self.sched
        stack = self.stack
        for v in ctx.gen:
            on_top = stack[-1] is ctx
            if v.__class__ is int:
                if v > 0:
                    if on_top:
                        end = sched.now + v
                        if end <= sched.runon:
                            sched.now = end      # nothing can happen before: run on
                            continue
                        ctx.state = COST
                        ctx.end = end
                        sched.set_cpu(end, self._resume_cb)
                        return
                elif v < 0:
                    raise ValueError(f"{self._name(ctx)} yielded a negative cost {v}")
                elif on_top:
                    continue
                ctx.state = PREEMPTED
                ctx.remaining = v
                return
            if v is IDLE:
                if ctx.source is not None:
                    raise ValueError(f"ISR {ctx.source.name} yielded IDLE: only the main loop can idle")
                ctx.state = IDLE_STATE
                if on_top:
                    self._idle_since = sched.now
                return
            if v is RESET:
                self.on_reset_instruction()
                return
            arm = getattr(v, "_arm", None)
            if arm is None:
                raise TypeError(f"{self._name(ctx)} yielded {v!r}: expected an int (cycles), IDLE, RESET "
                                f"or a wait object")
            ctx.state = WAITING
            ctx.satisfied = False
            if arm(self, ctx):
                if not on_top:
                    ctx.satisfied = True
                    return
                ctx.state = RUN
                continue
            return
        # the generator is exhausted: main has returned or the ISR's RETFIE starts
        if ctx.source is None:
            ctx.state = HALTED          # main() returned: the CPU has nothing left to run (idle)
            if stack[-1] is ctx:
                self._idle_since = sched.now
            return
        ctx.phase = RETFIE
        if stack[-1] is not ctx:
            # ended right after taking a nested interrupt: RETFIE runs when it returns
            ctx.state = PREEMPTED
            ctx.remaining = self.retfie_cycles
            return
        end = sched.now + self.retfie_cycles
        if end <= sched.runon:
            sched.now = end
            self._exit(ctx)
            return
        ctx.state = COST
        ctx.end = end
        sched.set_cpu(end, self._retfie_cb)

    def _exit(self, ctx):
        """RETFIE has ended: pop `ctx` (the top), restore the IPL, take the next request or resume."""
        now = self.sched.now
        stack = self.stack
        stack.pop()
        src = ctx.source
        src.ctx = ctx
        ctx.gen = None
        duration = now - ctx.acct_start
        busy = duration - ctx.nested
        src.service_total += busy
        if busy > src.service_max:
            src.service_max = busy
        below = stack[-1]
        if below.source is None:
            self._isr_cycles += duration
        else:
            below.nested += duration
        if self.trace is not None:
            self.trace.isr_exit(src)
        self._set_ipl(ctx.prev_ipl)
        reqs = self._requests
        if reqs and reqs[0].priority > self.threshold:
            self.request()              # the next request beats the restored IPL: taken now
        else:
            self._resume_top()

    def _resume_top(self):
        """The routine on top may continue: an ISR above it has returned (or its entry was undone)."""
        stack = self.stack
        top = stack[-1]
        st = top.state
        if st == IDLE_STATE:
            top.state = RUN
            self._run(top)
        elif st == PREEMPTED:
            top.state = COST
            top.end = end = self.sched.now + top.remaining
            self.sched.set_cpu(end, self._phase_cb[top.phase])
        elif st == WAITING:
            if top.satisfied:
                top.satisfied = False
                top.state = RUN
                self._run(top)
        elif st == HALTED and len(stack) == 1 and self._idle_since is None:
            self._idle_since = self.sched.now

    # -- time accounting ------------------------------------------------------------------------
    def _end_idle(self):
        """Main level stops idling now (an ISR is entered above it, or main starts)."""
        since = self._idle_since
        if since is not None:
            self.idle_cycles += self.sched.now - since
            self._idle_since = None

    def accounting(self):
        """(idle cycles, main-loop cycles, {ISR context: service cycles so far}) since the last
        clear_stats, at the current cycle."""
        now = self.sched.now
        idle = self.idle_cycles + (now - self._idle_since if self._idle_since is not None else 0)
        stack = self.stack
        isr = self._isr_cycles + (now - stack[1].acct_start if len(stack) > 1 else 0)
        inflight = {}
        for i in range(1, len(stack)):
            ctx = stack[i]
            above = now - stack[i + 1].acct_start if i + 1 < len(stack) else 0
            inflight[ctx] = now - ctx.acct_start - ctx.nested - above
        return idle, now - self._stats_origin - idle - isr, inflight

    def clear_stats(self):
        now = self.sched.now
        self.idle_cycles = 0
        if self._idle_since is not None:
            self._idle_since = now
        self._isr_cycles = 0
        self.max_nesting = 0
        self._stats_origin = now
        for ctx in self.stack:
            ctx.acct_start = now
            ctx.nested = 0
        for s in self.ic.sources.values():
            s.clear_stats()

    # -- IPL, DISI, NSTDIS -------------------------------------------------------------------------
    def _set_ipl(self, ipl):
        """SR.IPL = ipl (traced when it changes), and the threshold a request must beat."""
        if ipl != self.ipl:
            self.ipl = ipl
            if self.trace is not None:
                self.trace.ipl(ipl)
        self.threshold = 6 if (ipl < 6 and self.sched.now < self._disi_until) else ipl

    def _set_disi(self, until):
        if self._disi_event is not None:
            self.sched.cancel(self._disi_event)
            self._disi_event = None
        self._disi_until = until
        self._set_ipl(self.ipl)
        if until > self.sched.now:
            self._disi_event = self.sched.push(until, self._disi_end)
        elif self._best_pending() is not None:
            # DISICNT = 0 ends the DISI now: a request it masked is taken now, as at _disi_end
            self.request()

    def _disi_end(self):
        self._disi_event = None
        self._set_ipl(self.ipl)
        if self._best_pending() is not None:
            self.request()

    def set_ipl(self, ipl):
        """Firmware writes SR<7:5> (e.g. to make a critical section); lowering it lets requests in."""
        if not 0 <= ipl <= 7:
            raise ValueError(f"SR.IPL: expected 0..7, got {ipl}")
        if self.nstdis and len(self.stack) > 1:
            return  # DS70135 sec 5: with NSTDIS = 1 the IPL bits are read-only in an ISR
        self._set_ipl(ipl)
        if self._best_pending() is not None:
            self.request()

    def _read_sr(self):
        return (self.sfr.values["SR"] & ~0x00E0) | (self.ipl << 5)

    def _write_sr(self, value):
        spec = self.sfr.specs["SR"]
        self.sfr.values["SR"] = (self.sfr.values["SR"] & ~spec.write_mask) | (value & spec.write_mask & ~0x00E0)
        self.set_ipl((value >> 5) & 7)

    def _write_intcon1(self, value):
        spec = self.sfr.specs["INTCON1"]
        self.sfr.values["INTCON1"] = value & spec.write_mask
        self.nstdis = (value >> 15) & 1

    def _read_intcon2(self):
        return (self.sfr.values["INTCON2"] & ~(1 << 14)) | ((1 << 14) if self.disi_active else 0)

    def _read_disicnt(self):
        return max(0, self._disi_until - self.sched.now - 1)

    def _write_disicnt(self, value):
        self._set_disi(self.sched.now + (value & 0x3FFF) + 1 if value & 0x3FFF else self.sched.now)

    # -- introspection ---------------------------------------------------------------------------
    @property
    def in_service(self):
        """Names of the ISRs on the stack, outermost first."""
        return [c.source.name for c in self.stack if c.source is not None]

    def _name(self, ctx):
        return "main" if ctx.source is None else f"ISR {ctx.source.name}"
