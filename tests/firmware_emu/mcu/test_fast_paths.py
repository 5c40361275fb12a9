"""The model's speed-ups change nothing: cached register access paths follow the hooks installed
after them, per-configuration caches follow register writes, the CPU's "nothing can happen before
this cycle" shortcut gives what the event path gives, and the derived latency statistics equal a
direct computation. (docs/mcu.md, Performance.)"""
import os
import sys

import pytest
from hypothesis import given, settings, strategies as st

from firmware_emu.mcu import MCU, ADCConfigError, Wire
from firmware_emu.mcu.sfr import SFRFile
from firmware_emu.mcu.stats import LatencyHistogram
from tests.firmware_emu.mcu.conftest import make_mcu

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "..", "benchmarks"))
FCY = 7_372_800


# -- SFR access paths -------------------------------------------------------------------------------
def test_cached_setters_follow_hooks_installed_after_first_use():
    sfr = SFRFile()                            # no owners yet: plain storage
    sfr.T1CON.TON = 1
    sfr.bit.T1IF = 1                           # IFS0 bit 3
    sfr.PR1 = 5
    assert (sfr.read("T1CON"), sfr.read("IFS0"), sfr.read("PR1")) == (0x8000, 0x0008, 5)
    seen = []
    sfr.own("T1CON", write=lambda v: seen.append(("T1CON", v)), read=lambda: 0x0030)
    sfr.own("IFS0", write=lambda v: seen.append(("IFS0", v)))
    sfr.own("PR1", write=lambda v: seen.append(("PR1", v)))
    sfr.T1CON.TON = 1                          # now: the owner's read hook, then its write hook
    sfr.bit.T1IF = 0
    sfr.PR1 = 7
    sfr.write("PR1", 8)
    assert seen == [("T1CON", 0x8030), ("IFS0", 0x0000), ("PR1", 7), ("PR1", 8)]
    assert sfr.values["PR1"] == 5              # storage untouched by the hooked writes


def test_owner_field_setters_replace_the_generic_field_hook():
    sfr = SFRFile()
    generic, fast = [], []
    sfr.own("IEC0", field_write=lambda field, f, v: generic.append((field, v)),
            field_setters={"T1IE": lambda v: fast.append(v)})
    sfr.IEC0.T1IE = 1
    sfr.set_field("IEC0", "T2IE", 1)
    sfr.bit.T1IE = True                        # bools are accepted as 1/0, as before
    assert fast == [1, 1] and generic == [("T2IE", 1)]


@pytest.mark.parametrize("setter", ["view", "set_field", "bit"])
def test_every_access_path_checks_values_and_names_the_field(setter):
    m = MCU()
    write = {"view": lambda f, v: setattr(m.sfr.ADCON3, f, v),
             "set_field": lambda f, v: m.sfr.set_field("ADCON3", f, v),
             "bit": lambda f, v: setattr(m.sfr.bit, f, v)}[setter]      # ADCON3's fields are unique
    for _ in range(2):                                    # the same on a cached path
        with pytest.raises(ValueError, match="ADCON3.SAMC: 32 does not fit in 5 bit"):
            write("SAMC", 32)
        with pytest.raises(ValueError, match="ADCON3.ADRC: expected an integer"):
            write("ADRC", 1.0)
        with pytest.raises(ValueError, match="ADCON3.ADRC: -1 does not fit"):
            write("ADRC", -1)
        assert m.sfr.read("ADCON3") == 0                  # nothing was written
        write("SAMC", 31)
        write("SAMC", 0)
    with pytest.raises(ValueError, match="16-bit"):
        m.sfr.PR1 = 0x10000
    with pytest.raises(ValueError, match="16-bit"):
        m.sfr.PR1 = 3.0
    with pytest.raises(AttributeError, match="no unique SFR bit named 'TONN'"):
        m.sfr.bit.TONN = 1
    with pytest.raises(KeyError, match="T1CON has no field 'TONN'"):
        m.sfr.T1CON.TONN = 1


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(sorted(n for n in SFRFile().specs if n.startswith(("PR", "PDC", "TRIS", "ADPCFG",
                                                                          "SEVTCMP", "DTCON1")))),
       st.data())
