"""The analog sensors: T2 starts a 5-channel ADC scan every 5 ms; the ADC ISR adds the results
to per-channel sums; T1 takes the sums every 20 ms and sends their mean (thesis 4.1.1, 4.1.6).

ADC set-up (DS70135 sec 18): AN0..AN4 analog (ADPCFG), CH0 scans ADCSSL = AN0..AN4 (CSCNA),
auto-convert (SSRC = 111) after SAMC = 20 TAD of sampling, TAD = 8 Tcy = 1.085 us (ADCS = 15),
SMPI = 4: ADIF after the 5th conversion, results in ADCBUF0..4 in channel order. One scan takes
5 x (20 + 12) TAD = 174 us. The 21.7 us of sampling lets the sensors' output impedance charge the
4.4 pF hold capacitor and covers the converter's start-up after ADON.

T2 starts a scan by setting ADON and ASAM; the ADC ISR clears ADON. (Clearing only ASAM would let
the sample auto-sampling has already begun convert into ADCBUF0 and count towards the next
interrupt, so the next scan's AN0 would be 5 ms old: docs/mcu.md, "Behaviours worth knowing".)

Timer2 is started with TMR2 = (PR2 + 1) / 2, so its matches fall half-way between T1's, at
2.5, 7.5, 12.5 and 17.5 ms into each T1 period: each IMU packet averages four scans centred on
the 20 ms it reports, and T2 never competes with T1 for the same cycle.
"""
from .. import board
from . import costs as C
from .isr import isr

N_CHANNELS = len(board.ADC_CHANNELS)
SCANS_PER_TICK = 4
ADCS = 15                  # TAD = Tcy (ADCS + 1) / 2 = 8 Tcy
SAMC_TAD = 20
ADCON1_IDLE = 0x00E0       # FORM = 00 (integer), SSRC = 111 (auto-convert), ASAM = 0, ADON = 0
ADCON1_SCAN = 0x80E4       # ... with ADON = 1 and ASAM = 1: sample AN0, convert, next channel
ADCON2_SCAN = (1 << 10) | ((N_CHANNELS - 1) << 2)   # CSCNA, SMPI = 4; VCFG = AVdd/AVss
ADCON3_TIMING = (SAMC_TAD << 8) | ADCS
BUFFERS = tuple(f"ADCBUF{i:X}" for i in range(N_CHANNELS))


class AnalogInputs:
    def __init__(self, fw):
        self.fw = fw
        self.hal = fw.hal
        self.sfr = fw.hal.sfr
        self.init_ram()

    def init_ram(self):
        self.sums = [0] * N_CHANNELS       # 32-bit accumulators (C: unsigned long)
        self.scans = 0
        self.average = [0] * N_CHANNELS    # the last averages sent
        self.last_scan_count = 0

    def configure(self):
        """Start-up register writes (generator)."""
        s = self.sfr
        s.write("ADPCFG", 0x01FF & ~board.ADC_ANALOG_PCFG)   # 0 = analog: AN0..AN4
        s.write("ADCHS", 0x0000)          # CH0 negative input = VREF- (AVss)
        s.write("ADCSSL", board.ADC_SCAN_MASK)
        s.write("ADCON3", ADCON3_TIMING)
        s.write("ADCON2", ADCON2_SCAN)
        s.write("ADCON1", ADCON1_IDLE)
        yield 6 * C.SFR_WRITE

    # -- ISRs ------------------------------------------------------------------------------------
    @isr("T2", prologue=C.SMALL_ISR_PROLOGUE)
    def t2_isr(self):
        self.sfr.write("ADCON1", ADCON1_SCAN)
        yield C.T2_START_SCAN + C.SMALL_ISR_EPILOGUE

    @isr("ADC", prologue=C.ISR_PROLOGUE)
    def adc_isr(self):
        sfr = self.sfr
        sfr.write("ADCON1", ADCON1_IDLE)   # ADON = 0: end of this scan
        yield C.SFR_WRITE
        sums = self.sums
        values = sfr.values                # ADCBUFn are plain result registers
        for i, name in enumerate(BUFFERS):
            sums[i] += values[name]
        yield C.ADC_PER_CHANNEL * N_CHANNELS
        self.scans += 1
        yield C.ADC_BOOKKEEPING + C.ISR_EPILOGUE

    # -- for T1 ----------------------------------------------------------------------------------
    def take_averages(self):
        """Generator run inside T1: take and clear the sums under DISI (the ADC ISR, level 6,
        must not add a scan half-way), then average them. Returns (averages, scans)."""
        self.hal.disi(C.T1_ADC_SNAPSHOT)   # DISI #24: masks levels 1..6 while the sums are copied
        sums, n = self.sums, self.scans
        self.sums = [0] * N_CHANNELS
        self.scans = 0
        yield C.T1_ADC_SNAPSHOT
        if n == SCANS_PER_TICK:
            self.average = [v >> 2 for v in sums]
            yield C.T1_AVERAGE_SHIFT * N_CHANNELS
        elif n:
            self.average = [v // n for v in sums]
            yield C.T1_AVERAGE_DIVIDE * N_CHANNELS
        self.last_scan_count = n
        return self.average, n
