"""Event trace, golden traces with their differ, VCD export, determinism."""
import os
import sys

import pytest

from firmware_emu.mcu import MCU
from firmware_emu.mcu.trace import read_trace, trace_text
from firmware_emu.mcu.trace.golden import check_golden, diff_traces
from firmware_emu.mcu.trace.tracer import RECORD
from firmware_emu.mcu.trace.vcd_export import export_vcd
from tests.firmware_emu.mcu import golden_scenarios

GOLDEN = os.path.join(os.path.dirname(os.path.dirname(__file__)), "golden")
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "..", "benchmarks"))


@pytest.mark.parametrize("name", sorted(golden_scenarios.SCENARIOS))
def test_golden_trace(name, tmp_path):
    path = tmp_path / f"{name}.trc"
    golden_scenarios.run(name, str(path))
    diffs = check_golden(os.path.join(GOLDEN, f"{name}.chk"), trace_text(str(path)))
    assert not diffs, "trace moved against the golden file:\n" + "\n".join(diffs)


def test_preempt_golden_shows_nesting_in_the_expected_order(tmp_path):
    path = tmp_path / "p.trc"
    golden_scenarios.run("preempt", str(path))
    recs = [(r.cycle, r.kind, r.name) for r in read_trace(str(path)) if r.kind in ("ISR_ENTER", "ISR_EXIT")]
    # T2 (700 cycles) preempts T1 (first at 2000, 500 cycles) at 2100: T2 enters inside T1
    assert (2004, "ISR_ENTER", "irq.T1") in recs and (2104, "ISR_ENTER", "irq.T2") in recs
    i1 = recs.index((2004, "ISR_ENTER", "irq.T1"))
    assert recs[i1 + 1] == (2104, "ISR_ENTER", "irq.T2")


def test_differ_reports_what_moved_missing_and_extra():
    exp = ["100 FLAG irq.T1 1", "104 ISR_ENTER irq.T1 1", "200 FLAG irq.T2 1"]
    act = ["100 FLAG irq.T1 1", "108 ISR_ENTER irq.T1 1", "300 FLAG irq.T3 1"]
    out = diff_traces(exp, act)
    assert "moved: ISR_ENTER irq.T1 1 #1: cycle 104 -> 108 (+4)" in out
    assert any(o.startswith("missing: FLAG irq.T2 1") for o in out)
    assert any(o.startswith("extra: FLAG irq.T3 1") for o in out)
    assert diff_traces(exp, exp) == []


def test_trace_is_streamed_in_fixed_records_and_memory_stays_bounded(tmp_path):
    from thesis_load import build
    mcu, _, _ = build()
    tr = mcu.trace_to(str(tmp_path / "long.trc"))
    mcu.power_on()
    peak = 0
    for _ in range(20):
        mcu.run_for(0.1)
        peak = max(peak, len(tr._buf), len(tr._future) * RECORD.size)
    mcu.stop_trace()
    size = os.path.getsize(tmp_path / "long.trc")
    assert tr.records > 20_000 and size > 16 * tr.records      # records + a few name definitions
    assert peak < (1 << 16) + 4096                             # buffer flushes at 64 KiB
    cycles = [r.cycle for r in read_trace(str(tmp_path / "long.trc"))]
    assert cycles == sorted(cycles)


def test_vcd_export_has_scopes_per_source_and_states_the_timescale(tmp_path):
    trc, vcd = str(tmp_path / "p.trc"), str(tmp_path / "p.vcd")
    golden_scenarios.run("preempt", trc)
    export_vcd(trc, vcd)
    text = open(vcd).read()
    assert "$timescale 1 ns $end" in text and "Fcy = 7372800 Hz" in text
    assert "$scope module irq $end" in text and "$var wire 1 " in text
    # one name per 1-bit variable (sigrok ignores scopes); the IPL a real (sigrok 0.5 stops at
    # the first multi-digit `b` vector: vcd_writer.py)
    assert " T1_IF $end" in text and " T1_ISR $end" in text and " T2_ISR $end" in text
    assert "$var real 64" in text and " ipl $end" in text and "$var integer" not in text
    # T1's flag rises at cycle 2000 = 271267 ns
    assert "#271267" in text
    export_vcd(trc, str(tmp_path / "c.vcd"), unit="cycle")
    text = open(tmp_path / "c.vcd").read()
    assert "#2000" in text
    # cycle mode: VCD cannot declare one Tcy (135.634 ns), so the 1 ns it declares is flagged in
    # the header, before the timescale, as cycles
    note = text.index("TIME UNIT = 1 INSTRUCTION CYCLE (Tcy = 135.634 ns), NOT 1 ns")
    assert note < text.index("$timescale 1 ns $end")


