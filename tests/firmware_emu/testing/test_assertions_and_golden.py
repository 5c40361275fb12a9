"""The assertion helpers' messages (what moved and by how much) and the golden comparison's
first differing event, on traces of small firmwares with known timing."""
import pytest

from firmware_emu.mcu import IDLE, MCU, Wire
from firmware_emu.testing import (Trace, assert_bytes, assert_delay, assert_latency, assert_matches_golden,
                                  assert_no_missed, assert_no_overrun, assert_period, assert_service,
                                  assert_within, first_difference)

T1_PERIOD = 147_456          # PR1 = 2303 at 1:64


def _firmware(tmp_path, *, slip_at=None, gps_bytes=b"", t1_cycles=20, u2rx_enabled=True, name="fw"):
    """T1 every 20 ms (priority 3, `t1_cycles` long; its PR1 one count longer for the period
    after the `slip_at`-th match), UART2 at 57600 receiving `gps_bytes` from cycle 1000 (U2RX
    priority 2, 30 cycles a byte)."""
    m = MCU()
    s = m.sfr
    gps = Wire("gps", m.fcy_hz)
    m.uart2.connect(rx=gps)
    matches = [0]

    def main():
        s.PR1 = 2303
        s.IPC0.T1IP = 3
        s.IPC6.U2RXIP = 2
        s.IEC0.T1IE = 1
        s.IEC1.U2RXIE = 1 if u2rx_enabled else 0
        s.U2BRG = 7
        s.U2MODE = 0x8000
        s.T1CON = 0x8020
        while True:
            yield IDLE

    def t1():
        s.bit.T1IF = 0
        matches[0] += 1
        if slip_at is not None and matches[0] in (slip_at, slip_at + 1):
            s.PR1 = 2304 if matches[0] == slip_at else 2303
        yield t1_cycles

    def u2rx():
        s.bit.U2RXIF = 0
        m.uart2.read_byte()
        yield 30
    m.load(main, {"T1": t1, "U2RX": u2rx})
    path = tmp_path / f"{name}.trc"
    m.trace_to(str(path))
    m.power_on()
    if gps_bytes:
        m.sched.at(1000, lambda: gps.send_bytes(1000, gps_bytes, 57600))
    m.run_until(T1_PERIOD * 12 + 100)
    m.stop_trace()
    return m, Trace.load(path)


def test_a_period_that_moved_is_named_with_its_event_and_the_amount(tmp_path):
    _, t = _firmware(tmp_path, slip_at=5)
    t1 = t.irq("T1")
    assert_period(t1, T1_PERIOD, tol_cycles=64)            # within one timer count: passes
    with pytest.raises(AssertionError) as e:
        assert_period(t1, T1_PERIOD, tol_cycles=0)
    msg = str(e.value)
    # the 5th match (request 4) set PR1 = 2304: the period ending at request 5 is 2305 x 64
    assert msg.startswith("T1 period 147520 cycles at event 5, expected 147456 +- 0 (request at cycle "
                          f"{T1_PERIOD * 6 + 64}, 0.120009 s; "), msg
    assert "moved by +64; 1 of 11 periods outside" in msg


def test_a_latency_percentile_over_its_bound_says_which_and_how_far(tmp_path):
    # T1 (priority 3, 400 cycles) holds off U2RX (priority 2): a byte arriving during T1 waits
    _, t = _firmware(tmp_path, gps_bytes=bytes(range(256)) * 8, t1_cycles=400)
    u2 = t.irq("U2RX")
    worst = int(u2.latencies.max())
    assert 100 < worst <= 4 + 400 + 3 + 4       # at most T1's whole run (entry, body, RETFIE) + its own entry
    p99 = u2.percentile(u2.latencies, 99)
    assert assert_latency(u2, max_cycles=worst) == worst
    with pytest.raises(AssertionError) as e:
        assert_latency(u2, max_cycles=p99 - 1, percentile=99)
    assert str(e.value).startswith(f"U2RX latency p99 {p99} cycles > {p99 - 1} (max {worst} at cycle "), str(e.value)
    with pytest.raises(AssertionError, match=f"^U2RX latency max {worst} cycles > 10 "):
        assert_latency(u2, max_cycles=10)
    with pytest.raises(AssertionError, match="^T1 service time max 407 cycles > 100"):
        assert_service(t.irq("T1"), max_cycles=100)              # entry 4 + 400 + RETFIE 3


