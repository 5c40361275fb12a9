"""The gondola runs these tests share (the airship_rig fixture flies each once per session)."""
from firmware_emu.bench.kernel.taps import STREAMS

# checkout, 3 s: boot, the compass reads, GPS epochs at 4 Hz from 0.55 s (time to first fix 0.5 s),
# the HEARTBEATs at 1 s and 2 s, the IMU packets at 50 Hz, ESC pulses
CHECKOUT = dict(scenario="checkout", duration_s=3.0, taps=STREAMS, trace=True, vcd=True, timeline=True,
                overrides=("gps.time_to_first_fix_s=0.5",))
