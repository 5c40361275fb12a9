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

Speed (docs/mcu.md, Performance): this file is the hot path of the whole emulator. Entry, body,
RETFIE and exit each run as one method with the time accounting, IPL and threshold updates and
the "nothing can happen before this cycle" test written inline, and CPU events are plain heap
entries (scheduler.py). The helper methods (`_account`, `_set_ipl`, `_resume_top`, ...) say the
same things for the less frequent paths; the inline copies must stay equal to them.
"""
from functools import partial
from heapq import heappop, heappush
from types import GeneratorType

from .scheduler import PRIO_CPU
from .waits import IDLE, RESET

# context states
RUN, COST, PREEMPTED, WAITING, IDLE_STATE, HALTED = range(6)
# ISR phases
ENTRY, BODY, RETFIE = range(3)


class NoISRError(RuntimeError):
    pass


class Context:
    """One routine on the CPU's stack: the main loop (source None) or an ISR in service."""
    __slots__ = ("source", "gen", "state", "phase", "end", "handle", "remaining", "wait", "satisfied",
                 "wait_handle", "prev_ipl", "flag_cycle", "entry_cycle", "busy")

    def __init__(self, source, gen, phase, prev_ipl=0, flag_cycle=0, entry_cycle=0):
        self.source = source
        self.gen = gen
        self.state = RUN
        self.phase = phase
        self.end = 0
        self.handle = None          # the pending COST event (a plain heap entry)
        self.remaining = 0
        self.wait = None
        self.satisfied = False
        self.wait_handle = None     # the pending wake-up of a wait with a known end
        self.prev_ipl = prev_ipl
        self.flag_cycle = flag_cycle
        self.entry_cycle = entry_cycle
        self.busy = 0


def _is_generator(gen):
    return gen.__class__ is GeneratorType or hasattr(gen, "send")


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


def _iterable(gen):
    """The routine as something `for` can drive (generators are already)."""
    if gen.__class__ is GeneratorType or hasattr(gen, "__next__"):
        return gen
    return _SendDriven(gen)