def test_vcd_has_pwm_i2c_uart_and_gpio_signals(tmp_path):
    from firmware_emu.mcu import Wire
    from tests.firmware_emu.mcu.test_i2c import Recorder
    m = MCU()
    m.i2c.attach(0x21, Recorder())
    m.uart1.connect(tx=Wire("w", m.fcy_hz))
    trc = str(tmp_path / "all.trc")
    m.load(None)
    m.power_on()
    m.trace_to(trc, pwm_edges=True)
    s = m.sfr
    s.PTPER = 999
    s.PDC1 = 1000
    s.PTCON = 0x8000
    s.I2CBRG = 66
    s.I2CCON = 0x8000
    s.I2CCON.SEN = 1
    s.U1BRG = 3
    s.U1MODE = 0x8000
    s.U1STA = 0x0400
    s.U1TXREG = 0x41
    s.TRISB = 0
    s.LATB = 1
    m.run_until(5000)
    m.stop_trace()
    export_vcd(trc, str(tmp_path / "all.vcd"))
    text = open(tmp_path / "all.vcd").read()
    for name in ("PWM1H", "SCL", "SDA", "U1TX_busy", "U1TX_byte", "RB0", "U1TX"):
        assert f" {name} $end" in text, name


def test_same_inputs_give_identical_trace_bytes_and_stats(tmp_path):
    from thesis_load import build
    out = []
    for k in range(2):
        mcu, _, _ = build()
        mcu.trace_to(str(tmp_path / f"d{k}.trc"))
        mcu.power_on()
        mcu.run_for(1.0)
        mcu.stop_trace()
        out.append(mcu.stats().to_dict())
    assert out[0] == out[1]
    assert open(tmp_path / "d0.trc", "rb").read() == open(tmp_path / "d1.trc", "rb").read()


def test_tracing_changes_nothing_in_the_run(tmp_path):
    from thesis_load import build
    a, _, _ = build()
    a.power_on()
    a.run_for(0.5)
    b, _, _ = build()
    b.trace_to(str(tmp_path / "t.trc"))
    b.power_on()
    b.run_for(0.5)
    b.stop_trace()
    assert a.stats() == b.stats() and a.sched.now == b.sched.now


# -- damaged trace files --------------------------------------------------------------------------

def _preempt_trace(tmp_path):
    trc = str(tmp_path / "p.trc")
    golden_scenarios.run("preempt", trc)
    return trc, open(trc, "rb").read()


def _write(tmp_path, name, data):
    path = str(tmp_path / name)
    with open(path, "wb") as f:
        f.write(data)
    return path