def test_overruns_and_missed_interrupts_are_reported_with_when_and_how_many(tmp_path):
    _, t = _firmware(tmp_path, gps_bytes=bytes(12), u2rx_enabled=False)     # nobody reads UART2
    with pytest.raises(AssertionError, match=r"^UART2 receive overrun \(OERR\) at cycle \d+, .* s: \d+ words lost"):
        assert_no_overrun(t, "UART2")
    assert assert_no_overrun(t, "UART1") == 0
    assert assert_no_missed(t.irq("T1")) == 0


def test_delays_bytes_and_values(tmp_path):
    fcy = 7_372_800
    assert assert_delay(0, fcy // 2, fcy_hz=fcy, max_s=0.5, what="stop") == 0.5
    with pytest.raises(AssertionError, match=r"^motor stop 520\.000 ms > 500 ms \(late by 20\.000 ms"):
        assert_delay(0, round(0.52 * fcy), fcy_hz=fcy, max_s=0.5, what="motor stop")
    with pytest.raises(AssertionError, match="^motor stop: never happened"):
        assert_delay(0, None, fcy_hz=fcy, max_s=0.5, what="motor stop")
    with pytest.raises(AssertionError, match=r"^U2RX differ at byte 2: 0x01, expected 0x02 \(4 bytes, expected 4\)"):
        assert_bytes(b"\xb5\x62\x01\x07", b"\xb5\x62\x02\x07", what="U2RX")
    with pytest.raises(AssertionError, match="^U2RX: 3 bytes, expected 4"):
        assert_bytes(b"\xb5\x62\x01", b"\xb5\x62\x01\x07", what="U2RX")
    with pytest.raises(AssertionError, match=r"^T1 duty 5\.1 %, expected 5 \+- 0\.05 \(moved by \+0\.1"):
        assert_within(5.1, 5.0, 0.05, what="T1 duty", unit="%")


def test_a_golden_trace_names_the_first_differing_event(tmp_path):
    _, t = _firmware(tmp_path, name="a")
    golden = tmp_path / "t1.chk"
    kinds = ("FLAG", "ISR_ENTER", "ISR_EXIT")
    assert_matches_golden(t, golden, kinds=kinds, regenerate=True)
    assert_matches_golden(t, golden, kinds=kinds)                   # the same run: no difference
    _, moved = _firmware(tmp_path, slip_at=5, name="b")
    with pytest.raises(AssertionError) as e:
        assert_matches_golden(moved, golden, kinds=kinds)
    head, *detail = str(e.value).splitlines()
    # T1's 6th request moved 64 cycles later: its FLAG (after 5 x FLAG, ENTER, clear, EXIT) is
    # the first event that differs
    assert head == (f"trace differs from {golden} at event 20: expected `{6 * T1_PERIOD} FLAG irq.T1 1`, "
                    f"got `{6 * T1_PERIOD + 64} FLAG irq.T1 1`")
    assert f"moved: FLAG irq.T1 1 #6: cycle {6 * T1_PERIOD} -> {6 * T1_PERIOD + 64} (+64)" in detail
    assert first_difference(["1 A x 1", "2 A x 1"], ["1 A x 1"]) == (1, "2 A x 1", None)
    with pytest.raises(AssertionError, match="is missing: run with MCU_GOLDEN_REGEN=1"):
        assert_matches_golden(t, tmp_path / "none.chk")
