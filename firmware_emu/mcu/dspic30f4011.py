"""The dsPIC30F4011 assembled: clock, scheduler, SFRs, interrupt controller, CPU and peripherals.

    mcu = DsPIC30F4011()
    mcu.load(main, isrs={"T1": t1_isr})   # generator functions (closures over mcu)
    mcu.power_on()
    mcu.run_for(1.0)
    mcu.stats().to_dict()
"""
from .clock import Clock
from .cpu import CPU
from .interrupts import InterruptController
from .peripherals.adc import ADC
from .peripherals.gpio import GPIO
from .peripherals.i2c import I2C
from .peripherals.input_capture import InputCapture
from .peripherals.pwm import PWM
from .peripherals.timer import Timer1, Timer23
from .peripherals.uart import UART
from .reset import ResetController
from .scheduler import PRIO_PERIPHERAL, Scheduler
from .sfr import SFRFile
from .stats import MCUStats, SourceStats
from .trace.tracer import Tracer


class DsPIC30F4011:
    def __init__(self, clock=None, *, scheduler=None, entry_latency_cycles=4, retfie_cycles=3,
                 adc_vref_volts=5.0, adc_tad_min_s=83.33e-9, adc_adrc_tad_s=1.5e-6,
                 i2c_scl_extra_s=1 / 1_111_111, ic_capture_delay_cycles=0,
                 wdt_enabled=False, wdt_period_s=16.384, startup_delay_cycles=0):
        self.clock = clock or Clock()
        fcy = self.clock.fcy_hz
        self.fcy_hz = fcy
        self.sched = scheduler or Scheduler(fcy)
        if self.sched.fcy_hz != fcy:
            raise ValueError(f"scheduler.fcy_hz {self.sched.fcy_hz} differs from the clock's Fcy {fcy}")
        self.sfr = SFRFile()
        self.irq = InterruptController(self.sfr, self.sched)
        self.cpu = CPU(self.sched, self.irq, self.sfr, entry_latency_cycles, retfie_cycles)
        self.cpu.on_reset_instruction = lambda: self.reset("SWR")
        self.timer1 = Timer1(self.sched, self.irq, self.sfr)
        self.timer23 = Timer23(self.sched, self.irq, self.sfr)
        self.uart1 = UART(1, self.sched, self.irq, self.sfr, fcy)
        self.uart2 = UART(2, self.sched, self.irq, self.sfr, fcy)
        self.pwm = PWM(self.sched, self.irq, self.sfr)
        self.adc = ADC(self.sched, self.irq, self.sfr, fcy, adc_vref_volts, adc_tad_min_s, adc_adrc_tad_s)
        self.adc.timer23 = self.timer23
        self.adc.pwm = self.pwm
        self.ic1 = InputCapture(1, self.sched, self.irq, self.sfr, self.timer23, ic_capture_delay_cycles)
        self.i2c = I2C(self.sched, self.irq, self.sfr, fcy, i2c_scl_extra_s)
        self.gpio = GPIO(self.sched, self.sfr)
        self.resets = ResetController(self.sched, self.sfr, wdt_enabled, wdt_period_s, fcy)
        self.resets.on_timeout = lambda: self.reset("WDT")
        self.startup_delay_cycles = startup_delay_cycles
        self._peripherals = (self.timer1, self.timer23, self.uart1, self.uart2, self.pwm, self.adc,
                             self.ic1, self.i2c)
        self.trace = None
        self._main = None
        self._start_h = None
        self.powered = False

    # -- firmware ----------------------------------------------------------------------------------
    def load(self, main, isrs=None):
        """`main` and each ISR are zero-argument generator functions. ISRs survive resets (they
        live in flash); main restarts at every reset."""
        self._main = main
        for name, fn in (isrs or {}).items():
            self.attach_isr(name, fn)

    def attach_isr(self, source_name, isr):
        self.cpu.attach_isr(source_name, isr)

    # -- power and resets ---------------------------------------------------------------------------
    def power_on(self):
        self.powered = True
        self.reset("POR")

    def reset(self, cause="MCLR"):
        """Reset of `cause` ("POR", "BOR", "SWR", "WDT", "MCLR") now."""
        if self.trace is not None:
            self.trace.reset(cause)
        rcon_before = self.sfr.values["RCON"]
        self.cpu.halt()
        for u in (self.uart1, self.uart2):
            u._abort_tx()
        self.sfr.reset()
        self.irq.reset()
        for p in self._peripherals:
            p.reset()
        self.adc._watch(False, False)
        for port in self.gpio.masks:
            self.gpio._changed(port)
        self.resets.record(cause, rcon_before)
        self.resets.rearm_wdt()
        if self._start_h is not None:
            self._start_h.cancel()
        if self.startup_delay_cycles:
            self._start_h = self.sched.after(self.startup_delay_cycles, self._start_main, PRIO_PERIPHERAL)
        else:
            self._start_main()

    def _start_main(self):
        self._start_h = None
        self.cpu.start(self._main)

    def software_reset(self):
        """The RESET instruction, issued from outside a routine (inside one, `yield RESET`)."""
        self.reset("SWR")

    def mclr(self):
        self.reset("MCLR")

    def clrwdt(self):
        """The CLRWDT instruction."""
        self.resets.rearm_wdt()

    # -- time -----------------------------------------------------------------------------------------
    @property
    def now(self):
        return self.sched.now

    def run_until(self, cycle):
        self.sched.run_until(cycle)

    def run_for(self, seconds):
        self.sched.run_for(seconds)

    # -- traces ---------------------------------------------------------------------------------------
    def trace_to(self, path, pwm_edges=False):
        """Start streaming the event trace to `path` (see trace/tracer.py)."""
        tr = Tracer(path, self.sched, self.fcy_hz)
        self._set_trace(tr)
        self.pwm.emit_edges = pwm_edges
        self.pwm._reschedule()
        return tr

    def stop_trace(self):
        if self.trace is not None:
            self.trace.close()
        self._set_trace(None)
        self.pwm.emit_edges = False
        self.pwm._reschedule()

    def _set_trace(self, tr):
        self.trace = tr
        self.irq.trace = tr
        self.cpu.trace = tr
        for p in (*self._peripherals, self.gpio):
            p.trace = tr

    # -- statistics -----------------------------------------------------------------------------------
    def clear_stats(self):
        self.cpu.clear_stats()

    def stats(self) -> MCUStats:
        cpu = self.cpu
        now = self.sched.now
        idle, main, busy_now = cpu.accounting()
        elapsed = now - cpu._stats_origin
        inflight = {}
        for ctx, busy in busy_now.items():
            inflight[ctx.source.name] = inflight.get(ctx.source.name, 0) + busy
        sources = {}
        for s in sorted(self.irq.sources.values(), key=lambda s: s.irq):
            if not (s.count or s.isr is not None or s.missed):
                continue
            lat = s.latency
            busy = s.service_total + inflight.get(s.name, 0)
            sources[s.name] = SourceStats(
                name=s.name, irq=s.irq, count=s.count,
                latency_min_cycles=lat.min, latency_mean_cycles=lat.mean,
                latency_p99_cycles=lat.percentile(99), latency_max_cycles=lat.max,
                service_cycles_total=busy, service_cycles_max=s.service_max,
                max_nesting=s.max_nesting, missed=s.missed,
                cpu_load=busy / elapsed if elapsed else 0.0)
        return MCUStats(elapsed_cycles=elapsed, fcy_hz=self.fcy_hz, idle_cycles=idle,
                        main_cycles=main,
                        cpu_load=1 - idle / elapsed if elapsed else 0.0,
                        idle_share=idle / elapsed if elapsed else 0.0,
                        max_nesting=cpu.max_nesting, sources=sources)