def test_field_writes_on_plain_registers_are_read_modify_write_of_the_writable_bits(name, data):
    # registers without an owner's hook: the field setter is `write(name, (read & ~mask) | v << shift)`
    m = MCU()
    spec = m.sfr.specs[name]
    start = data.draw(st.integers(0, 0xFFFF))
    m.sfr.write(name, start)
    stored = m.sfr.read(name)
    assert stored == (spec.reset & ~spec.write_mask) | (start & spec.write_mask)
    if not spec.fields:
        return
    field = data.draw(st.sampled_from(sorted(spec.fields)))
    f = spec.fields[field]
    value = data.draw(st.integers(0, (1 << f.width) - 1))
    setattr(getattr(m.sfr, name), field, value)
    want = (stored & ~spec.write_mask) | (((stored & ~f.mask) | (value << f.shift)) & spec.write_mask)
    assert m.sfr.read(name) == want


def test_bound_access_paths_read_and_write_what_read_write_and_get_field_do():
    """sfr.reader / writer / field_reader (what the firmware's UART ISRs bind once) against the
    named paths, on plain registers and on the UART's status, whose UTXBF, URXDA and OERR have
    the UART's own readers: equal at every step of filling and draining both FIFOs, and through
    an overrun."""
    m = make_mcu()
    s = m.sfr
    tx, rx = Wire("tx", FCY), Wire("rx", FCY)
    m.uart1.connect(tx=tx, rx=rx)
    s.U1BRG = 3
    s.U1MODE = 0x8000
    s.U1STA = 0x0400
    fields = ("UTXBF", "URXDA", "OERR", "TRMT", "RIDLE", "FERR")
    readers = {f: s.field_reader("U1STA", f) for f in fields}
    sta, rxreg = s.reader("U1STA"), s.reader("U1RXREG")
    txreg, pr1 = s.writer("U1TXREG"), s.writer("PR1")

    def same():
        assert sta() == s.read("U1STA")
        for f in fields:
            assert readers[f]() == s.get_field("U1STA", f), f
    same()
    for b in range(6):                     # 4-deep FIFO + the shift register: UTXBF from the 5th
        txreg(b)
        same()
    assert s.get_field("U1STA", "UTXBF") == 1
    rx.send_bytes(m.now + 10, bytes(range(6)), 115200)   # 6 words into a 4-deep FIFO: OERR
    for cycle in range(m.now, m.now + 12 * 640, 97):
        m.run_until(cycle)
        same()
    assert s.get_field("U1STA", "OERR") == 1
    assert [rxreg() for _ in range(4)] == [0, 1, 2, 3]
    same()
    pr1(1234)
    assert s.read("PR1") == 1234 and s.reader("PR1")() == 1234
    with pytest.raises(ValueError, match="PR1: expected a 16-bit"):
        pr1(0x10000)
    with pytest.raises(KeyError, match="U1STA has no field 'NOPE'"):
        s.field_reader("U1STA", "NOPE")


# -- per-configuration caches -----------------------------------------------------------------------
def test_uart_timing_follows_brg_writes_and_resets():
    m = make_mcu()
    wire = Wire("tx", FCY)
    frames = []
    wire.connect(frames.append)
    m.uart1.connect(tx=wire)
    s = m.sfr
    s.U1BRG = 3
    s.U1MODE = 0x8000
    s.U1STA = 0x0400
    s.U1TXREG = 1
    s.U1TXREG = 2
    s.U1BRG = 7                                # the byte after this write is timed at 57600
    s.U1TXREG = 3
    s.U1TXREG = 4
    assert [f.start_cycle for f in frames] == [0, 640, 1280, 1280 + 1280]
    assert [f.baud for f in frames] == [115200, 115200, 57600, 57600]
    m.run_until(10_000)
    m.software_reset()                         # U1BRG back to 0: 160-cycle frames
    s.U1MODE = 0x8000
    s.U1STA = 0x0400
    s.U1TXREG = 5
    s.U1TXREG = 6
    assert [f.start_cycle - 10_000 for f in frames[4:]] == [0, 160]


