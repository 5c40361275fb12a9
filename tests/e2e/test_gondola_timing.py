"""Timing checks of the gondola firmware through the airship_rig fixture, as a firmware engineer
writes them in their own repository (docs/testing.md quotes this file whole as its worked
examples; tests/firmware_emu/testing/test_plugin.py checks that the two agree)."""
from protocol import link

from firmware_emu.testing import (assert_bytes, assert_delay, assert_latency, assert_no_overrun,
                                  assert_period)

FCY = 7_372_800                        # Fcy: 7.3728 MHz crystal, PLL x4, Fosc / 4
T1_PERIOD_CYCLES = 147_456             # 20 ms: PR1 = 2303 at 1:64, (PR1 + 1) x 64 cycles
GPS_BYTE_CYCLES = 10 * FCY // 57_600   # 1280: one 8N1 frame at 57600 baud

# one flight shared by the tests below (the fixture flies each set of arguments once)
CHECKOUT = dict(duration_s=3.0, trace=True, taps=["radio-up"],
                overrides=["gps.time_to_first_fix_s=0.5"])     # GPS bursts from 0.55 s


def test_t1_ticks_every_20_ms_to_the_cycle(airship_rig):
    run = airship_rig("checkout", **CHECKOUT)
    t1 = run.trace.irq("T1")
    assert t1.count >= 149
    assert_period(t1, T1_PERIOD_CYCLES, tol_cycles=0)      # the timer: no drift, no jitter


def test_the_gps_isr_keeps_up_with_the_burst(airship_rig):
    run = airship_rig("checkout", **CHECKOUT)
    t = run.trace
    bursts = t.line("U2RX").bursts()            # each epoch's messages, back to back at 57600
    u2rx = t.irq("U2RX").during(bursts)         # the ISR runs for the bytes of those bursts
    assert len(bursts) >= 9 and u2rx.count > 1000
    # served before the next byte lands (so the 4-word FIFO never holds two), and almost always
    # at once: higher-priority ISRs (T1, T2, ADC, PWM, IC1) are what can hold it off
    assert_latency(u2rx, max_cycles=GPS_BYTE_CYCLES)
    assert_latency(u2rx, max_cycles=50, percentile=99)


def test_no_uart_overrun_at_57600(airship_rig):
    run = airship_rig("checkout", **CHECKOUT)
    t = run.trace
    assert_no_overrun(t, "UART2")
    cycles, depth = t.fifo("UART2", "RX")
    assert depth.max() <= 1                     # 4 words deep; the ISR empties each one
    assert run.summary["overruns"]["uart2_oerr"] == 0


MOTOR_TIMEOUT_SCENARIO = """
name = "motor-timeout"
description = "MOTORS at 10 Hz from 0.5 s to 1.2 s, then silence: the firmware must stop the motors."
duration_s = 2.5
seed = 1
[airship]
ballast_kg = 2.25
[tether]
length_m = 20.0
[wind]
model = "constant"
speed_mps = 1.0
from_deg = 0.0
[[script]]
at_s = 0.5
command = "MOTORS"
fields = { motor1_permille = 400, motor2_permille = -400 }
until_s = 1.2
"""
MOTOR_TIMEOUT_S = 0.5                   # gondola.motor_timeout_ms, the firmware's default
ESC_FRAME_S = 0.020                     # a PDCx write takes effect at the next 20 ms frame
STOP_PULSE_CYCLES = 7376                # 1.0004 ms: 461 PWM counts of 16 Tcy (firmware/motors.py)


def test_the_motors_stop_within_500_ms_of_the_last_command(airship_rig, tmp_path_factory):
    scenario = tmp_path_factory.mktemp("scenarios") / "motor-timeout.toml"
    scenario.write_text(MOTOR_TIMEOUT_SCENARIO)
    run = airship_rig(scenario, trace=True, taps=["radio-up"])
    t = run.trace
    last = [p for p in run.taps["radio-up"].packets if p.name == "MOTORS"][-1]
    line = t.line("U1RX")                       # the same bytes, with their timing
    received = line.end_cycles[last.offset + len(last.raw) - 1]    # its last stop bit
    # the firmware gives up at its time-out: motor 2's reverse relay (RF1) is released ...
    relay = t.pin("RF1")
    assert_delay(received, relay.falls[-1], fcy_hz=t.fcy_hz, max_s=MOTOR_TIMEOUT_S,
                 what="relay release after the last MOTORS")
    # ... and the ESC sees the 1 ms stop pulse from the next frame on
    rises, widths = t.pin("PWM1H").pulses()
    stop = rises[(rises > received) & (widths == STOP_PULSE_CYCLES)][0]
    assert_delay(received, stop, fcy_hz=t.fcy_hz, max_s=MOTOR_TIMEOUT_S + ESC_FRAME_S,
                 what="ESC stop pulse after the last MOTORS")


def test_the_heartbeat_reaches_the_gondola_byte_for_byte(airship_rig):
    run = airship_rig("checkout", **CHECKOUT)
    heartbeat = run.taps["radio-up"].packets[0]          # the scripted peer's, at 1.0 s
    line = run.trace.line("U1RX")
    on_wire = line.data[heartbeat.offset:heartbeat.offset + len(heartbeat.raw)]
    assert_bytes(on_wire, link.encode("HEARTBEAT", gs_time_ms=1000, seq=0), what="U1RX HEARTBEAT")
    start = line.start_cycles[heartbeat.offset]
    assert_delay(round(1.0 * FCY), start, fcy_hz=FCY, min_s=0.005, max_s=0.005,
                 what="HEARTBEAT's first start bit after 1 s")     # the radio's 5 ms latency
