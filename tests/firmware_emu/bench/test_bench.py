"""The bench wired around stand-in devices and firmware (tests/firmware_emu/bench/standins.py):
the peer slot's batching, taps, faults, error statistics, determinism, and the same bytes with
the plant over a pty and with the pacer locked to the wall clock."""
import json
import math

import pytest

from firmware_emu.bench.kernel.bench import Bench
from firmware_emu.bench.kernel.pacer import Pacer
from firmware_emu.bench.outputs.run import write_summary
from firmware_emu.bench.kernel.scenario import load_scenario, scenario_from_dict
from firmware_emu.bench.outputs.summary import without_wall
from plant.config import ScenarioError
from protocol import camera, link, ubx

from .standins import StandInBoard

ALL_TAPS = ("radio-down", "radio-down@gondola", "radio-up", "radio-up@ground", "gps", "camera")


def _bench(tmp_path, scenario=None, tag="a", **kw):
    scenario = scenario or load_scenario("checkout", duration_s=6.0)
    taps = {s: str(tmp_path / f"{tag}-{s}.bin") for s in ALL_TAPS}
    return Bench(scenario, make_board=StandInBoard, taps=taps, **kw), taps


def _read(taps):
    return {s: open(p, "rb").read() for s, p in taps.items()}


def test_taps_record_each_stream_and_parse_clean(tmp_path):
    b, taps = _bench(tmp_path)
    b.run()
    b.close()
    data = _read(taps)
    down = link.LinkParser("down")
    pk = down.feed(data["radio-down"]) + down.finish()
    # 6 s of 50 Hz IMU packets: the first at the first T1 match (20 ms), the last may still be on
    # the line at the end, so 299 or 300
    assert len(pk) in (299, 300) and {p.name for p in pk} == {"IMU"}
    assert data["radio-down"] == data["radio-down@gondola"], "the stand-in radio has no faults"
    up = link.LinkParser("up")
    cmds = up.feed(data["radio-up"]) + up.finish()
    assert data["radio-up"] == data["radio-up@ground"]
    # MOTORS at 10 Hz from 5.0 s: 5.0 .. 5.9 s have arrived, the one sent at 6.0 s is still on the line
    assert [p.name for p in cmds].count("MOTORS") == 10
    cam = camera.CameraParser()
    assert len(cam.feed(data["camera"]) + cam.finish()) == 300
    gp = ubx.UbxParser()
    assert len(gp.feed(data["gps"]) + gp.finish()) == 24


def test_the_peer_gets_bytes_in_10_ms_slices_stamped_with_the_slice_end(tmp_path):
    b, _ = _bench(tmp_path)
    chunks = []
    orig = b.peer.feed_radio

    def spy(data, t_s):
        chunks.append((t_s, len(data)))
        orig(data, t_s)
    b.peer.feed_radio = spy
    b.run(1.0)
    b.close()
    times = [t for t, _ in chunks]
    assert all(abs(t / 0.01 - round(t / 0.01)) < 1e-9 for t in times), "on the 10 ms grid"
    assert sum(n for _, n in chunks) == b.slot.radio_in.bytes


def test_a_command_reaches_the_firmware_and_its_thrust_reaches_the_plant(tmp_path):
    s = scenario_from_dict({"duration_s": 4.0, "airship": {"ballast_kg": 2.25},
                            "script": [{"at_s": 1.0, "command": "MOTORS",
                                        "fields": {"motor1_permille": 1000, "motor2_permille": 1000}}]})
    b = Bench(s, make_board=StandInBoard)
    b.run()
    b.close()
    assert b.board.command == (1000, 1000)
    assert b.feed.newest.thrust_n == (2.0, 2.0)
    # 2 x 2 N for ~3 s pushes the airship forward (north): x grows from 0
    assert b.feed.newest.position_ned_m[0] > 0.05


def test_same_scenario_and_seed_give_byte_identical_taps_and_summary(tmp_path):
    out = []
    for run in ("first", "second"):
        d = tmp_path / run          # same file names, so the summaries' tap entries match too
        d.mkdir()
        b, taps = _bench(d)
        b.run()
        s = b.summary(wall_s=1.0)
        b.close()
        out.append((_read(taps), json.dumps(without_wall(s), sort_keys=True)))
    assert out[0][0] == out[1][0]
    assert out[0][1] == out[1][1]