def test_adc_timing_follows_adcon3_and_bad_settings_fail_every_time():
    m = make_mcu()
    m.adc.attach(0, lambda t: 2.5)
    s = m.sfr
    s.ADCON3 = 0x013F                          # SAMC 1, TAD 32: 32 + 384 cycles
    s.ADCON1 = 0x80E0
    t0 = m.now
    s.ADCON1.SAMP = 1
    m.run_until(t0 + 32 + 384 - 1)
    assert m.adc.conversions == 0
    m.run_until(t0 + 32 + 384)
    assert m.adc.conversions == 1
    s.ADCON3 = 0x0207                          # SAMC 2, TAD 4: 8 + 48 cycles
    t1 = m.now
    s.ADCON1.SAMP = 1
    m.run_until(t1 + 8 + 48)
    assert m.adc.conversions == 2
    for _ in range(2):                         # SAMC = 0 with auto-convert: an error each time
        s.ADCON3 = 0x003F
        with pytest.raises(ADCConfigError, match="SAMC = 0"):
            s.ADCON1.SAMP = 1
        s.ADCON1 = 0x0000                      # ADC off; back on with a legal setting
        s.ADCON3 = 0x013F
        s.ADCON1 = 0x80E0


def test_adc_scan_list_follows_adcssl():
    m = make_mcu()
    for ch in range(9):
        m.adc.attach(ch, lambda t, ch=ch: 0.5 * ch)
    s = m.sfr
    s.ADCON3 = 0x0207
    s.ADCON2 = (1 << 10) | (1 << 2)            # CSCNA, SMPI = 1: two conversions per interrupt
    s.ADCSSL = 0b110
    s.ADCON1 = 0x80E4
    m.run_until(m.now + 2 * 56)
    first = [s.read("ADCBUF0"), s.read("ADCBUF1")]
    s.ADCON1 = 0x0000
    s.ADCSSL = 0b1_0000_0001
    s.ADCON1 = 0x80E4
    m.run_until(m.now + 2 * 56)
    assert first == [int(0.5 * 1 * 1024 / 5), int(0.5 * 2 * 1024 / 5)]
    assert [s.read("ADCBUF0"), s.read("ADCBUF1")] == [0, int(0.5 * 8 * 1024 / 5)]


# -- the CPU's quiet shortcut -----------------------------------------------------------------------
def _observed_run(tx, noop_every):
    from thesis_load import build
    mcu, acc, radio = build(tx=tx)
    log, frames = [], []
    mcu.uart1.tx_wire.connect(lambda f: frames.append(tuple(f)))
    for src in mcu.irq.sources.values():
        if src.isr is not None:
            def logged(fn=src.isr, name=src.name):
                def isr():
                    log.append((name, mcu.now))
                    yield from fn()
                    log.append((name, "end", mcu.now))
                return isr
            src.isr = logged()
    if noop_every:
        def noop():
            mcu.sched.after(noop_every, noop)
        mcu.sched.at(0, noop)
    mcu.power_on()
    mcu.run_for(0.3)
    return log, frames, dict(acc), mcu.stats(), mcu.uart2.rx_overruns


@pytest.mark.parametrize("tx", ["busy", "interrupt"])
def test_events_that_do_nothing_change_nothing_the_firmware_sees(tx):
    # A no-op event every 211 cycles makes almost every cost and wait end through a scheduled
    # event instead of the inline shortcut; ISR entries and exits, bytes on the radio wire, what
    # the firmware read and all statistics must be the same.
    plain = _observed_run(tx, 0)
    busy_scheduler = _observed_run(tx, 211)
    assert len(plain[0]) > 700 and len(plain[1]) > 500        # ~400 ISRs, 14 packets in 0.3 s
    assert plain == busy_scheduler


