"""ADC facts (DS70135 sec 18; REFERENCE.md sec 2; docs/architecture.md ADC transfer function)."""
import pytest

from firmware_emu.mcu import ADCConfigError
from tests.firmware_emu.mcu.conftest import make_mcu

FCY = 7_372_800


def _adc(adcon3=0x0F3F, adcon2=0, adchs=0, adcssl=0):
    m = make_mcu()
    s = m.sfr
    s.ADCON3 = adcon3
    s.ADCON2 = adcon2
    s.ADCHS = adchs
    s.ADCSSL = adcssl
    return m


def test_conversion_takes_12_tad_with_tad_from_adcs():
    m = _adc(adcon3=0x003F)                  # ADCS = 63: TAD = Tcy (63 + 1) / 2 = 32 Tcy
    m.adc.attach(0, lambda t: 2.5)
    m.sfr.ADCON1 = 0x8000 | 2                # ADON, manual (SSRC = 000), SAMP = 1
    m.run_until(1000)
    m.sfr.ADCON1.SAMP = 0                    # clearing SAMP starts the conversion
    m.run_until(1000 + 12 * 32 - 1)
    assert m.sfr.ADCON1.DONE == 0
    m.run_until(1000 + 12 * 32)
    assert m.sfr.ADCON1.DONE == 1 and m.sfr.read("ADCBUF0") == 512


def test_scan_of_5_channels_interrupts_after_the_5th():
    # CSCNA over AN0..AN4, SMPI = 4, auto-sample SAMC = 15 TAD, auto-convert: each conversion
    # takes (15 + 12) TAD = 27 x 32 = 864 cycles
    m = _adc(adcon3=0x0F3F, adcon2=(1 << 10) | (4 << 2), adcssl=0x1F)
    volts = (0.0, 1.0, 2.0, 3.0, 4.0)
    for ch, v in enumerate(volts):
        m.adc.attach(ch, lambda t, v=v: v)
    m.sfr.IEC0.ADIE = 1
    entered = []

    def adc_isr():
        entered.append(m.irq["ADC"].flag_cycle)
        m.sfr.bit.ADIF = 0
        m.sfr.ADCON1.ASAM = 0
        yield 10
    m.attach_isr("ADC", adc_isr)
    m.run_until(100)
    m.sfr.ADCON1 = 0x80E4                    # ADON, SSRC = 111, ASAM
    m.run_until(100 + 5 * 864 - 1)
    assert entered == [] and m.adc.conversions == 4
    m.run_until(100 + 5 * 864 + 50)
    assert entered == [100 + 5 * 864]
    assert [m.sfr.read(f"ADCBUF{i}") for i in range(5)] == [int(v * 1024 / 5) for v in volts]


def test_quantisation_floor_and_clamp():
    m = _adc(adcon3=0x013F)
    m.sfr.ADCON1 = 0x80E0                    # auto-convert, ASAM = 0
    for v, code in ((0.0, 0), (5.0 * 100.5 / 1024, 100), (4.999, 1023), (6.0, 1023), (-0.2, 0)):
        m.adc.attach(0, lambda t, v=v: v)
        m.sfr.ADCON1.SAMP = 1
        m.run_until(m.now + 1000)
        assert m.sfr.read("ADCBUF0") == code


def test_input_is_sampled_at_the_end_of_sampling():
    m = _adc(adcon3=0x013F)                  # SAMC 1 TAD = 32 cycles
    m.adc.attach(0, lambda cyc: cyc / 1000.0, time_unit="cycles")
    m.sfr.ADCON1 = 0x80E0
    m.run_until(1000)
    m.sfr.ADCON1.SAMP = 1                    # sample 1000..1032, hold at 1032
    m.run_until(3000)
    assert m.sfr.read("ADCBUF0") == int(1.032 * 1024 / 5)


def test_tad_below_the_minimum_is_a_clear_error():
    m = _adc(adcon3=0x0100)                  # ADCS = 0: TAD = Tcy / 2 = 67.8 ns < 83.33 ns
    with pytest.raises(ADCConfigError, match="TAD"):
        m.sfr.ADCON1 = 0x80E4


def test_timer3_compare_trigger_starts_each_conversion():
    m = _adc(adcon3=0x003F)
    m.adc.attach(0, lambda t: 1.0)
    m.sfr.PR3 = 999
    m.sfr.T3CON = 0x8000
    m.sfr.ADCON1 = 0x8044                    # ADON, SSRC = 010 (Timer3), ASAM
    t0 = m.now
    m.run_until(t0 + 1000 + 384 - 1)
    assert m.adc.conversions == 0
    m.run_until(t0 + 1000 + 384)
    assert m.adc.conversions == 1
    m.run_until(t0 + 3000 + 384)
    assert m.adc.conversions == 3


def test_output_formats():
    for form, expect in ((0, 512), (1, 0), (2, 512 << 6), (3, 0)):
        m = _adc(adcon3=0x013F)
        m.adc.attach(0, lambda t: 2.5)
        m.sfr.ADCON1 = 0x80E0 | form << 8
        m.sfr.ADCON1.SAMP = 1
        m.run_until(m.now + 1000)
        assert m.sfr.read("ADCBUF0") == expect


def test_unmodelled_modes_are_rejected_by_name():
    m = _adc()
    with pytest.raises(ADCConfigError, match="CHPS"):
        m.sfr.ADCON2 = 0x0100
    with pytest.raises(ADCConfigError, match="SSRC"):
        m.sfr.ADCON1 = 0x8020


def test_waiting_for_done_agrees_with_adcon1_done_in_continuous_auto_convert():
    # ADCON1 = ADON | SSRC 111 | ASAM; SAMC = 1 TAD, ADCS = 7 -> TAD 4 Tcy: each conversion is
    # 1 + 12 TAD = 52 cycles, the k-th ending at 52 k. DONE reads 0 from the start of each
    # conversion (4 cycles after the previous end) until its end (DS70135 sec 18), so
    # `yield mcu.adc.done` entered mid-conversion must wait for that conversion's end.
    seen = []

    def setup(m):
        m.sfr.ADCON3 = 0x0107
        m.sfr.ADCON1 = 0x80E4
        for _ in range(6):
            yield m.adc.done                      # while (!ADCON1bits.DONE);
            seen.append((m.now, m.sfr.ADCON1.DONE))
            yield 20                              # lands inside the next conversion (4..52)
    m = make_mcu(setup)
    m.adc.attach(0, lambda t: 1.0)
    m.run_until(1000)
    assert seen == [(52 * k, 1) for k in range(1, 7)]