def test_a_different_seed_changes_the_wind_and_so_the_bytes(tmp_path):
    s1 = load_scenario("checkout", ["wind.model=\"thesis_random\"", "wind.speed_mps=3.0"], duration_s=6.0, seed=1)
    s2 = load_scenario("checkout", ["wind.model=\"thesis_random\"", "wind.speed_mps=3.0"], duration_s=6.0, seed=2)
    b1, t1 = _bench(tmp_path, s1, "s1")
    b2, t2 = _bench(tmp_path, s2, "s2")
    for b in (b1, b2):
        b.run()
        b.close()
    assert _read(t1)["camera"] != _read(t2)["camera"]


def test_plant_over_a_pty_gives_the_same_taps_as_in_process(tmp_path):
    s = load_scenario("checkout", duration_s=3.0)
    b1, t1 = _bench(tmp_path, s, "inproc")
    b2, t2 = _bench(tmp_path, s, "pty", plant="pty")
    for b in (b1, b2):
        b.run()
        b.close()
    assert _read(t1) == _read(t2)
    assert b2.summary(1.0)["plant"]["driver"] == "pty"


def test_a_paced_run_feeds_its_peer_exactly_as_a_fast_run(tmp_path):
    s = load_scenario("checkout", duration_s=1.0)
    b1, t1 = _bench(tmp_path, s, "fast")
    b1.run()
    b1.close()
    b2, t2 = _bench(tmp_path, s, "paced")
    pacer = Pacer(speed=20.0)         # 1 virtual second in 50 ms of wall time
    b2.run(pacer=pacer)
    b2.close()
    assert _read(t1) == _read(t2)
    assert pacer.slices >= 500, "2 ms slices"


def test_faults_switch_on_and_off_at_their_times(tmp_path):
    s = load_scenario("checkout", duration_s=3.0)
    s.data["faults"] = {"events": [{"at_s": 1.0, "until_s": 2.0, "target": "radio-down", "drop_every": 7}]}
    s = scenario_from_dict(s.data)
    b = Bench(s, make_board=StandInBoard)
    b.run()
    summary = b.summary(1.0)
    b.close()
    assert [(e["t_s"], e["state"]) for e in summary["faults"]["switched"]] == [(1.0, "on"), (2.0, "off")]
    peer = summary["links"]["radio-down"]["peer"]
    assert peer["bad"] > 0, "dropped bytes break packets, and the peer's parser counts them"
    # dropping every 7th byte breaks every 37-byte packet of the faulty second; the other two
    # seconds deliver theirs: 2 x 50, less the packet at each edge of the window that the fault
    # may catch and the last one still on the line at 3 s
    assert 97 <= peer["messages"]["IMU"] <= 100
    assert summary["board"]["radio_down_dropped"] > 0


def test_a_fault_for_an_unknown_target_or_setting_is_refused_before_the_run():
    s = load_scenario("checkout")
    s.data["faults"] = {"events": [{"at_s": 1.0, "target": "gps", "drop_every": 7}]}
    with pytest.raises(ScenarioError, match=r"faults.events\[0\].target: unknown target 'gps' \(known: radio-down\)"):
        Bench(scenario_from_dict(s.data), make_board=StandInBoard)
    s.data["faults"] = {"events": [{"at_s": 1.0, "target": "radio-down", "drop_evry": 7}]}
    with pytest.raises(ScenarioError, match=r"faults.events\[0\].drop_evry: unknown setting"):
        Bench(scenario_from_dict(s.data), make_board=StandInBoard)


