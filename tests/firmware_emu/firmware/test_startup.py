"""Start-up: every peripheral configured through its registers as the thesis's C does, the
compass's RAM write, the priorities of table 4.2, and the first IMU packet 20 ms after
configuration."""
import pytest

from firmware_emu.firmware import PRIORITIES, FirmwareParams
from firmware_emu.firmware.priorities import THESIS_TABLE_4_2
from protocol.link import RESET_CAUSES, STATUS_JUST_RESET, STATUS_MOTOR_TIMEOUT, encode

from .rig import FCY, T1_CYCLES, Rig, ms

# First IMU byte after the T1 match: PWM/T1 entry (4), T1's work up to the ring commit
# (~470 cycles), RETFIE (3) and the U1TX entry (4) and first write: stated bound 100 us.
FIRST_PACKET_LATENCY_BOUND_CYCLES = ms(0.1)


@pytest.fixture(scope="module")
def booted():
    rig = Rig().power_on()
    rig.run_for(0.05)
    return rig


def test_timers_are_configured_for_20ms_5ms_and_1s(booted):
    s, mcu = booted.mcu.sfr, booted.mcu
    assert (s.read("PR1"), s.T1CON.TCKPS, s.T1CON.TON) == (2303, 2, 1)
    assert (s.read("PR2"), s.T2CON.TCKPS, s.T2CON.TON) == (4607, 1, 1)
    assert (s.read("PR3"), s.T3CON.TCKPS, s.T3CON.TON) == (28799, 3, 1)
    # periods exactly (PR + 1) x prescale cycles (DS70135 sec 9.1)
    assert mcu.timer1.counter.period_cycles == T1_CYCLES
    assert mcu.timer23.t2.period_cycles == T1_CYCLES // 4
    assert mcu.timer23.t3.period_cycles == FCY


def test_uarts_run_at_115200_and_57600(booted):
    s, mcu = booted.mcu.sfr, booted.mcu
    assert (s.read("U1BRG"), s.read("U2BRG")) == (3, 7)
    assert mcu.uart1.baud == 115200 and mcu.uart2.baud == 57600   # exact at 7.3728 MHz
    assert s.U1MODE.UARTEN == 1 and s.U1MODE.ALTIO == 1         # I2C owns RF2/RF3
    assert s.U1STA.UTXEN == 1 and s.U1STA.UTXISEL == 1 and s.U1STA.URXISEL == 0
    assert s.U2MODE.UARTEN == 1 and s.U2STA.URXISEL == 0


def test_adc_scans_five_channels_and_interrupts_after_the_fifth(booted):
    s = booted.mcu.sfr
    assert s.read("ADCSSL") == 0x001F
    assert s.read("ADPCFG") & 0x1F == 0                 # AN0..AN4 analog
    assert s.ADCON2.CSCNA == 1 and s.ADCON2.SMPI == 4   # interrupt after 5 conversions
    assert s.ADCON1.SSRC == 0b111 and s.ADCON1.FORM == 0
    assert booted.mcu.adc.tad_cycles() * booted.mcu.fcy_hz / FCY == 8


def test_pwm_is_50hz_and_starts_with_stop_pulses(booted):
    mcu = booted.mcu
    assert mcu.pwm.period_cycles == T1_CYCLES           # 20 ms exactly
    for ch in (1, 2):
        width_ms = mcu.pwm.pulse_width_cycles(ch) * 1000 / FCY
        assert width_ms == pytest.approx(1.0, abs=0.001)  # the ESC's stop band is +-5 % of 1 ms
    assert mcu.sfr.PWMCON1.PEN1H == 1 and mcu.sfr.PWMCON1.PEN2H == 1


def test_input_capture_on_timer3_rising_edges_and_i2c_at_100khz(booted):
    s, mcu = booted.mcu.sfr, booted.mcu
    assert s.IC1CON.ICM == 0b011 and s.IC1CON.ICTMR == 0
    assert s.read("I2CBRG") == 66 and s.I2CCON.I2CEN == 1
    assert mcu.i2c.scl_hz() == pytest.approx(100_000, rel=0.005)


