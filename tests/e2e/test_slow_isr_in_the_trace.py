"""An artificially slow T1 (gondola.slow_routine) overruns UART2: the trace says when, and whom to
blame, which the summary's counters cannot (tests/e2e/test_gondola_runs.py checks the counters)."""
import numpy as np
import pytest

from firmware_emu.testing import assert_latency, assert_no_overrun

GPS_FIFO_CYCLES = 5 * 10 * 7_372_800 // 57_600    # 4 FIFO words + the shift register at 57600: 6400
SLOW = dict(duration_s=2.0, trace=True, timeline=True, taps=["gps"],
            overrides=["gondola.slow_routine=\"T1\"", "gondola.slow_routine_cycles=20000",
                       "gps.time_to_first_fix_s=0.5"])


def test_the_overrun_is_reported_with_its_cycle_and_count(airship_rig):
    run = airship_rig("checkout", **SLOW)
    t = run.trace
    with pytest.raises(AssertionError, match=r"^UART2 receive overrun \(OERR\) at cycle \d+, .* s: \d+ words lost"):
        assert_no_overrun(t, "UART2")
    assert len(t.events("UART2.OERR")) == run.summary["overruns"]["uart2_oerr"] > 0


def test_each_overrun_happens_while_the_slow_t1_holds_the_cpu(airship_rig):
    run = airship_rig("checkout", **SLOW)
    t = run.trace
    t1 = t.irq("T1")
    oerr = t.events("UART2.OERR").cycles
    k = np.searchsorted(t1.vectors, oerr, "right") - 1
    assert np.all(k >= 0) and np.all(oerr < t1.exits[k]), "inside a T1 run"
    assert np.all(t1.service[~t1.cut] > 20_000)
    # U2RX (priority 2, below T1's 3) waited longer than the FIFO lasts
    with pytest.raises(AssertionError, match=r"^U2RX latency max \d+ cycles > 6400 "):
        assert_latency(t.irq("U2RX"), max_cycles=GPS_FIFO_CYCLES)
    # and the firmware's own GPS parser saw the damage
    assert run.summary["links"]["gps"]["firmware"]["uart_overruns"] > 0


def test_the_timeline_shows_the_slow_t1_over_the_gps_isr(airship_rig):
    import json
    run = airship_rig("checkout", **SLOW)
    events = json.loads(run.timeline.read_text())["traceEvents"]
    t1 = [ev for ev in events if ev.get("cat") == "isr" and ev["name"] == "T1"]
    assert t1 and min(ev["dur"] for ev in t1 if not ev["args"].get("cut")) > 20_000 / 7.3728    # us
    missed = [ev for ev in events if ev["ph"] == "i" and ev["name"] == "U2RX missed"]
    assert len(missed) == len(run.trace.irq("U2RX").missed) > 0
