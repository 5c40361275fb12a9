"""The two ESC outputs and direction relays, and the PWM ISR's motor-command watchdog.

PWM (DS70135 sec 15): free-running edge-aligned, 1:16 prescale, PTPER = 9215, so
TPWM = Tcy x (PTPER + 1) x 16 = 20 ms, 50 Hz (thesis 4.1.3; eq 4.1 without its misprint).
PWM1H drives ESC 1 and PWM2H ESC 2 in independent mode (PMOD1, PMOD2); the L outputs are GPIO.
1:16 is the finest prescale at which 50 Hz fits PTPER's 15 bits: the duty compare runs on
PTMR counts of 16 Tcy = 2.17 us, so the 1..2 ms ESC range has 461 steps (1:64 would give 115).

A command of p per mille (-1000..1000) sets the pulse to 1 ms + |p| / 1000 ms and the motor's
relay to the sign (1 = reverse):  counts = STOP + |p| x STOP / 1000,  PDCx = 2 x counts
(PDCx<15:1> is compared with PTMR when the prescale is not 1:1). STOP = 461 counts = 1.0004 ms.
A PDCx write takes effect at the next period boundary (UDIS = 0), i.e. the next ESC frame.

The watchdog: the PWM interrupt (one per frame, 20 ms) counts frames since the last valid
MOTORS packet; at motor_timeout_ms it writes the stop pulse to both ESCs and sets the status bit
`motor_timeout`; a valid MOTORS packet clears it. At start-up the motors are stopped and the
time-out is active until the first command.
"""
from .. import board
from . import costs as C
from .isr import isr

PTPER_50HZ = 9215
PTCON_RUN = 0x8008         # PTEN, PTCKPS = 10 (1:16), PTOPS = 1:1, PTMOD = 00 (free running)
PWMCON1_ESC = (1 << 4) | (1 << 5) | (1 << 8) | (1 << 9)   # PEN1H, PEN2H; PMOD1, PMOD2 independent
PWM_COUNT_CYCLES = 16
STOP_COUNTS = 461          # 1 ms = 460.8 counts of 16 Tcy at 7.3728 MHz, rounded up
FRAME_MS = 20

_RELAYS = {1: board.RELAY_MOTOR1, 2: board.RELAY_MOTOR2}


def pdc_for_permille(permille: int) -> int:
    """PDCx for a command (C integer arithmetic: the division truncates)."""
    p = -permille if permille < 0 else permille
    return 2 * (STOP_COUNTS + p * STOP_COUNTS // 1000)


class Motors:
    def __init__(self, fw):
        self.fw = fw
        self.sfr = fw.hal.sfr
        self.timeout_frames = -(-fw.params.motor_timeout_ms // FRAME_MS)   # ceil
        self._relay_bits = {}
        for m, pin in _RELAYS.items():
            self._relay_bits[m] = (f"LAT{pin[1]}", 1 << int(pin[2:]))
        self.init_ram()

    def init_ram(self):
        self.applied = [0, 0, 0]           # per mille as applied, index 1..2
        self.frames_since_command = 0
        self.timed_out = True              # no command yet
        self.timeouts = 0
        self.commands_applied = 0

    def configure(self):
        s = self.sfr
        s.write("PTCON", 0x0000)
        s.write("PTPER", PTPER_50HZ)
        s.write("PWMCON1", PWMCON1_ESC)
        s.write("PWMCON2", 0x0000)           # postscale 1:1, buffered (boundary) updates
        s.write("PDC1", pdc_for_permille(0))
        s.write("PDC2", pdc_for_permille(0))
        s.write("PTCON", PTCON_RUN)
        yield 7 * C.SFR_WRITE

    # -- applied from U1RX ---------------------------------------------------------------------
    def apply(self, m1_permille, m2_permille):
        """Generator: a valid MOTORS packet. The frame counter is reset first, so a PWM interrupt
        between the two PDC writes cannot take the new command for a stale one."""
        self.frames_since_command = 0
        self.timed_out = False
        self._set(1, m1_permille)
        self._set(2, m2_permille)
        self.commands_applied += 1
        yield C.MOTOR_APPLY

    def _set(self, m, permille):
        reg, bit = self._relay_bits[m]
        lat = self.sfr.read(reg)
        self.sfr.write(reg, (lat | bit) if permille < 0 else (lat & ~bit))
        self.sfr.write(f"PDC{m}", pdc_for_permille(permille))
        self.applied[m] = permille

    # -- the PWM ISR (thesis: clear the flag for the next pulse) -----------------------------------
    @isr("PWM", prologue=C.SMALL_ISR_PROLOGUE)
    def pwm_isr(self):
        self.frames_since_command += 1
        if self.frames_since_command >= self.timeout_frames and not self.timed_out:
            self.timed_out = True
            self.timeouts += 1
            self._set(1, 0)
            self._set(2, 0)
            yield C.PWM_TIMEOUT_STOP
        if self.frames_since_command > 0xFFFF:
            self.frames_since_command = self.timeout_frames    # 16-bit counter: saturate
        yield C.PWM_FRAME + C.SMALL_ISR_EPILOGUE