def test_error_statistics_use_the_plant_truth_against_the_stated_references(tmp_path):
    s = load_scenario("checkout", ["groundstation.heading_reference_deg=10",
                                   "groundstation.position_reference_m=[1.0, 0.0]"], duration_s=2.0)
    b = Bench(s, make_board=StandInBoard)
    seen = []
    b.lockstep.recorders.append(seen.append)
    b.run()
    e = b.summary(1.0)["errors"]
    b.close()
    assert e["heading_deg"]["samples"] == len(seen) == 101, "one sample per 20 ms plant step, 0..2 s"
    # recomputed here from the same truth samples: equal to float rounding (1e-9)
    head = [((10.0 - t.heading_deg) + 180.0) % 360.0 - 180.0 for t in seen]
    dist = [math.hypot(1.0 - t.position_ned_m[0], -t.position_ned_m[1]) for t in seen]
    along = [(1.0 - t.position_ned_m[0]) * math.cos(t.yaw_rad) - t.position_ned_m[1] * math.sin(t.yaw_rad)
             for t in seen]
    assert e["heading_deg"]["mean"] == pytest.approx(sum(head) / len(head), abs=1e-9)
    assert e["heading_deg"]["max_abs"] == pytest.approx(max(map(abs, head)), abs=1e-9)
    assert e["position_m"]["rms"] == pytest.approx(math.sqrt(sum(d * d for d in dist) / len(dist)), abs=1e-9)
    assert e["position_m"]["final"] == pytest.approx(dist[-1], abs=1e-9)
    assert e["position_body_x_m"]["final"] == pytest.approx(along[-1], abs=1e-9)
    # and the numbers are the physical situation: facing north, about 1 m short of the point
    assert 9.0 < e["heading_deg"]["mean"] < 11.0 and 0.9 < dist[-1] < 1.1
    assert e["references"] == {"heading_deg": 10.0, "position_ned_m": [1.0, 0.0]}


def test_summary_holds_what_the_command_contract_asks_and_is_valid_json(tmp_path):
    b, _ = _bench(tmp_path)
    b.run(2.0)
    s = b.summary(wall_s=0.5)
    b.close()
    assert s["simulated_s"] == 2.0 and s["real_time_factor"] == pytest.approx(4.0)
    for key in ("links", "interrupts", "cpu", "overruns", "errors", "plant"):
        assert key in s
    t1 = s["interrupts"]["T1"]
    assert t1["count"] == 99 or t1["count"] == 100
    assert {"count", "latency_max_cycles", "latency_p99_cycles", "max_nesting", "cpu_load", "missed"} <= set(t1)
    # the firmware's count as its last IMU packet reported it: the HEARTBEAT of 1.0 s (the one of
    # 2.0 s is still on the line)
    assert s["links"]["radio-up"]["firmware"] == {"good": 1, "bad": 0}
    assert s["plant"]["truth_future_requests"] == 0
    path = write_summary(s, str(tmp_path / "out"))
    assert json.load(open(path))["simulated_s"] == 2.0
    assert not any(isinstance(v, float) and not math.isfinite(v) for v in s["cpu"].values())


def test_the_vcd_holds_the_mcu_waveforms(tmp_path):
    vcd = tmp_path / "run.vcd"
    b, _ = _bench(tmp_path, vcd=str(vcd))
    b.run(0.1)
    b.close()
    text = vcd.read_text()
    assert "$timescale" in text and " T1_ISR $end" in text and " U1TX_byte $end" in text
    assert (tmp_path / "run.gtkw").exists(), "the GTKWave save file beside the VCD"


def test_the_vcd_has_the_esc_pulses(tmp_path):
    vcd = tmp_path / "run.vcd"
    b = Bench(load_scenario("checkout"), vcd=str(vcd))       # the gondola's firmware drives the PWM
    b.run(0.1)
    b.close()
    text = vcd.read_text()
    # the ESC pulses (PWM1H, PWM2H): one a frame of 20 ms (50 Hz, thesis 4.1.3), 1-2 ms high
    # (an RC ESC's pulse); times in ns, so the frame is exact to the 1 ns rounding
    names, edges, t = {}, {}, None
    for line in text.splitlines():
        if line.startswith("$var"):
            f = line.split()
            names[f[3]] = f[4]
        elif line.startswith("#"):
            t = int(line[1:])
        elif line[:1] in "01" and names.get(line[1:]) in ("PWM1H", "PWM2H"):
            edges.setdefault(names[line[1:]], []).append((t, line[0]))
    assert set(edges) == {"PWM1H", "PWM2H"}
    for pin, changes in edges.items():
        rises = [t for t, v in changes if v == "1"]
        falls = [t for t, v in changes if v == "0" and t > rises[0]]
        assert len(rises) == 5, (pin, rises)            # 0.1 s of 20 ms frames
        assert all(abs(b - a - 20_000_000) <= 1 for a, b in zip(rises, rises[1:])), (pin, rises)
        assert all(1_000_000 <= f - r <= 2_000_000 for r, f in zip(rises, falls)), (pin, rises, falls)
