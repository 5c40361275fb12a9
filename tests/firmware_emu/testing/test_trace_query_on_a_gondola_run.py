"""The query API on a real gondola run: it agrees with the summary, the taps and the firmware's
timing constants exactly."""
import numpy as np
import pytest

from firmware_emu.firmware.motors import PTPER_50HZ, PWM_COUNT_CYCLES, STOP_COUNTS
from firmware_emu.testing import TraceQueryError

from .runs import CHECKOUT

T1_PERIOD_CYCLES = 147_456          # 20 ms at 7.3728 MHz: (PR1 + 1) x 64 (firmware/boot.py)


@pytest.fixture
def run(airship_rig):
    return airship_rig(**CHECKOUT)


def test_every_source_agrees_with_the_summary_exactly(run):
    t = run.trace
    rows = run.summary["interrupts"]
    elapsed = run.summary["cpu"]["elapsed_cycles"]
    assert set(rows) <= set(t.sources) | {"T3"}
    for name, row in rows.items():
        if row["count"] == 0:
            continue
        q = t.irq(name)
        assert q.count == row["count"], name
        assert int(q.latencies.max()) == row["latency_max_cycles"], name
        assert q.percentile(q.latencies, 99) == row["latency_p99_cycles"], name
        assert float(q.latencies.mean()) == pytest.approx(row["latency_mean_cycles"], rel=1e-12), name
        assert int(q.depth.max()) == row["max_nesting"], name
        assert int(q.service.max()) == row["service_cycles_max"], name
        assert q.service.sum() / elapsed == pytest.approx(row["cpu_load"], rel=1e-12), name
        assert len(q.missed) == row["missed"], name
    assert t.max_nesting == run.summary["cpu"]["max_nesting"]


def test_the_cpu_load_from_main_s_idle_time_is_the_summary_s(run):
    t = run.trace
    idle = t.main_idle()
    cpu = run.summary["cpu"]
    assert idle.total == round(cpu["idle_share"] * cpu["elapsed_cycles"])
    starts, load = t.cpu_load(window_s=0.1)
    assert len(starts) == 30 and np.all((load > 0) & (load < 1))
    assert load.mean() == pytest.approx(cpu["load"], rel=1e-9)       # equal windows: mean = total


def test_the_lines_carry_the_taps_bytes(run):
    t = run.trace
    end = t.end_cycle
    for pin, stream in (("U1TX", "radio-down@gondola"), ("U1RX", "radio-up"), ("U2RX", "gps"), ("U2TX", "gps-tx")):
        line = t.line(pin).ended_by(end)          # a tap has a byte once its stop bit is over
        assert line.data == run.taps[stream].data, pin
    assert len(run.taps["gps"].data) > 1000 and len(run.taps["radio-up"].data) == 20
    # the UART took in what the sender put on its pin (same baud: no framing errors)
    rx = t.received("UART2")
    assert rx.data == t.line("U2RX").ended_by(end).data and not rx.framing_errors.any()


def test_line_timing_is_the_brg_s_and_the_sender_s(run):
    t = run.trace
    u1 = t.line("U1TX")
    assert set(u1.bit_cycles.tolist()) == {64.0}             # 16 (U1BRG + 1), U1BRG = 3: 115200
    assert set(u1.baud.tolist()) == {115200.0}
    assert np.all(u1.stop_cycles - u1.start_cycles == 9 * 64)
    gps = t.line("U2RX")
    assert set(gps.bit_cycles.tolist()) == {128.0}           # the receiver's 57600
    assert np.all(np.diff(gps.start_cycles)[:20] >= 1280)    # frames never overlap
    bursts = gps.bursts()
    assert 9 <= len(bursts) <= 11                            # 4 Hz from 0.55 s
    assert all(b - a < 0.05 * t.fcy_hz for a, b in bursts)   # an epoch takes < 50 ms at 57600


def test_timer_periods_and_the_esc_pulses_are_the_firmware_s(run):
    t = run.trace
    t1 = t.irq("T1")
    assert set(t1.periods.tolist()) == {T1_PERIOD_CYCLES}
    assert t.seconds(t1.periods[0]) == pytest.approx(0.020, abs=1e-12)
    starts, widths = t.pin("PWM1H").pulses()
    assert set(np.diff(starts).tolist()) == {(PTPER_50HZ + 1) * PWM_COUNT_CYCLES}     # 20 ms frames
    assert set(widths.tolist()) == {STOP_COUNTS * PWM_COUNT_CYCLES}                   # 1.0004 ms: stop


def test_peripherals_fifos_and_busy_waits(run):
    t = run.trace
    u2 = t.peripheral("UART2")
    assert len(u2.flags["U2RX"].rises) == len(t.line("U2RX").ended_by(t.end_cycle))  # a flag per word
    assert "OERR" not in u2.events
    i2c = t.peripheral("I2C")
    assert {"TX", "RX"} <= set(i2c.events) and 0x43 in i2c.events["TX"].values     # the compass's read address
    c, depth = t.fifo("UART2", "RX")
    assert depth.min() == 0 and depth.max() == 1         # the GPS ISR empties each word at once
    c, depth = t.fifo("UART1", "TX")
    assert depth.min() == 0 and depth.max() == 4         # the U1TX ring fills the 4-word buffer
    waits = t.busy_waits("main")
    assert len(waits) > 0 and set(waits.labels) == {"main.MI2CIF"}    # the compass set-up at boot


def test_queries_name_what_is_missing(run):
    with pytest.raises(TraceQueryError, match="no interrupt source 'INT2' .*T1"):
        run.trace.irq("INT2")
    with pytest.raises(TraceQueryError, match="no pin 'RB9'"):
        run.trace.pin("RB9")


def test_tracing_with_the_probes_changes_nothing_the_run_produces(run, airship_rig):
    # the wire listeners and the wrapped routines only watch: the same taps and summary untraced
    from firmware_emu.bench.outputs.summary import without_wall
    plain = airship_rig(**dict(CHECKOUT, trace=False, vcd=False, timeline=False))
    assert plain.trace_path is None
    for stream, tap in run.taps.items():
        assert tap.data == plain.taps[stream].data, stream
    a, b = without_wall(run.summary), without_wall(plain.summary)
    a.pop("outputs", None), b.pop("outputs", None)
    assert a == b
    assert run.trace.arrays.last_cycle >= run.trace.end_cycle
