"""Throughput of the ground station's sans-IO core on a synthetic mixed radio + camera stream.

The stream is what the gondola and the tracker send: IMU at 50 Hz and GPS at 4 Hz on the radio,
TRACK at 50 Hz on the camera line, each byte arriving at its 115200-baud time. It is fed the way
the live driver does (everything that arrived in each 5 ms poll, then tick), one packet per feed
(a bench delivering whole packets), and byte by byte (a bench delivering each UART byte), with
both controllers on; with and without logging to memory. Figures: packets per second and the
real-time factor (simulated seconds per wall second) on one core. Reference in the same process:
protocol's bare parsers fed the same chunks (the floor any core on them pays), as a ratio.
The machine is shared and has 2 cores: figures are noisy; compare the ratios.

    .venv/bin/python benchmarks/bench_gs.py [SIMULATED_SECONDS]
"""
import io
import sys
import time

from protocol import camera as camera_proto
from protocol import link
from protocol.camera import CameraParser
from protocol.link import LinkParser
from protocol.log import LogWriter

from groundstation.clock import ManualClock
from groundstation.config import GroundStationConfig
from groundstation.core.station import GroundStation

BYTE_S = 10 / 115200   # 8N1: ten bit times per byte


def synthetic_streams(seconds: float):
    """(radio, camera): lists of (arrival time of the byte, byte value) in time order."""
    radio, cam = [], []
    line_free = {"radio": 0.0, "camera": 0.0}

    def send(line, out, t, packet):
        start = max(t, line_free[line])
        for i, b in enumerate(packet):
            out.append((start + (i + 1) * BYTE_S, b))
        line_free[line] = start + len(packet) * BYTE_S

    n = int(seconds * 50)
    for k in range(n):
        t = k * 0.02
        send("radio", radio, t, link.encode("IMU", seq=k & 0xFF, status=3, tick=k & 0xFFFF,
                                            accel_x_raw=500 + k % 30, accel_y_raw=512,
                                            gyro_raw=512 + k % 9, gyro_temp_raw=520,
                                            vane_raw=(k * 3) % 1024,
                                            compass_tenths_deg=(3500 + k) % 3600,
                                            anemo_period_ticks=15000, motor1_permille=100,
                                            motor2_permille=-100, cmd_good=(k // 5) & 0xFFFF, cmd_bad=0,
                                            gps_good=0, gps_bad=0, reset_cause=1,
                                            uart_overruns=0))
        if k % 12 == 0:
            send("radio", radio, t + 0.001, link.encode(
                "GPS", itow_ms=20 * k, lat_1e7deg=-339328000 + k % 100, lon_1e7deg=188644000,
                hmsl_mm=105000, hacc_mm=3000, vel_n_cms=5, vel_e_cms=-3, vel_d_cms=0,
                fix_type=3, num_sv=8))
        send("camera", cam, t + 0.003, camera_proto.encode(
            time_ms=20 * k, frame=k & 0xFFFF, x_px=480 + k % 40, y_px=505, vx_px_s=3,
            vy_px_s=-1, valid=1))
    radio.sort()
    cam.sort()
    return radio, cam


def chunk(stream, period_s):
    """Group bytes into what a poll every period_s would read: [(poll time, bytes)]."""
    out, current, edge = [], bytearray(), period_s
    for t, b in stream:
        while t > edge:
            out.append((edge, bytes(current)))
            current = bytearray()
            edge += period_s
        current.append(b)
    out.append((edge, bytes(current)))
    return out


def packets_of(stream, frame_sizes):
    """Whole packets with the arrival time of their last byte (a bench delivering packets)."""
    out, i = [], 0
    data = bytes(b for _, b in stream)
    while i < len(data):
        size = frame_sizes[data[i + 1]]
        out.append((stream[i + size - 1][0], data[i:i + size]))
        i += size
    return out


def merge(radio, cam):
    events = [(t, 0, d) for t, d in radio] + [(t, 1, d) for t, d in cam]
    events.sort(key=lambda e: (e[0], e[1]))
    return events


def run_core(events, log: bool, tick_every: bool = True):
    clock = ManualClock()
    config = GroundStationConfig.from_mapping({
        "heading_on": True, "position_on": True, "heading_reference_deg": 0.0,
        "tether_length_m": 20.0})
    gs = GroundStation(config, clock, LogWriter(io.BytesIO()) if log else None)
    feed_radio, feed_camera, tick = gs.feed_radio, gs.feed_camera, gs.tick
    t0 = time.perf_counter()
    for t, kind, data in events:
        if kind == 0:
            feed_radio(data, t)
        else:
            feed_camera(data, t)
        if tick_every:
            tick(t)
    tick(events[-1][0] + 0.001)
    wall = time.perf_counter() - t0
    snap = gs.snapshot()
    good = snap.radio_counters.good + snap.camera_counters.good
    assert snap.radio_counters.faulty == 0 and snap.camera_counters.faulty == 0
    # the stream is one a gondola could send (10 commands/s acknowledged, as the core sends)
    assert snap.radio_counters.implausible == 0 and snap.camera_counters.implausible == 0
    return wall, good


def run_parsers(events):
    radio, cam = LinkParser("down"), CameraParser()
    t0 = time.perf_counter()
    for _, kind, data in events:
        (radio if kind == 0 else cam).feed(data)
    return time.perf_counter() - t0


def best(fn, repeats=3):
    results = [fn() for _ in range(repeats)]
    return min(results, key=lambda r: r[0] if isinstance(r, tuple) else r)


def main():
    seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 120.0
    radio, cam = synthetic_streams(seconds)
    sizes = {0x49: link.IMU.frame_size, 0x47: link.GPS.frame_size, 0x54: camera_proto.TRACK.frame_size}
    polled = merge(chunk(radio, 0.005), chunk(cam, 0.005))
    per_packet = merge(packets_of(radio, sizes), packets_of(cam, sizes))
    per_byte_s = min(seconds, 20.0)     # byte by byte is slow: a shorter stretch
    per_byte = merge([(t, bytes((b,))) for t, b in radio if t <= per_byte_s],
                     [(t, bytes((b,))) for t, b in cam if t <= per_byte_s])
    n_packets = len(per_packet)
    print(f"stream: {seconds:g} simulated s, {n_packets} packets "
          f"({len(radio) + len(cam)} bytes), both controllers on")
    print(f"{'feeding':44s} {'packets/s':>11s} {'real-time x':>12s} {'us/packet':>10s}")
    parser_wall = best(lambda: run_parsers(polled))
    rows = []
    for label, events, log, sim_s in (
            ("5 ms polls + tick (live driver), no log", polled, False, seconds),
            ("5 ms polls + tick, logging to memory", polled, True, seconds),
            ("one packet per feed + tick, no log", per_packet, False, seconds),
            ("one packet per feed + tick, logging", per_packet, True, seconds),
            ("one byte per feed + tick, no log", per_byte, False, per_byte_s)):
        wall, good = best(lambda: run_core(events, log))
        rows.append((label, wall, good, sim_s))
        print(f"{label:44s} {good / wall:11.0f} {sim_s / wall:12.0f} {wall / good * 1e6:10.2f}")
    print(f"{'bare protocol parsers, 5 ms polls [reference]':44s} {n_packets / parser_wall:11.0f} "
          f"{seconds / parser_wall:12.0f} {parser_wall / n_packets * 1e6:10.2f}")
    print(f"core / bare parsers, 5 ms polls, no log: {rows[0][1] / parser_wall:.1f} x the parsers' time")


if __name__ == "__main__":
    main()
