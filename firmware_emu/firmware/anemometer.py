"""The anemometer: Input Capture 1 on Timer3 rising edges, and T3's 1 s "no pulse" time-out
(thesis 4.1.1, 4.1.4, fig 4.2).

Timer3 runs at Fcy / 256 = 28.8 kHz with PR3 = 28799, so it matches 1 s after it was last
cleared. IC1 (ICM = 011, ICTMR = 0) copies TMR3 into its FIFO at each rising edge; the IC1 ISR
takes that value as the pulse period in Timer3 ticks and clears TMR3, as the thesis does. If no
edge comes for 1 s, Timer3 matches and the T3 ISR sets the period to 0 (= wind 0, table 4.1).

Two details the thesis's flow chart leaves open, decided here:
- The first edge after start-up or after a time-out has no previous edge to measure from: it
  only clears TMR3 (the "reference" edge); the period is reported from the second edge on.
- TMR3 is cleared a few cycles after the edge (the ISR's entry latency and first instructions,
  here 4 + 8 cycles at level 7), so each measured period is short by that much: by at most one
  28.8 kHz tick (256 cycles), a bias of -35 us.
"""
from . import costs as C
from .isr import isr

PR3_1S = 28799             # (PR3 + 1) x 256 / Fcy = 1 s at Fcy = 7.3728 MHz
IC1CON_RISING_TMR3 = 0x0003


class Anemometer:
    def __init__(self, fw):
        self.fw = fw
        self.sfr = fw.hal.sfr
        self.init_ram()

    def init_ram(self):
        self.period_ticks = 0
        self.have_reference = False
        self.pulses = 0
        self.timeouts = 0

    def configure(self):
        self.sfr.write("IC1CON", IC1CON_RISING_TMR3)
        yield C.SFR_WRITE

    @isr("IC1", prologue=C.SMALL_ISR_PROLOGUE)
    def ic1_isr(self):
        sfr = self.sfr
        captured = sfr.read("IC1BUF")
        sfr.write("TMR3", 0)                    # the thesis: clear the 1 s timer at each pulse
        while sfr.read("IC1CON") & 0x08:        # ICBNE: older captures (a late ISR) are stale
            captured = sfr.read("IC1BUF")
        self.pulses += 1
        if self.have_reference:
            self.period_ticks = captured
        self.have_reference = True
        yield C.IC1_CAPTURE + C.SMALL_ISR_EPILOGUE

    @isr("T3", prologue=C.SMALL_ISR_PROLOGUE)
    def t3_isr(self):
        self.period_ticks = 0                   # no pulse for 1 s: wind 0 (fig 4.2)
        self.have_reference = False
        self.timeouts += 1
        yield C.T3_TIMEOUT + C.SMALL_ISR_EPILOGUE
