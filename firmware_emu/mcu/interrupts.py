"""The interrupt controller: per source a flag (IFSx), an enable (IECx) and a 3-bit priority (IPCx).

Flags, enables and priorities live on `Source` objects (the hot path touches attributes, not
registers); IFS0..2, IEC0..2 and IPC0..11 are views of them with the data sheet's layout
(see irq_table.py). A flag raised on an enabled source whose priority beats the CPU's current
threshold is a request the CPU arbitrates at once (DS70135 sec 5).
"""
from bisect import insort
from functools import partial
from operator import attrgetter

from .irq_table import IRQS, bit_prefix, enable_location, flag_location, priority_location
from .stats import LatencyHistogram


_rank = attrgetter("rank")


class Source:
    __slots__ = ("name", "irq", "flag", "enabled", "priority", "flag_cycle", "isr", "count", "missed",
                 "latency", "service_total", "service_max", "max_nesting", "waiters", "owner_hook",
                 "trace_id", "rank", "ctx")

    def __init__(self, name, irq):
        self.name = name
        self.irq = irq
        self.isr = None
        self.trace_id = 0
        self.owner_hook = None  # peripheral told when firmware clears the flag or enables the source
        self.ctx = None         # the CPU's context for this ISR while it is not in service
        self.reset()
        self.clear_stats()

    def reset(self):
        self.flag = 0
        self.enabled = 0
        self.priority = 4  # DS70135 sec 5: IPCx fields reset to 100
        self.rank = (7 - 4) << 6 | self.irq   # arbitration order: priority, then natural order
        self.flag_cycle = 0
        self.waiters = []

    def clear_stats(self):
        self.count = 0
        self.missed = 0
        self.latency = LatencyHistogram()
        self.service_total = 0
        self.service_max = 0
        self.max_nesting = 0

    @property
    def flag_set(self):
        """Wait object: busy-wait until this source's flag reads 1 (`while (!IFS0bits.T1IF);`)."""
        return FlagWait(self)

    def __repr__(self):
        return f"<Source {self.name} irq={self.irq} IF={self.flag} IE={self.enabled} IP={self.priority}>"


class FlagWait:
    __slots__ = ("source",)

    def __init__(self, source):
        self.source = source

    def _arm(self, cpu, ctx):
        src = self.source
        if src.flag:
            return True
        src.waiters.append(lambda: cpu.wake(ctx))
        return False


