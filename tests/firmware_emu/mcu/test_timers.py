"""Timer facts from DS70135 sec 9-10: period = (PR + 1) x prescale x Tcy."""
import pytest

from tests.firmware_emu.mcu.conftest import make_mcu


def _flag_times(mcu, src_name):
    times = []
    src = mcu.irq[src_name]

    def isr():
        times.append(src.flag_cycle)
        mcu.irq.clear_flag(src)
        yield 10
    mcu.attach_isr(src_name, isr)
    return times


def test_t1_pr2303_1to64_flags_exactly_every_147456_cycles_for_10000_periods():
    def setup(m):
        m.sfr.PR1 = 2303
        m.sfr.T1CON = 0x8020          # TON, TCKPS = 10 (1:64)
        m.sfr.IEC0.T1IE = 1
    mcu = make_mcu(setup)
    times = _flag_times(mcu, "T1")
    mcu.run_until(147456 * 10000 + 10)   # + entry latency: the last ISR has started
    assert len(times) == 10000
    assert times[0] == 147456          # first match one full period after TON
    assert all(b - a == 147456 for a, b in zip(times, times[1:]))   # exact: integer cycles, no drift


@pytest.mark.parametrize("tckps,prescale", [(0, 1), (1, 8), (2, 64), (3, 256)])
def test_period_is_pr_plus_one_times_prescale(tckps, prescale):
    mcu = make_mcu(lambda m: (m.sfr.write("PR2", 99), m.sfr.write("T2CON", 0x8000 | tckps << 4),
                              m.sfr.write("IEC0", 1 << 6)) and None)
    times = _flag_times(mcu, "T2")
    mcu.run_until(100 * prescale * 3 + 10)
    assert times == [100 * prescale, 200 * prescale, 300 * prescale]


@pytest.mark.parametrize("timer,pr,tcon,seconds", [
    ("1", 2303, 0x8020, 0.020),     # T1 20 ms: 1:64
    ("2", 4607, 0x8010, 0.005),     # T2 5 ms: 1:8
    ("3", 28799, 0x8030, 1.0),      # T3 1 s: 1:256
])
def test_thesis_periods_at_7_3728_mhz(timer, pr, tcon, seconds):
    # REFERENCE sec 2: the thesis's three timer set-ups, run on the model. Its flags must come
    # exactly seconds x Fcy cycles apart (integer cycles: no tolerance), the first one a full
    # period after TON, over three periods.
    def setup(m):
        m.sfr.write(f"PR{timer}", pr)
        m.sfr.write(f"T{timer}CON", tcon)
        m.sfr.set_field("IEC0", f"T{timer}IE", 1)
    mcu = make_mcu(setup)
    times = _flag_times(mcu, f"T{timer}")
    period = round(seconds * mcu.fcy_hz)
    assert mcu.fcy_hz == 7_372_800
    mcu.run_until(3 * period + 20)
    assert times == [period, 2 * period, 3 * period]


def test_tmr_reads_the_count_at_the_current_cycle():
    mcu = make_mcu(lambda m: m.sfr.write("T1CON", 0x8010) and None)   # 1:8, PR = 0xFFFF
    mcu.run_until(8 * 1000 + 7)
    assert mcu.sfr.read("TMR1") == 1000
    mcu.run_until(8 * 1001)
    assert mcu.sfr.read("TMR1") == 1001


def test_tmr_write_clears_prescaler_and_tcon_write_keeps_tmr():
    mcu = make_mcu(lambda m: m.sfr.write("T1CON", 0x8030) and None)   # 1:256
    mcu.run_until(256 * 10 + 100)
    assert mcu.sfr.read("TMR1") == 10
    mcu.sfr.write("T1CON", 0x8030)          # rewrite: TMR1 unchanged
    assert mcu.sfr.read("TMR1") == 10
    mcu.sfr.write("TMR1", 50)               # prescaler cleared: next tick 256 cycles from now
    t = mcu.now
    mcu.run_until(t + 255)
    assert mcu.sfr.read("TMR1") == 50
    mcu.run_until(t + 256)
    assert mcu.sfr.read("TMR1") == 51


def test_ton_off_freezes_count():
    mcu = make_mcu(lambda m: m.sfr.write("T1CON", 0x8000) and None)
    mcu.run_until(500)
    mcu.sfr.T1CON.TON = 0
    mcu.run_until(5000)
    assert mcu.sfr.read("TMR1") == 500


def test_pr_zero_gives_no_interrupt():
    mcu = make_mcu(lambda m: (m.sfr.write("PR1", 0), m.sfr.write("T1CON", 0x8000), m.sfr.write("IEC0", 8)) and None)
    times = _flag_times(mcu, "T1")
    mcu.run_until(100_000)
    assert times == [] and mcu.sfr.read("TMR1") == 0


def test_tmr_above_pr_counts_to_ffff_then_wraps_before_matching():
    mcu = make_mcu(lambda m: (m.sfr.write("PR1", 10), m.sfr.write("TMR1", 0xFFF0),
                              m.sfr.write("T1CON", 0x8000), m.sfr.write("IEC0", 8)) and None)
    times = _flag_times(mcu, "T1")
    mcu.run_until(16 + 11 + 10)
    assert times == [16 + 11]   # 16 ticks to roll over to 0, then 11 ticks to 10 -> 0


def test_t2_t3_32bit_pair_period_raises_t3if():
    def setup(m):
        m.sfr.PR2 = 0x0000
        m.sfr.PR3 = 0x0002                  # 32-bit PR = 0x20000
        m.sfr.T2CON = 0x8008                # TON, T32, 1:1
        m.sfr.IEC0 = (1 << 6) | (1 << 7)
    mcu = make_mcu(setup)
    t3 = _flag_times(mcu, "T3")
    t2 = _flag_times(mcu, "T2")
    mcu.run_until(2 * 0x20001 + 10)
    assert t3 == [0x20001, 2 * 0x20001] and t2 == []
    mcu.run_until(2 * 0x20001 + 0x12345)
    lsw = mcu.sfr.read("TMR2")              # latches the MSW into TMR3HLD
    assert (mcu.sfr.read("TMR3HLD") << 16 | lsw) == 0x12345   # counts from 0 at the match


def test_external_clock_is_rejected_with_a_clear_error():
    mcu = make_mcu()
    with pytest.raises(ValueError, match="TCS"):
        mcu.sfr.write("T1CON", 0x8002)
