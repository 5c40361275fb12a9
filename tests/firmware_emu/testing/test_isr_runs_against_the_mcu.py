"""The ISR runs rebuilt from a trace (mcu/trace/isr_instances.py, testing.IrqTiming) against the
MCU model's own statistics of the same run: counts, latencies, service times, nesting, missed."""
import pytest

import firmware_emu.mcu as M
from firmware_emu.mcu import IDLE, MCU
from firmware_emu.testing import Trace
from tests.firmware_emu.mcu.random_firmware import scenario


def _ours(t, name):
    q = t.irq(name)
    done = ~q.cut
    lat = q.latencies
    return {"count": q.count, "missed": len(q.missed),
            "latency_min_cycles": int(lat.min()) if len(lat) else None,
            "latency_max_cycles": int(lat.max()) if len(lat) else None,
            "latency_p99_cycles": q.percentile(lat, 99),
            "latency_mean_cycles": float(lat.mean()) if len(lat) else None,
            "max_nesting": int(q.depth.max()) if len(lat) else 0,
            "service_cycles_max": int(q.service[done].max()) if done.any() else 0,
            "service_cycles_total": int(q.service[done].sum())}


def test_random_firmware_runs_agree_with_the_mcu_statistics_exactly(tmp_path):
    # random firmware: every priority, nesting to depth 40 (ISRs lower their IPL), NSTDIS, DISI,
    # software-raised flags, waits, resets. A run the trace cannot see whole (taken but still in
    # its entry latency, or still in service, when the trace stops) is counted by the MCU's
    # statistics and not here, so those seeds are compared on what is complete.
    compared = 0
    for seed in range(48):
        path = tmp_path / f"{seed}.trc"
        _, st, _, _ = scenario(M, seed, str(path))
        t = Trace.load(path)
        clean = not t.runs.cut.any()
        if clean:
            compared += 1
            assert t.max_nesting == st["max_nesting"], seed
        for name, row in st["sources"].items():
            if name not in t.sources:
                assert row["count"] == 0, (seed, name)
                continue
            ours = _ours(t, name)
            for key in ("count", "missed", "latency_min_cycles", "latency_max_cycles", "latency_p99_cycles"):
                assert ours[key] == row[key], (seed, name, key)
            if row["latency_mean_cycles"] is not None:
                assert ours["latency_mean_cycles"] == pytest.approx(row["latency_mean_cycles"], rel=1e-12)
            if clean:
                for key in ("max_nesting", "service_cycles_max", "service_cycles_total"):
                    assert ours[key] == row[key], (seed, name, key)
            else:
                assert ours["max_nesting"] <= row["max_nesting"]
                assert ours["service_cycles_total"] <= row["service_cycles_total"]
    assert compared >= 20, "enough seeds end with nothing in service to compare the rest exactly"


def _two_level_mcu(tmp_path, t2_at):
    """T1 (priority 3) requested at cycle 1000, T2 (priority 5) at `t2_at`; each ISR 40 cycles."""
    m = MCU()
    s = m.sfr

    def isr(src):
        def run():
            m.irq.clear_flag(m.irq[src])
            yield 40
        return run

    def main():
        s.IPC0.T1IP = 3
        s.IPC1.T2IP = 5
        s.IEC0.T1IE = 1
        s.IEC0.T2IE = 1
        while True:
            yield IDLE
    m.load(main, {"T1": isr("T1"), "T2": isr("T2")})
    path = tmp_path / f"two{t2_at}.trc"
    m.trace_to(str(path))
    m.power_on()
    m.sched.at(1000, lambda: m.irq.raise_flag(m.irq["T1"]))
    m.sched.at(t2_at, lambda: m.irq.raise_flag(m.irq["T2"]))
    m.run_until(3000)
    m.stop_trace()
    return m, Trace.load(path)


def test_a_preemption_during_the_entry_latency_nests_the_preemptor_and_moves_the_vector(tmp_path):
    # T2 arrives 2 cycles into T1's 4-cycle entry: the CPU stacks T1 (in its entry), takes T2
    # (depth 2), returns, and T1 spends its last 2 entry cycles; T1's first instruction is at
    # 1000 + 2 + (4 + 40 + 3) + 2 = 1051, so the trace shows T2's whole run before T1's ENTER
    m, t = _two_level_mcu(tmp_path, 1002)
    t1, t2 = t.irq("T1"), t.irq("T2")
    assert list(t2.vectors) == [1002] and list(t2.entries) == [1006] and list(t2.depth) == [2]
    assert list(t1.vectors) == [1000] and list(t1.entries) == [1051] and list(t1.preemptions) == [1]
    assert t1.preempted_by == [["T2"]]
    st = m.stats().sources
    assert list(t1.latencies) == [st["T1"].latency_max_cycles] == [51]
    assert list(t1.service) == [st["T1"].service_cycles_total] == [4 + 40 + 3]
    assert st["T2"].max_nesting == 2 and t.max_nesting == m.stats().max_nesting == 2


def test_a_preemption_in_the_body_is_nested_and_excluded_from_the_service_time(tmp_path):
    m, t = _two_level_mcu(tmp_path, 1020)
    t1, t2 = t.irq("T1"), t.irq("T2")
    assert list(t1.entries) == [1004] and list(t2.vectors) == [1020] and list(t2.depth) == [2]
    assert list(t1.exits) == [1004 + 40 + 3 + (4 + 40 + 3)]
    assert list(t1.service) == [m.stats().sources["T1"].service_cycles_total] == [47]
    assert list(t1.preemptions) == [1] and list(t2.preemptions) == [0]