def test_priorities_keep_the_order_of_table_4_2(booted):
    irq = booted.mcu.irq
    levels = [irq[name].priority for name in THESIS_TABLE_4_2]
    assert levels == sorted(levels, reverse=True)
    for name, level in PRIORITIES.items():
        assert irq[name].priority == level
    # ties break by natural order as the thesis's order wants: IC1 before PWM
    assert irq["IC1"].irq < irq["PWM"].irq and irq["IC1"].priority == irq["PWM"].priority


def test_compass_gets_its_startup_ram_write_before_anything_else(booted):
    first = booted.compass.commands()[0]
    assert first[1] == bytes((0x47, 0x74, FirmwareParams().compass_op_mode))   # 'G' 0x74 <op mode>
    assert first[0] < booted.fw.configured_cycle


def test_first_imu_packet_is_20ms_after_configuration():
    rig = Rig().power_on()
    rig.run_for(0.03)
    packets = rig.imu()
    assert packets, "no IMU packet in 30 ms"
    start, fields = packets[0]
    latency = start - (rig.fw.configured_cycle + T1_CYCLES)
    assert 0 <= latency <= FIRST_PACKET_LATENCY_BOUND_CYCLES, latency
    assert fields["tick"] == 1 and fields["seq"] == 0
    assert RESET_CAUSES[fields["reset_cause"]] == "power_on"
    assert fields["status"] & STATUS_JUST_RESET and fields["status"] & STATUS_MOTOR_TIMEOUT
    assert fields["compass_tenths_deg"] == 0xFFFF      # no reading yet


def test_main_loop_keeps_the_watchdog_from_firing():
    """With the WDT fuse on and a 50 ms time-out, main's CLRWDT (after every interrupt) keeps the
    part running; a T1 slowed beyond the time-out lets the watchdog reset it, and the next boot
    reports the cause."""
    rig = Rig(mcu_kwargs={"wdt_enabled": True, "wdt_period_s": 0.05}).power_on()
    rig.run_for(1.0)
    assert rig.fw.boot_count == 1 and rig.mcu.resets.counts["WDT"] == 0
    stuck = Rig(FirmwareParams(slow_routine="T1", slow_routine_cycles=ms(60)),
                mcu_kwargs={"wdt_enabled": True, "wdt_period_s": 0.05}).power_on()
    stuck.run_for(0.2)
    assert stuck.mcu.resets.counts["WDT"] >= 1 and stuck.fw.reset_cause == "watchdog"


def test_without_a_compass_the_heading_is_invalid_and_nothing_else_suffers():
    rig = Rig(compass=False).power_on()
    rig.run_for(1.0)
    packets = rig.imu()
    assert len(packets) == 49                              # 1 s minus 0.2 ms of configuration
    assert all(f["compass_tenths_deg"] == 0xFFFF and not f["status"] & 0x02 for _, f in packets)
    # every attempt NACKs at the address and is closed with a STOP: the start-up write, the 'A'
    # of tick 1 and its retry at tick 2 (COMPASS_FAILS_TO_FLAG = 3 failures in a row: flagged),
    # then one 'A' per 200 ms slot (ticks 11, 21, 31, 41); no read is tried without a measurement
    assert rig.fw.compass.failures == 1 + 2 + 4 and rig.fw.compass.readings == 0
    assert rig.fw.compass.job is None


def test_just_reset_is_set_in_the_first_50_packets_after_a_reset_whatever_the_uplink():
    # docs/protocol.md: tick 1..50 (1 s), not "until the first valid uplink packet"
    rig = Rig().power_on()
    rig.send_up(encode("HEARTBEAT", gs_time_ms=1, seq=1), ms(50))
    rig.run_for(1.2)
    assert rig.fw.uplink.good == 1
    flags = {f["tick"]: bool(f["status"] & STATUS_JUST_RESET) for _, f in rig.imu()}
    assert all(flags[t] for t in range(1, 51)) and not any(flags[t] for t in flags if t > 50)
