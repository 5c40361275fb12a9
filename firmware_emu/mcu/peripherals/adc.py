"""The 10-bit A/D converter (DS70135 sec 18; dsPIC30F FRM sec 17), CH0 sample/hold.

TAD = Tcy (ADCS + 1) / 2 (ADRC = 0) or the internal RC's TAD (ADRC = 1, `adrc_tad_s`); a
conversion takes 12 TAD; auto-sampling (SSRC = 111) lasts SAMC TAD. The input is evaluated at the
end of sampling (the sample-and-hold instant) and quantised as
code = clamp(floor(V x 1024 / Vref), 0, 1023) (docs/architecture.md, ADC row). After SMPI + 1
conversions ADIF is set and the buffer pointer returns to ADCBUF0 (or toggles halves, BUFM = 1).
With CSCNA = 1, CH0+ steps through the inputs selected in ADCSSL, lowest first, restarting at each
interrupt. Conversion start (SSRC): 000 clearing SAMP, 010 Timer3 period match, 011 PWM special
event, 111 internal counter (auto-convert); 001 (INT0) is not modelled.
One event per conversion, its end (auto-convert takes its sample when that event runs): a
conversion's place among the other events of its cycle is observable (a routine woken by another
peripheral at that cycle reads DONE and ADCBUFn as they stand), so a scan is not folded into one
event. What each conversion needs from ADCON1/2/3, ADCHS, ADCSSL and ADPCFG is kept as fields,
refreshed when one of them is written (`_config_changed`), so a conversion end reads no register.
"""
import math

from ..scheduler import PRIO_PERIPHERAL
from ..waits import Notified, notify_all

SSRC_MANUAL, SSRC_INT0, SSRC_TIMER3, SSRC_PWM, SSRC_AUTO = 0, 1, 2, 3, 7
N_INPUTS = 9   # AN0..AN8 on the dsPIC30F4011
CONVERSION_TAD = 12

OFF, IDLE, SAMPLING, CONVERTING = range(4)
BUFFERS = tuple(f"ADCBUF{i:X}" for i in range(16))


class ADCConfigError(ValueError):
    pass