def test_a_truncated_trace_is_refused_not_read_as_a_shorter_run(tmp_path):
    from firmware_emu.mcu.trace import TraceFormatError
    from firmware_emu.mcu.trace.reader import HEADER_BYTES
    trc, data = _preempt_trace(tmp_path)
    assert len(list(read_trace(trc))) > 50          # the whole file reads
    # cut half-way, and at each byte within one record: each leaves a partial record at the end
    for cut in [len(data) // 2 + k for k in range(16)]:
        if (cut - HEADER_BYTES) % RECORD.size == 0:
            continue      # a cut on a record boundary leaves a well-formed file (no end marker; see docs)
        path = _write(tmp_path, "cut.trc", data[:cut])
        with pytest.raises(TraceFormatError, match="truncated"):
            list(read_trace(path))
    with pytest.raises(TraceFormatError, match="truncated header"):
        list(read_trace(_write(tmp_path, "h.trc", data[:10])))


def test_unknown_kind_and_undefined_name_id_are_refused(tmp_path):
    from firmware_emu.mcu.trace import TraceFormatError
    from firmware_emu.mcu.trace.reader import HEADER_BYTES
    trc, data = _preempt_trace(tmp_path)
    recs = [(off, RECORD.unpack_from(data, off)) for off in range(HEADER_BYTES, len(data), RECORD.size)]
    off, (cycle, kind, i, value) = next((o, r) for o, r in recs if r[1] == 1)   # the first FLAG record
    bad_kind = data[:off] + RECORD.pack(cycle, 77, i, value) + data[off + RECORD.size:]
    with pytest.raises(TraceFormatError, match=f"unknown record kind 77 at byte {off}"):
        list(read_trace(_write(tmp_path, "k.trc", bad_kind)))
    bad_id = data[:off] + RECORD.pack(cycle, kind, 999, value) + data[off + RECORD.size:]
    with pytest.raises(TraceFormatError, match="name id 999"):
        list(read_trace(_write(tmp_path, "i.trc", bad_id)))


def test_randomly_corrupted_traces_fail_with_one_clear_error_not_inside_pyvcd(tmp_path):
    # 200 bytes changed (the reviewer's case, where export_vcd died in pyvcd): every one of 20
    # seeded corruptions must be refused with TraceFormatError, its message on one line, and the
    # VCD not written. Detection is near-certain at 200 bytes: each hit on a kind or pad byte
    # (1 in 8 of the bytes) is caught.
    import random
    from firmware_emu.mcu.trace import TraceFormatError
    from firmware_emu.mcu.trace.reader import HEADER_BYTES
    _, data = _preempt_trace(tmp_path)
    for seed in range(20):
        rng = random.Random(seed)
        bad = bytearray(data)
        for pos in rng.sample(range(HEADER_BYTES, len(data)), 200):
            bad[pos] ^= rng.randrange(1, 256)
        path = _write(tmp_path, "bad.trc", bytes(bad))
        vcd = tmp_path / "bad.vcd"
        with pytest.raises(TraceFormatError) as e:
            export_vcd(path, str(vcd))
        assert "\n" not in str(e.value) and "bad.trc" in str(e.value), seed
        assert not vcd.exists(), seed


def test_a_well_formed_record_with_an_impossible_value_is_refused_by_export(tmp_path):
    from firmware_emu.mcu.trace import TraceFormatError
    from firmware_emu.mcu.trace.reader import HEADER_BYTES
    trc, data = _preempt_trace(tmp_path)
    off = next(o for o in range(HEADER_BYTES, len(data), RECORD.size) if data[o + 8] == 5)   # first IPL record
    cycle, kind, i, _ = RECORD.unpack_from(data, off)
    path = _write(tmp_path, "v.trc", data[:off] + RECORD.pack(cycle, kind, i, 983040) + data[off + RECORD.size:])
    assert any(r.value == 983040 for r in read_trace(path))     # the reader cannot know IPL's range
    with pytest.raises(TraceFormatError, match="IPL cpu.ipl = 983040 .* out of range"):
        export_vcd(path, str(tmp_path / "v.vcd"))


def test_vcd_export_command_reports_a_bad_trace_in_one_line(tmp_path, capsys):
    from firmware_emu.mcu.trace.vcd_export import main
    trc, data = _preempt_trace(tmp_path)
    assert main([trc, str(tmp_path / "ok.vcd"), "--unit", "cycle"]) == 0
    assert "#2000" in open(tmp_path / "ok.vcd").read()
    capsys.readouterr()
    cut = _write(tmp_path, "cut.trc", data[:len(data) // 2 + 3])
    assert main([cut, str(tmp_path / "x.vcd")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("vcd_export: error: ") and "truncated" in err


def _sda_at_ack_sample(tmp_path, slave_acks):
    """Write START, an address byte, a data byte, STOP with tracing on; return SDA's level at
    each byte's 9th SCL rising edge (where the master samples ACK) and ACKSTAT after each."""
    from firmware_emu.mcu import I2CSlave

    class Slave(I2CSlave):
        def i2c_address(self, read, cycle):
            return True

        def i2c_write(self, byte, cycle):
            return slave_acks

    m = MCU()
    m.i2c.attach(0x21, Slave())
    trc = str(tmp_path / f"i2c{slave_acks}.trc")
    m.load(None)
    m.power_on()
    m.trace_to(trc)
    s = m.sfr
    s.I2CBRG = 66
    s.I2CCON = 0x8000
    ackstat = []
    for op in ("SEN", 0x42, 0x5A, "PEN"):
        if op in ("SEN", "PEN"):
            s.set_field("I2CCON", op, 1)
        else:
            s.I2CTRN = op
        m.run_until(m.now + 1000)     # a byte takes 18 half-periods of ~37 cycles (663)
        assert m.i2c._op is None
        if not isinstance(op, str):
            ackstat.append(s.I2CSTAT.ACKSTAT)
    m.stop_trace()
    sda, scl, scl_rises, levels = 1, 1, 0, []
    for r in read_trace(trc):
        if r.name == "sig.SDA":
            sda = r.value
        elif r.name == "sig.SCL":
            if r.value == 1 and scl == 0:
                scl_rises += 1
                if scl_rises in (9, 18):     # START has no rise: the 9th and 18th are the ACK slots
                    levels.append(sda)
            scl = r.value
    return levels, ackstat


def test_i2c_ack_slot_is_drawn_low_on_ack_and_high_on_nack(tmp_path):
    # address ACKed by the slave both times; the data byte ACKed, then NACKed: the VCD's SDA in
    # the 9th bit must follow ACKSTAT (0 = ACK = SDA low), not always read as ACK
    assert _sda_at_ack_sample(tmp_path, True) == ([0, 0], [0, 0])
    assert _sda_at_ack_sample(tmp_path, False) == ([0, 1], [0, 1])


def test_differ_reports_one_inserted_early_event_as_one_extra_not_every_later_one_moved():
    # T1 every 500 cycles; the actual run has one extra T1 flag (and its ISR) at cycle 50. k-th
    # with k-th matching called all 3 expected flags and entries moved; aligned, it is 2 extras.
    exp = []
    for c in (500, 1000, 1500):
        exp += [f"{c} FLAG irq.T1 1", f"{c + 4} ISR_ENTER irq.T1 1", f"{c + 40} ISR_EXIT irq.T1 0"]
    act = ["50 FLAG irq.T1 1", "54 ISR_ENTER irq.T1 1", "90 ISR_EXIT irq.T1 0"] + exp
    out = diff_traces(exp, act)
    assert out == ["extra: FLAG irq.T1 1 #1 at cycle 50", "extra: ISR_ENTER irq.T1 1 #1 at cycle 54",
                   "extra: ISR_EXIT irq.T1 0 #1 at cycle 90"], out
    # and a real shift still reads as moves: every ISR entry 4 cycles later
    shifted = [line.replace("4 ISR_ENTER", "8 ISR_ENTER") for line in exp]
    out = diff_traces(exp, shifted)
    assert out == [f"moved: ISR_ENTER irq.T1 1 #{k}: cycle {c + 4} -> {c + 8} (+4)"
                   for k, c in ((1, 500), (2, 1000), (3, 1500))], out


def test_differ_reports_a_reordering_within_a_cycle():
    exp = ["100 FLAG irq.T1 1", "100 FLAG irq.T2 1", "200 FLAG irq.T3 1"]
    act = ["100 FLAG irq.T2 1", "100 FLAG irq.T1 1", "200 FLAG irq.T3 1"]
    out = diff_traces(exp, act)
    assert len(out) == 1 and out[0].startswith("order: ") and "at cycle 100" in out[0], out


def test_a_malformed_golden_line_is_named_with_its_file_and_line(tmp_path):
    from firmware_emu.mcu.trace.golden import GoldenFormatError
    chk = tmp_path / "g.chk"
    chk.write_text("# comment\n100 FLAG irq.T1 1\n10O FLAG irq.T2 1\n")
    with pytest.raises(GoldenFormatError, match=r"g\.chk line 3: '10O FLAG irq.T2 1' is not `cycle KIND name value`"):
        check_golden(str(chk), ["100 FLAG irq.T1 1"])
    for bad in ("100", "100 FLAG irq.T1", "100 FLAG irq.T1 x"):
        with pytest.raises(GoldenFormatError, match="actual line 1"):
            diff_traces(["100 FLAG irq.T1 1"], [bad])
