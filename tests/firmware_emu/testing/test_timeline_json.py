"""The interrupt timeline (mcu/trace/perfetto_export.py) against the Trace Event Format's rules
and against the trace it came from."""
import json
from collections import defaultdict

import numpy as np
import pytest

from firmware_emu.mcu.trace.perfetto_export import FLAGS_TID, MAIN_TID, main

from .runs import CHECKOUT

PHASES = {"X", "i", "C", "M"}


@pytest.fixture
def run(airship_rig):
    return airship_rig(**CHECKOUT)


@pytest.fixture
def doc(run):
    with open(run.timeline) as f:
        return json.load(f)


def test_the_file_follows_the_trace_event_format(doc):
    assert doc["displayTimeUnit"] == "ns" and isinstance(doc["traceEvents"], list)
    names = {}
    for ev in doc["traceEvents"]:
        assert ev["ph"] in PHASES and isinstance(ev["pid"], int) and isinstance(ev["name"], str)
        if ev["ph"] == "M":
            assert ev["name"] in ("process_name", "thread_name", "thread_sort_index") and "args" in ev
            if ev["name"] == "thread_name":
                names[ev["tid"]] = ev["args"]["name"]
            continue
        assert isinstance(ev["ts"], (int, float)) and ev["ts"] >= 0
        if ev["ph"] == "X":
            assert isinstance(ev["tid"], int) and ev["dur"] >= 0       # a complete event: always closed
        elif ev["ph"] == "i":
            assert ev["s"] == "t" and ev["tid"] == FLAGS_TID
        elif ev["ph"] == "C":
            assert "tid" not in ev and all(isinstance(v, (int, float)) for v in ev["args"].values())
    # every track a slice is on is named; no B/E pairs that could be left open
    used = {ev["tid"] for ev in doc["traceEvents"] if ev["ph"] in ("X", "i")}
    assert used <= set(names) and names[MAIN_TID] == "main (IPL 0)"
    assert all(names[t] == f"IPL {t}" for t in used - {MAIN_TID, FLAGS_TID})


def test_slices_nest_properly_on_every_track(doc):
    by_tid = defaultdict(list)
    for ev in doc["traceEvents"]:
        if ev["ph"] == "X":
            t0 = round(ev["ts"] * 1000)                  # exact ns: written with 3 decimals
            by_tid[ev["tid"]].append((t0, t0 + round(ev["dur"] * 1000), ev["name"]))
    assert len(by_tid) >= 5
    for tid, slices in by_tid.items():
        slices.sort(key=lambda s: (s[0], -(s[1] - s[0])))
        stack = []
        for a, b, name in slices:
            while stack and stack[-1][1] <= a and not (stack[-1][0] == a == stack[-1][1]):
                stack.pop()
            if stack:
                assert b <= stack[-1][1], f"track {tid}: {name} [{a}, {b}] overlaps {stack[-1]}"
            stack.append((a, b, name))


def test_isr_slices_are_the_trace_s_runs_in_microseconds(run, doc):
    t = run.trace
    fcy = t.fcy_hz
    isr = [ev for ev in doc["traceEvents"] if ev.get("cat") == "isr"]
    counts = defaultdict(int)
    for ev in isr:
        counts[ev["name"]] += 1
    assert dict(counts) == {s: r["count"] for s, r in run.summary["interrupts"].items() if r["count"]}
    first_t1 = next(ev for ev in isr if ev["name"] == "T1")
    q = t.irq("T1")
    assert first_t1["args"]["vector_cycle"] == q.vectors[0] and first_t1["args"]["latency_cycles"] == q.latencies[0]
    assert first_t1["ts"] == pytest.approx(q.vectors[0] * 1e6 / fcy, abs=5e-4)          # us, to the ns
    assert first_t1["dur"] == pytest.approx((q.exits[0] - q.vectors[0]) * 1e6 / fcy, abs=1e-3)
    assert first_t1["tid"] == 3, "T1 runs at IPL 3 (the thesis's order, firmware/priorities.py)"
    lat = [ev["args"]["latency_cycles"] for ev in isr if ev["name"] == "U2RX"]
    assert max(lat) == run.summary["interrupts"]["U2RX"]["latency_max_cycles"]


def test_preemptions_are_drawn_where_the_trace_has_them(run, doc):
    runs = run.trace.runs
    evs = doc["traceEvents"]
    isr = {(ev["tid"], ev["ts"]): ev for ev in evs if ev.get("cat") == "isr"}
    pre = [ev for ev in evs if ev.get("cat") == "isr.preempted"]
    assert len(pre) == int(runs.preemptions.sum()) == int((runs.depth > 1).sum()) > 50
    for ev in pre:
        # the preempting run is a slice of its own, at a higher level, over the same interval
        child = [c for (tid, ts), c in isr.items() if ts == ev["ts"] and c["name"] == ev["args"]["by"]]
        assert len(child) == 1 and child[0]["tid"] > ev["tid"] and child[0]["dur"] == ev["dur"]
        assert child[0]["args"]["depth"] >= 2
    deep = [ev for ev in isr.values() if ev["args"]["depth"] >= 2]
    assert len(deep) == len(pre)


def test_counters_cpu_load_and_fifo_depth(run, doc):
    load = [ev["args"]["percent"] for ev in doc["traceEvents"] if ev["ph"] == "C" and ev["name"] == "CPU load"]
    assert len(load) == 3000                                            # 1 ms windows over 3 s
    assert all(0 <= v <= 100 for v in load)
    assert np.mean(load) / 100 == pytest.approx(run.summary["cpu"]["load"], abs=1e-6)
    fifo = [ev["args"]["words"] for ev in doc["traceEvents"] if ev["ph"] == "C" and ev["name"] == "UART1 TX FIFO"]
    assert min(fifo) == 0 and max(fifo) == 4
    flags = [ev for ev in doc["traceEvents"] if ev["ph"] == "i" and ev["name"] == "T1 flag"]
    assert len(flags) == len(run.trace.irq("T1").requests)


def test_main_s_track_has_its_idle_time_and_busy_waits(run, doc):
    main_ev = [ev for ev in doc["traceEvents"] if ev["ph"] == "X" and ev["tid"] == MAIN_TID]
    waits = [ev for ev in main_ev if ev["name"].startswith("wait ")]
    assert {ev["name"] for ev in waits} == {"wait MI2CIF"}
    idle_us = sum(ev["dur"] for ev in main_ev if ev["name"] == "idle")
    assert idle_us / 1e6 == pytest.approx(run.summary["cpu"]["idle_share"] * 3.0, rel=1e-6)


def test_the_command_writes_a_window_and_refuses_bad_input_in_one_line(run, tmp_path, capsys):
    out = tmp_path / "w.json"
    assert main([str(run.trace_path), str(out), "--from", "1.0", "--to", "1.1", "--no-flags"]) == 0
    evs = json.loads(out.read_text())["traceEvents"]
    ts = [ev["ts"] for ev in evs if ev["ph"] != "M"]
    assert ts and 1.0e6 <= min(ts) and max(ts) < 1.1e6
    assert not [ev for ev in evs if ev["ph"] == "i"]
    capsys.readouterr()
    assert main([str(run.trace_path), str(out), "--from", "2", "--to", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--to" in err
    bad = tmp_path / "bad.trc"
    bad.write_bytes(run.trace_path.read_bytes()[:1000 + 7])
    assert main([str(bad), str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "truncated" in err