class ADC:
    def __init__(self, sched, ic, sfr, fcy_hz, vref_volts=5.0, tad_min_s=83.33e-9, adrc_tad_s=1.5e-6):
        self.sched = sched
        self.ic = ic
        self.sfr = sfr
        self.fcy_hz = fcy_hz
        self.vref_volts = vref_volts
        self.tad_min_s = tad_min_s
        self.adrc_tad_s = adrc_tad_s
        self.src = ic["ADC"]
        self.trace = None
        self.pwm = None            # set by the MCU for the PWM special-event trigger
        self.inputs = [None] * N_INPUTS
        self._input_units = [None] * N_INPUTS
        self.conversions = 0
        self._waiters = []
        # DONE as firmware reads it (_read_adcon1: 0 while an auto-convert conversion runs, though
        # the stored bit still holds the previous conversion's 1)
        self.done = Notified(lambda: bool(self._read_adcon1() & 1), self._waiters)
        self._end_cb = self._conversion_end
        self._auto_end_cb = self._auto_end
        self._handle = None
        self._watching = True          # so the first _watch() call does its work
        self._auto_timing = {}         # ADCON3 -> (sampling cycles, conversion cycles), auto-convert
        self._scan_lists = {}          # ADCSSL -> the inputs it selects, lowest first
        self._adcon1_write_mask = sfr.specs["ADCON1"].write_mask
        sfr.own("ADCON1", read=self._read_adcon1, write=self._write_adcon1)
        sfr.own("ADCON2", write=self._write_plain("ADCON2"))
        sfr.own("ADCON3", write=self._write_plain("ADCON3"))
        sfr.own("ADCSSL", write=self._write_plain("ADCSSL"))
        sfr.own("ADCHS", write=self._write_plain("ADCHS"))
        sfr.own("ADPCFG", write=self._write_plain("ADPCFG"))
        self.reset()

    def attach(self, channel, volts, time_unit="s"):
        """Connect analog input ANx to `volts(t)`, t in seconds ("s") or cycles ("cycles")."""
        if not 0 <= channel < N_INPUTS:
            raise ValueError(f"ADC.attach: channel must be 0..{N_INPUTS - 1} (AN0..AN8), got {channel}")
        if time_unit not in ("s", "cycles"):
            raise ValueError(f"ADC.attach: time_unit must be 's' or 'cycles', got {time_unit!r}")
        if not callable(volts):
            raise TypeError(f"ADC.attach: volts must be a function of time, got {volts!r}")
        self.inputs[channel] = volts
        self._input_units[channel] = time_unit

    def reset(self):
        if self._handle is not None:
            self.sched.cancel(self._handle)
        self._handle = None
        self.state = OFF
        self._ptr = 0
        self._count = 0
        self._scan_i = 0
        self._alt_b = False
        self._half = 0
        self._pending = None
        self._auto_conv = None
        self._sample_start = 0
        self._watch(False, False)
        self._config_changed()

    def _config_changed(self):
        """Cache what a conversion needs from the configuration registers (their current values)."""
        values = self.sfr.values
        c1, c2, chs = values["ADCON1"], values["ADCON2"], values["ADCHS"]
        self._form = (c1 >> 8) & 3                  # FORM: 0 = integer
        self._per_interrupt = ((c2 >> 2) & 0xF) + 1  # SMPI + 1 conversions per ADIF
        self._bufm = c2 & 2                          # BUFM: two 8-word halves
        self._alts = c2 & 1                          # ALTS: MUX A and B alternate
        self._mux_a = chs & 0xF
        self._mux_b = (chs >> 8) & 0xF
        ssl = values["ADCSSL"] & 0x1FF
        if c2 & (1 << 10) and ssl:                   # CSCNA: scan ADCSSL, lowest first
            chans = self._scan_lists.get(ssl)
            if chans is None:
                chans = self._scan_lists[ssl] = tuple(i for i in range(N_INPUTS) if ssl >> i & 1)
            self._scan = chans
        else:
            self._scan = None
        self._digital = values["ADPCFG"]             # 1 = digital pin: converts as 0

    # -- registers ----------------------------------------------------------------------------
    def _write_plain(self, name):
        spec = self.sfr.specs[name]

        def write(v):
            if name == "ADCON2" and (v >> 8) & 3:
                raise ADCConfigError(f"ADCON2.CHPS={(v >> 8) & 3}: only CH0 (CHPS = 00) is modelled")
            self.sfr.poke(name, (v & spec.write_mask) | (self.sfr.values[name] & spec.readonly_mask))
            self._config_changed()
        return write

    def _write_adcon1(self, v):
        old = self.sfr.values["ADCON1"]
        ssrc = (v >> 5) & 7
        if v & 0x8000 and ssrc not in (SSRC_MANUAL, SSRC_TIMER3, SSRC_PWM, SSRC_AUTO):
            raise ADCConfigError(f"ADCON1.SSRC={ssrc:03b}: only 000, 010, 011 and 111 are modelled "
                                 f"(001 = INT0 trigger is not)")
        self.sfr.values["ADCON1"] = v & self._adcon1_write_mask
        self._form = (v >> 8) & 3                   # what _config_changed takes from ADCON1
        adon = bool(v & 0x8000)
        if not adon:
            if self._handle is not None:
                self.sched.cancel(self._handle)
                self._handle = None
            self._auto_conv = None
            self.state = OFF
            self._watch(False, False)
            return
        if self.state == OFF:
            self.state = IDLE
        self._watch(ssrc == SSRC_TIMER3, ssrc == SSRC_PWM)
        samp_old, samp_new = bool(old & 2), bool(v & 2)
        asam = bool(v & 4)
        if self.state == IDLE and (asam or samp_new):
            self._start_sampling()
        elif self.state == SAMPLING and samp_old and not samp_new and ssrc == SSRC_MANUAL:
            self._start_conversion()

    def _watch(self, timer3, pwm):
        # subscribe to the trigger sources SSRC selects (so they spend no events otherwise)
        if not (timer3 or pwm or self._watching):
            return                     # already subscribed to neither: nothing would change
        self._watching = timer3 or pwm
        t23 = getattr(self, "timer23", None)
        if t23 is not None:
            lst = t23.t3_match_listeners
            if timer3 and self._trigger not in lst:
                lst.append(self._trigger)
            elif not timer3 and self._trigger in lst:
                lst.remove(self._trigger)
        if self.pwm is not None:
            self.pwm.set_special_event_listener(self._trigger if pwm else None)

    # -- timing ------------------------------------------------------------------------------
    def tad_cycles(self):
        c3 = self.sfr.values["ADCON3"]
        if c3 & 0x80:
            return self.adrc_tad_s * self.fcy_hz
        return ((c3 & 0x3F) + 1) / 2

    def _check_tad(self, tad):
        tad_s = tad / self.fcy_hz
        if tad_s < self.tad_min_s * (1 - 1e-6):
            adcs = self.sfr.values["ADCON3"] & 0x3F
            raise ADCConfigError(f"ADCON3.ADCS={adcs} gives TAD = {tad_s * 1e9:.1f} ns, below the "
                                 f"{self.tad_min_s * 1e9:.2f} ns minimum (DS70135 sec 23, ADC timing)")

    def _start_sampling(self):
        now = self.sched.now
        self.state = SAMPLING
        self._sample_start = now
        values = self.sfr.values
        c1 = values["ADCON1"]
        values["ADCON1"] = c1 | 2          # SAMP = 1
        if (c1 >> 5) & 7 == SSRC_AUTO:
            c3 = values["ADCON3"]
            timing = self._auto_timing.get(c3)
            if timing is None:
                timing = self._auto_timing_of(c3)
            # One event per conversion: its end. The hold instant is known, and inputs are
            # functions of time, so the sample is taken (at that instant) when the event runs.
            self._auto_conv = conv = now + timing[0]
            self._handle = self.sched.push(conv + timing[1], self._auto_end_cb)

    def _auto_timing_of(self, c3):
        """(sampling, conversion) cycles of an auto-convert conversion under ADCON3 = c3, or the
        configuration error; cached per ADCON3 value (Fcy, ADRC TAD and the TAD minimum are fixed)."""
        samc = (c3 >> 8) & 0x1F
        if samc == 0:
            raise ADCConfigError("ADCON3.SAMC = 0 with auto-convert (SSRC = 111): at least 1 TAD of "
                                 "sampling is needed (DS70135 sec 18)")
        tad = self.tad_cycles()
        self._check_tad(tad)
        timing = self._auto_timing[c3] = (math.ceil(samc * tad), math.ceil(CONVERSION_TAD * tad))
        return timing

    def _auto_end(self):
        """End of an auto-convert conversion: its sample was held at `_auto_conv`."""
        ch = self._channel()
        code = self._sample(ch, self._auto_conv)
        self._auto_conv = None
        self._finish(ch, code)

    def _read_adcon1(self):
        v = self.sfr.values["ADCON1"]
        conv = self._auto_conv
        if conv is not None and self.sched.now >= conv:
            v &= ~3            # converting: SAMP = 0, DONE = 0
        return v

    def _trigger(self):
        if self.state == SAMPLING and self._auto_conv is None:
            self._start_conversion()

    def _channel(self):
        """The input CH0+ converts now: MUX B on every other sample with ALTS, else the scan's
        next input with CSCNA, else MUX A."""
        if self._alts and self._alt_b:
            return self._mux_b
        scan = self._scan
        if scan is not None:
            return scan[self._scan_i % len(scan)]
        return self._mux_a

    def _start_conversion(self):
        now = self.sched.now
        tad = self.tad_cycles()
        self._check_tad(tad)
        ch = self._channel()
        self._pending = (ch, self._sample(ch, now))
        self.state = CONVERTING
        self.sfr.poke("ADCON1", self.sfr.values["ADCON1"] & ~3)  # SAMP = 0; DONE clears as a conversion starts
        self._handle = self.sched.push(now + math.ceil(CONVERSION_TAD * tad), self._end_cb)

    def _sample(self, ch, cycle):
        fn = self.inputs[ch] if ch < N_INPUTS else None
        if fn is None or (self._digital >> ch) & 1:
            return 0   # unconnected, or the pin is configured digital
        v = fn(cycle / self.fcy_hz if self._input_units[ch] == "s" else cycle)
        code = math.floor(v * 1024 / self.vref_volts)
        return 0 if code < 0 else (1023 if code > 1023 else code)

    def _format(self, code):
        form = (self.sfr.values["ADCON1"] >> 8) & 3
        if form == 0:
            return code
        if form == 1:
            return (code - 512) & 0xFFFF
        if form == 2:
            return code << 6
        return ((code - 512) << 6) & 0xFFFF

    def _conversion_end(self):
        ch, code = self._pending
        self._pending = None
        self._finish(ch, code)

    def _finish(self, ch, code):
        """A conversion of input `ch` gave `code`: store it, count it, interrupt after SMPI + 1."""
        self._handle = None
        values = self.sfr.values
        bufm = self._bufm
        ptr = self._ptr
        values[BUFFERS[(8 * self._half if bufm else 0) + ptr]] = code if not self._form else self._format(code)
        self.conversions += 1
        if self.trace is not None:
            self.trace.periph("ADC", f"AN{ch}", code)
        self._ptr = ptr = ptr + 1
        self._count = count = self._count + 1
        self._scan_i += 1
        if self._alts:
            self._alt_b = not self._alt_b
        c1 = values["ADCON1"] | 1               # DONE
        interrupt = count >= self._per_interrupt
        if interrupt:
            self._count = 0
            self._ptr = 0
            self._scan_i = 0
            self._alt_b = False
            if bufm:                             # BUFM: fill the other half next; BUFS tells which
                self._half ^= 1
                c2 = values["ADCON2"]
                values["ADCON2"] = (c2 & ~0x80) | (0x80 if self._half else 0)
        elif ptr >= (8 if bufm else 16):
            self._ptr = 0
        values["ADCON1"] = c1
        self.state = IDLE
        if c1 & 4:                                # ASAM: sampling restarts at once
            self._start_sampling()
        if interrupt:
            self.ic.raise_flag(self.src)
        if self._waiters:
            notify_all(self._waiters)