class InterruptController:
    def __init__(self, sfr, scheduler):
        self.sched = scheduler
        self.sfr = sfr
        self.cpu = None        # set by the CPU
        self.trace = None
        self.sources = {name: Source(name, irq) for name, irq in IRQS.items()}
        self.by_irq = {s.irq: s for s in self.sources.values()}
        # the sources requesting an interrupt: flag, enable and priority > 0 all set (few at a
        # time), in the order the CPU takes them: highest priority first, then lowest IRQ number
        # (natural order). Every change of the three keeps this list exact; the CPU takes
        # requests[0] when its priority beats the threshold.
        self.requests = []
        self._flag_regs = {f"IFS{i}": [] for i in range(3)}
        self._enable_regs = {f"IEC{i}": [] for i in range(3)}
        self._prio_regs = {f"IPC{i}": [] for i in range(12)}
        for s in self.sources.values():
            reg, bit = flag_location(s.irq)
            self._flag_regs[reg].append((bit, s))
            reg, bit = enable_location(s.irq)
            self._enable_regs[reg].append((bit, s))
            reg, shift = priority_location(s.irq)
            self._prio_regs[reg].append((shift, s))
        self._bitnames = {}
        for s in self.sources.values():
            p = bit_prefix(s.name)
            self._bitnames[p + "IF"] = ("flag", s)
            self._bitnames[p + "IE"] = ("enable", s)
            self._bitnames[p + "IP"] = ("priority", s)
        for reg, items in self._flag_regs.items():
            sfr.own(reg, read=self._reader(reg, "flag"), write=self._writer(reg, "flag"),
                    field_write=self._field_writer,
                    field_setters={bit_prefix(s.name) + "IF": partial(self.set_flag, s) for _, s in items})
        for reg, items in self._enable_regs.items():
            sfr.own(reg, read=self._reader(reg, "enable"), write=self._writer(reg, "enable"),
                    field_write=self._field_writer,
                    field_setters={bit_prefix(s.name) + "IE": partial(self.set_enable, s) for _, s in items})
        for reg, items in self._prio_regs.items():
            sfr.own(reg, read=self._reader(reg, "priority"), write=self._writer(reg, "priority"),
                    field_write=self._field_writer,
                    field_setters={bit_prefix(s.name) + "IP": partial(self.set_priority, s) for _, s in items})

    def __getitem__(self, name) -> Source:
        try:
            return self.sources[name]
        except KeyError:
            raise KeyError(f"no interrupt source {name!r}; sources: {', '.join(self.sources)}") from None

    def reset(self):
        for s in self.sources.values():
            s.reset()
        self.requests.clear()

    # -- hot path ---------------------------------------------------------------------------
    def raise_flag(self, src):
        """Hardware sets a source's flag (a timer match, a received byte, ...)."""
        if src.flag:
            src.missed += 1
            if self.trace is not None:
                self.trace.missed(src)
            return
        src.flag = 1
        src.flag_cycle = self.sched.now
        if src.enabled and src.priority:
            insort(self.requests, src, key=_rank)
        if self.trace is not None:
            self.trace.flag(src, 1)
        if src.waiters:
            waiters = src.waiters
            src.waiters = []
            for w in waiters:
                w()
        if src.enabled and src.priority:
            self.cpu.request(src)

    def clear_flag(self, src):
        if src.flag:
            src.flag = 0
            if src.enabled and src.priority:
                self.requests.remove(src)
            if self.trace is not None:
                self.trace.flag(src, 0)
            if src.owner_hook is not None:
                src.owner_hook()

    def set_flag(self, src, value):
        """Firmware writes the flag bit (IFS0bits.T1IF = value): 1 requests like hardware."""
        if value != src.flag:
            if value:
                self.raise_flag(src)
            else:
                self.clear_flag(src)

    def set_enable(self, src, value):
        value = 1 if value else 0
        if value != src.enabled:
            src.enabled = value
            if src.flag and src.priority:
                if value:
                    insort(self.requests, src, key=_rank)
                else:
                    self.requests.remove(src)
            if src.owner_hook is not None:
                src.owner_hook()
            if value and src.flag and src.priority:
                self.cpu.request(src)

    def set_priority(self, src, value):
        old = src.priority
        if value != old:
            src.priority = value
            src.rank = (7 - value) << 6 | src.irq
            if src.flag and src.enabled:
                if old:
                    self.requests.remove(src)
                if value:
                    insort(self.requests, src, key=_rank)
                    self.cpu.request(src)

    # -- register views --------------------------------------------------------------------
    def _reader(self, reg, kind):
        if kind == "priority":
            items = self._prio_regs[reg]

            def read():
                v = 0
                for shift, s in items:
                    v |= s.priority << shift
                return v
        else:
            items = self._flag_regs[reg] if kind == "flag" else self._enable_regs[reg]
            attr = "flag" if kind == "flag" else "enabled"

            def read():
                v = 0
                for bit, s in items:
                    if getattr(s, attr):
                        v |= 1 << bit
                return v
        return read

    def _writer(self, reg, kind):
        if kind == "priority":
            items = self._prio_regs[reg]

            def write(value):
                for shift, s in items:
                    self.set_priority(s, (value >> shift) & 7)
        elif kind == "flag":
            items = self._flag_regs[reg]

            def write(value):
                for bit, s in items:
                    self.set_flag(s, (value >> bit) & 1)
        else:
            items = self._enable_regs[reg]

            def write(value):
                for bit, s in items:
                    self.set_enable(s, (value >> bit) & 1)
        return write

    def _field_writer(self, field, f, value):
        kind, s = self._bitnames[field]
        if kind == "flag":
            self.set_flag(s, value)
        elif kind == "enable":
            self.set_enable(s, value)
        else:
            self.set_priority(s, value)