class CPU:
    def __init__(self, scheduler, ic, sfr, entry_latency_cycles=4, retfie_cycles=3):
        if entry_latency_cycles < 0 or retfie_cycles < 0:
            raise ValueError("CPU: entry_latency_cycles and retfie_cycles must be >= 0")
        self.sched = scheduler
        self.ic = ic
        ic.cpu = self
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
        self._slice_start = 0
        self.idle_cycles = 0
        self.main_cycles = 0
        self.max_nesting = 0
        self._stats_origin = 0
        self._active = ic.active
        # event callbacks, bound once; a COST event's callback is chosen by the phase it ends
        self._begin_cb = self._begin
        self._resume_cb = self._resume
        self._retfie_cb = self._retfie_done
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
        now = self.sched.now
        self._account(now)
        gen = main_fn() if main_fn is not None else None
        if gen is not None and not _is_generator(gen):
            raise TypeError(f"main must be a generator function (use `yield`), got {main_fn!r}")
        ctx = Context(None, _iterable(gen) if gen is not None else None, BODY)
        stack = self.stack
        stack.clear()
        stack.append(ctx)
        self._set_ipl(0)
        if ctx.gen is None:
            ctx.state = HALTED
            return
        self._run(ctx)

    def halt(self):
        """Drop every routine (used by reset): close generators, cancel their events."""
        self._account(self.sched.now)
        for ctx in self.stack:
            if ctx.handle is not None:
                ctx.handle[3] = None
            if ctx.wait_handle is not None:
                ctx.wait_handle[3] = None
            ctx.state = HALTED
            if ctx.gen is not None:
                ctx.gen.close()
        self.stack.clear()
        if self._disi_event is not None:
            self._disi_event.cancel()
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
        ctx.wait = None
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
        if cycle <= sched.limit and stack and stack[-1] is ctx:
            heap = sched._heap
            while heap and heap[0][3] is None:
                heappop(heap)
            if not heap or heap[0][0] > cycle:      # Scheduler.quiet_until, inline
                sched.now = cycle
                return True
        ctx.wait_handle = sched._push(cycle, partial(self.wake, ctx), PRIO_CPU)
        return False

    # -- arbitration ------------------------------------------------------------------------
    def _best_pending(self):
        best = None
        thr = self.threshold
        for s in self._active:
            if s.enabled and s.priority > thr:
                if best is None or s.priority > best.priority or (s.priority == best.priority and s.irq < best.irq):
                    best = s
        return best

    def request(self, src):
        """A flag was raised (or enabled, or re-prioritised) on an enabled source with priority > 0."""
        stack = self.stack
        if not stack:
            return
        top = stack[-1]
        now = self.sched.now
        if top.phase == ENTRY and top.entry_cycle == now and top.source is not None:
            # Requests of one cycle are arbitrated together: undo this cycle's entry, choose again.
            top.handle[3] = None
            stack.pop()
            self._set_ipl(top.prev_ipl)
        elif src.priority <= self.threshold:
            return
        best = None
        thr = self.threshold
        for s in self._active:                      # _best_pending, inline
            if s.enabled and s.priority > thr:
                if best is None or s.priority > best.priority or (s.priority == best.priority and s.irq < best.irq):
                    best = s
        if best is not None:
            self._enter(best)
        elif stack[-1] is not top:
            self._resume_top()

    def interrupt_request(self):
        """Arbitrate the pending requests now (after IPL, DISI or same-cycle changes)."""
        stack = self.stack
        if not stack:
            return
        top = stack[-1]
        now = self.sched.now
        if top.phase == ENTRY and top.entry_cycle == now and top.source is not None:
            top.handle[3] = None
            stack.pop()
            self._set_ipl(top.prev_ipl)
        best = self._best_pending()
        if best is not None:
            self._enter(best)
        elif stack[-1] is not top:
            self._resume_top()

    def _enter(self, src):
        sched = self.sched
        now = sched.now
        if src.isr is None:
            raise NoISRError(
                f"cycle {now}: interrupt {src.name} (IRQ {src.irq}, priority {src.priority}) was taken but "
                f"no ISR is attached (the part would jump to the default interrupt vector)")
        stack = self.stack
        top = stack[-1]
        dt = now - self._slice_start                # _account(now), inline (the stack is not empty)
        if dt:
            self._slice_start = now
            if top.source is None:
                if top.state == IDLE_STATE or top.state == HALTED:
                    self.idle_cycles += dt
                else:
                    self.main_cycles += dt
            else:
                top.busy += dt
        if top.state == COST:
            top.handle[3] = None
            top.remaining = top.end - now
            top.state = PREEMPTED
        ipl = self.ipl
        ctx = Context(src, None, ENTRY, ipl, src.flag_cycle, now)
        depth = len(stack)
        stack.append(ctx)
        if depth > src.max_nesting:
            src.max_nesting = depth
        if depth > self.max_nesting:
            self.max_nesting = depth
        new_ipl = 7 if self.nstdis else src.priority
        if new_ipl != ipl:                          # _set_ipl, inline
            self.ipl = new_ipl
            tr = self.trace
            if tr is not None:
                tr.ipl(new_ipl)
        self.threshold = 6 if (now < self._disi_until and new_ipl < 6) else new_ipl
        ctx.state = COST
        ctx.end = end = now + self.entry_latency_cycles
        sched._seq = seq = sched._seq + 1
        ctx.handle = h = [end, PRIO_CPU, seq, self._begin_cb]
        heappush(sched._heap, h)

    # -- running routines -------------------------------------------------------------------------
    def _begin(self):
        """The entry latency has passed: the ISR's first instruction runs now."""
        ctx = self.stack[-1]
        src = ctx.source
        lat = self.sched.now - ctx.flag_cycle
        counts = src.latency.counts                 # LatencyHistogram.add, inline
        counts[lat] = counts.get(lat, 0) + 1
        src.count += 1
        ctx.phase = BODY
        ctx.state = RUN
        tr = self.trace
        if tr is not None:
            tr.isr_enter(src)
        gen = src.isr()
        if gen.__class__ is not GeneratorType:
            if not hasattr(gen, "send"):
                raise TypeError(f"ISR {src.name} must be a generator function (use `yield`), got {src.isr!r}")
            gen = _iterable(gen)
        ctx.gen = gen
        self._run(ctx)

    def _resume(self):
        """A cost of the routine on top has been paid: continue it."""
        ctx = self.stack[-1]
        ctx.state = RUN
        self._run(ctx)

    def _retfie_done(self):
        self._exit(self.stack[-1])

    def _run(self, ctx):
        """Run `ctx` (on top of the stack) until it must wait for time, a condition or an ISR."""
        sched = self.sched
        heap = sched._heap
        stack = self.stack
        for v in ctx.gen:
            if stack[-1] is not ctx:
                # the routine's own register write just took an interrupt: what it yielded
                # waits until the ISR has returned
                self._suspend_preempted(ctx, v)
                return
            if v.__class__ is int:
                if v > 0:
                    end = sched.now + v
                    if end <= sched.limit:
                        while heap and heap[0][3] is None:
                            heappop(heap)
                        if not heap or heap[0][0] > end:
                            sched.now = end      # nothing can preempt: run on without an event
                            continue
                    ctx.state = COST
                    ctx.end = end
                    sched._seq = seq = sched._seq + 1
                    ctx.handle = h = [end, PRIO_CPU, seq, self._resume_cb]
                    heappush(heap, h)
                    return
                if v == 0:
                    continue
                raise ValueError(f"{self._name(ctx)} yielded a negative cost {v}")
            if v is IDLE:
                if ctx.source is not None:
                    raise ValueError(f"ISR {ctx.source.name} yielded IDLE: only the main loop can idle")
                now = sched.now
                dt = now - self._slice_start        # _account(now) for main while it runs
                if dt:
                    self._slice_start = now
                    self.main_cycles += dt
                ctx.state = IDLE_STATE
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
            ctx.wait = v
            if arm(self, ctx):
                ctx.state = RUN
                ctx.wait = None
                continue
            return
        # the generator is exhausted: main has returned or the ISR's RETFIE starts
        if ctx.source is not None and stack[-1] is ctx:
            ctx.phase = RETFIE                      # _routine_done, inline for the usual case
            end = sched.now + self.retfie_cycles
            if end <= sched.limit:
                while heap and heap[0][3] is None:
                    heappop(heap)
                if not heap or heap[0][0] > end:
                    sched.now = end
                    self._exit(ctx)
                    return
            ctx.state = COST
            ctx.end = end
            sched._seq = seq = sched._seq + 1
            ctx.handle = h = [end, PRIO_CPU, seq, self._retfie_cb]
            heappush(heap, h)
            return
        self._routine_done(ctx)

    def _suspend_preempted(self, ctx, v):
        """`ctx` yielded `v` after an interrupt was entered above it (by its own write)."""
        if v.__class__ is int:
            if v < 0:
                raise ValueError(f"{self._name(ctx)} yielded a negative cost {v}")
            ctx.state = PREEMPTED
            ctx.remaining = v
            return
        if v is IDLE:
            if ctx.source is not None:
                raise ValueError(f"ISR {ctx.source.name} yielded IDLE: only the main loop can idle")
            ctx.state = IDLE_STATE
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
        ctx.wait = v
        if arm(self, ctx):
            ctx.satisfied = True

    def _routine_done(self, ctx):
        if ctx.source is None:
            # main() returned: the CPU has nothing left to run; count it as idle.
            self._account(self.sched.now)
            ctx.state = HALTED
            return
        ctx.phase = RETFIE
        stack = self.stack
        if not stack or stack[-1] is not ctx:
            # ended right after taking a nested interrupt: RETFIE runs when it returns
            ctx.state = PREEMPTED
            ctx.remaining = self.retfie_cycles
            return
        sched = self.sched
        end = sched.now + self.retfie_cycles
        if end <= sched.limit:
            heap = sched._heap
            while heap and heap[0][3] is None:
                heappop(heap)
            if not heap or heap[0][0] > end:        # Scheduler.quiet_until, inline
                sched.now = end
                self._exit(ctx)
                return
        ctx.state = COST
        ctx.end = end
        ctx.handle = sched._push(end, self._retfie_cb, PRIO_CPU)

    def _exit(self, ctx):
        """RETFIE has ended: pop `ctx` (the top), restore the IPL, take the next request or resume."""
        now = self.sched.now
        dt = now - self._slice_start                # _account(now): the ISR is on top
        if dt:
            self._slice_start = now
            ctx.busy += dt
        stack = self.stack
        stack.pop()
        src = ctx.source
        busy = ctx.busy
        src.service_total += busy
        if busy > src.service_max:
            src.service_max = busy
        tr = self.trace
        if tr is not None:
            tr.isr_exit(src)
        ipl = ctx.prev_ipl
        if ipl != self.ipl:                         # _set_ipl, inline
            self.ipl = ipl
            if tr is not None:
                tr.ipl(ipl)
        self.threshold = thr = 6 if (now < self._disi_until and ipl < 6) else ipl
        best = None
        for s in self._active:                      # _best_pending, inline
            if s.enabled and s.priority > thr:
                if best is None or s.priority > best.priority or (s.priority == best.priority and s.irq < best.irq):
                    best = s
        if best is not None:
            self._enter(best)
            return
        top = stack[-1]                             # _resume_top, inline
        st = top.state
        if st == IDLE_STATE:
            if len(stack) == 1:
                top.state = RUN
                self._run(top)
        elif st == PREEMPTED:
            top.state = COST
            top.end = end = now + top.remaining
            top.handle = self.sched._push(end, self._phase_cb[top.phase], PRIO_CPU)
        elif st == WAITING:
            if top.satisfied:
                top.satisfied = False
                top.state = RUN
                self._run(top)

    def _resume_top(self):
        stack = self.stack
        top = stack[-1]
        st = top.state
        if st == PREEMPTED:
            top.state = COST
            top.end = self.sched.now + top.remaining
            top.handle = self.sched._push(top.end, self._phase_cb[top.phase], PRIO_CPU)
        elif st == WAITING:
            if top.satisfied:
                top.satisfied = False
                top.state = RUN
                self._run(top)
        elif st == IDLE_STATE:
            if len(stack) == 1:
                top.state = RUN
                self._run(top)

    # -- time accounting ------------------------------------------------------------------------
    def _account(self, now):
        dt = now - self._slice_start
        if dt:
            self._slice_start = now
            stack = self.stack
            if not stack:
                self.idle_cycles += dt
                return
            top = stack[-1]
            if top.source is None:
                if top.state == IDLE_STATE or top.state == HALTED:
                    self.idle_cycles += dt
                else:
                    self.main_cycles += dt
            else:
                top.busy += dt

    def clear_stats(self):
        now = self.sched.now
        self._account(now)
        self.idle_cycles = 0
        self.main_cycles = 0
        self.max_nesting = 0
        self._stats_origin = now
        for ctx in self.stack:
            ctx.busy = 0
        for s in self.ic.sources.values():
            s.clear_stats()

    # -- IPL, DISI, NSTDIS -------------------------------------------------------------------------
    def _set_ipl(self, ipl):
        if ipl != self.ipl:
            self.ipl = ipl
            tr = self.trace
            if tr is not None:
                tr.ipl(ipl)
        self._update_threshold()

    def _update_threshold(self):
        ipl = self.ipl
        if self.sched.now < self._disi_until and ipl < 6:
            self.threshold = 6
        else:
            self.threshold = ipl

    def _set_disi(self, until):
        if self._disi_event is not None:
            self._disi_event.cancel()
            self._disi_event = None
        self._disi_until = until
        self._update_threshold()
        if until > self.sched.now:
            self._disi_event = self.sched.at(until, self._disi_end)
        elif self._best_pending() is not None:
            # DISICNT = 0 ends the DISI now: a request it masked is taken now, as at _disi_end
            self.interrupt_request()

    def _disi_end(self):
        self._disi_event = None
        self._update_threshold()
        if self._best_pending() is not None:
            self.interrupt_request()

    def set_ipl(self, ipl):
        """Firmware writes SR<7:5> (e.g. to make a critical section); lowering it lets requests in."""
        if not 0 <= ipl <= 7:
            raise ValueError(f"SR.IPL: expected 0..7, got {ipl}")
        if self.nstdis and len(self.stack) > 1:
            return  # DS70135 sec 5: with NSTDIS = 1 the IPL bits are read-only in an ISR
        self._set_ipl(ipl)
        if self._best_pending() is not None:
            self.interrupt_request()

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