# -- statistics derived from the histogram ----------------------------------------------------------
@settings(max_examples=50, deadline=None)
@given(st.lists(st.integers(0, 5000), max_size=300))
def test_latency_histogram_derives_count_sum_extremes_and_p99_exactly(samples):
    h = LatencyHistogram()
    for v in samples:
        h.add(v)
    if not samples:
        assert (h.n, h.min, h.max, h.mean, h.percentile(99)) == (0, None, None, None, None)
        return
    ordered = sorted(samples)
    assert h.n == len(samples) and h.total == sum(samples)
    assert h.min == ordered[0] and h.max == ordered[-1]
    assert h.mean == sum(samples) / len(samples)
    rank = max(1, -(-len(samples) * 99 // 100))            # nearest rank
    assert h.percentile(99) == ordered[rank - 1]


# -- the interrupt-driven telemetry variant of the benchmark load -----------------------------------
def test_interrupt_driven_telemetry_sends_every_packet_and_does_not_overrun_uart2():
    from thesis_load import build
    mcu, acc, radio = build(tx="interrupt")
    frames = []
    mcu.uart1.tx_wire.connect(frames.append)
    mcu.power_on()
    mcu.run_for(1.0)
    st = mcu.stats()
    packets = st.sources["T1"].count
    assert packets == 49                                   # T1 every 20 ms from cycle 0 (first at 20 ms)
    assert [f.byte for f in frames] == list(range(37)) * packets
    assert mcu.uart1.tx_overflows == 0 and mcu.uart2.rx_overruns == 0 and st.sources["U2RX"].missed == 0
    assert st.sources["U1TX"].count == 10 * packets        # ceil(37 / 4) refills per packet
    starts = [f.start_cycle for f in frames]
    per_packet = [starts[i * 37:(i + 1) * 37] for i in range(packets)]
    for p in per_packet:                                   # each packet leaves back to back
        assert [b - a for a, b in zip(p, p[1:])] == [640] * 36


@pytest.mark.parametrize("tx", ["busy", "interrupt"])
def test_thesis_load_runs_every_source_at_the_rate_it_states(tx):
    # benchmarks/thesis_load.py's docstring: T1 50 Hz, T2 200 Hz (each starting a scan, ADC
    # 200 Hz), T3 1 Hz, IC1 at the anemometer's ~2 Hz capturing a free-running TMR3, PWM 50 Hz.
    # Counts over 2.012 s (the timers start a few cycles after reset, when main sets them up, so
    # T2's 402nd match at 2.010 s is in) are exact: the timers are integer-cycle exact. The ADC
    # may have its last scan still running, and PWM's count depends on its period's phase: +-1.
    from thesis_load import T3_PERIOD_TICKS, build
    mcu, acc, _ = build(tx=tx)
    mcu.power_on()
    mcu.run_for(2.012)
    st = mcu.stats().sources
    assert st["T1"].count == 100 and st["T2"].count == 402
    assert st["T3"].count == 2 and acc["t3"] == 2           # 1 s, 2 s: IC1 no longer resets TMR3
    assert abs(st["ADC"].count - 402) <= 1 and abs(st["PWM"].count - 100) <= 1
    # the anemometer's edges (thesis_load.anemometer): at 0.1 s, then periods 0.5 + 0.05 (j - 5) / 5
    fcy, t, edges, k = mcu.fcy_hz, 0.1, [], 0
    while t < 2.012:
        edges.append(round(t * fcy))
        t += 0.5 + 0.05 * (((k * 7919 + 1) % 11) - 5) / 5
        k += 1
    assert st["IC1"].count == len(edges)
    # each measured period is the true one in TMR3 ticks (256 Tcy), within the 1-tick quantisation
    # of two captures
    true = [(b - a) / 256 for a, b in zip(edges, edges[1:])]
    assert len(acc["ic_periods"]) == len(true) and T3_PERIOD_TICKS == 28800
    assert all(abs(m - p) <= 1 for m, p in zip(acc["ic_periods"], true)), (acc["ic_periods"], true)


# -- random firmware (tests/firmware_emu/mcu/random_firmware.py) -------------------------------------
@pytest.mark.parametrize("seed", range(16))
def test_random_firmware_sees_the_same_with_events_that_do_nothing(seed):
    # A no-op event every 97 cycles moves which costs and waits end inline and which by an event;
    # everything logged (ISR entries and exits, register values read, wire frames, PWM and GPIO
    # changes, I2C calls, errors, statistics) must be the same.
    import firmware_emu.mcu as M
    from tests.firmware_emu.mcu.random_firmware import scenario
    plain = scenario(M, seed)
    assert len(plain[0]) > 50                               # the scenario did something
    assert scenario(M, seed, noop_every=97) == plain


@pytest.mark.parametrize("seed", range(24, 32))
def test_random_firmware_sees_the_same_however_the_run_is_cut_into_run_until_calls(seed):
    # run_until's limit bounds the inline shortcut: steps of 1000 cycles, or one call, must give
    # what random steps give
    import firmware_emu.mcu as M
    from tests.firmware_emu.mcu.random_firmware import scenario
    plain = scenario(M, seed)
    assert scenario(M, seed, chunk=1000) == plain
    assert scenario(M, seed, chunk=10 ** 9) == plain


@pytest.mark.parametrize("seed", range(16, 24))
def test_random_firmware_sees_the_same_when_traced(seed, tmp_path):
    # tracing (with PWM edge events for some seeds) must change nothing either
    import firmware_emu.mcu as M
    from tests.firmware_emu.mcu.random_firmware import scenario
    assert scenario(M, seed, str(tmp_path / "t.trc")) == scenario(M, seed)
