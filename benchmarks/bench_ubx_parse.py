"""UBX parse throughput: ours against pyubx2 on the same long mixed stream, in the same process.

The stream is what a receiver at 4 Hz sends the gondola, plus the host's CFG traffic: per epoch
NAV-POSLLH, NAV-VELNED, NAV-SOL, NAV-TIMEGPS; every 50th epoch an ACK-ACK and a CFG-RATE; 7
bytes of line noise (no 0xB5) every 100th epoch. Both parsers validate checksums and decode
every field; the frames each delivers are counted too.

Figures:
1. big chunks (the ground station's regime: whatever the port has): MB/s, ours and pyubx2's,
   and the ratio;
2. byte by byte (the gondola's UART2 RX interrupt calls ``feed(bytes([b]))`` per byte): bytes/s
   and the head-room over 57600 baud (5760 bytes/s).

Run: ``.venv/bin/python benchmarks/bench_ubx_parse.py [--mb 2] [--repeat 3]``. The machine is
shared: the speeds are the best of ``--repeat`` rounds; each round runs ours and pyubx2 back to
back and the ratio is the median of the rounds' ratios, the figure to compare.
"""
from __future__ import annotations

import argparse
import io
import random
import statistics
import sys
import time

from pyubx2 import UBX_PROTOCOL, VALCKSUM, UBXReader

from protocol import ubx


def make_stream(target_bytes: int, seed: int = 1) -> tuple[bytes, int]:
    rng = random.Random(seed)
    out = bytearray()
    frames = 0
    epoch = 0
    while len(out) < target_bytes:
        itow = 345_600_000 + 250 * epoch
        out += ubx.encode("NAV-POSLLH", iTOW=itow, lon=188_644_000 + rng.randint(-500, 500),
                          lat=-339_328_000 + rng.randint(-500, 500), height=132_500 + rng.randint(-900, 900),
                          hMSL=100_000 + rng.randint(-900, 900), hAcc=3500, vAcc=5200)
        out += ubx.encode("NAV-VELNED", iTOW=itow, velN=rng.randint(-50, 50), velE=rng.randint(-50, 50),
                          velD=rng.randint(-10, 10), speed=40, gSpeed=38, heading=rng.randint(0, 35_999_999),
                          sAcc=45, cAcc=1_500_000)
        out += ubx.encode("NAV-SOL", iTOW=itow, fTOW=rng.randint(-500_000, 500_000), week=1530, gpsFix=3,
                          flags=0x0D, ecefX=502_938_712, ecefY=171_836_122, ecefZ=-355_427_531, pAcc=420,
                          ecefVX=3, ecefVY=-2, ecefVZ=1, sAcc=45, pDOP=180, numSV=rng.randint(4, 12))
        out += ubx.encode("NAV-TIMEGPS", iTOW=itow, fTOW=0, week=1530, leapS=15, valid=7, tAcc=50)
        frames += 4
        if epoch % 50 == 0:
            out += ubx.encode("ACK-ACK", clsID=6, msgID=8)
            out += ubx.encode("CFG-RATE", measRate=250, navRate=1, timeRef=1)
            frames += 2
        if epoch % 100 == 99:
            out += bytes(rng.randrange(256) for _ in range(7)).replace(b"\xb5", b"\x00")
        epoch += 1
    return bytes(out), frames


def best_of(repeat: int, fn) -> tuple[float, object]:
    best, result = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - t0)
    return best, result


def ours_chunks(stream: bytes, chunk: int = 4096) -> int:
    p = ubx.UbxParser()
    n = 0
    for i in range(0, len(stream), chunk):
        n += len(p.feed(stream[i:i + chunk]))
    return n + len(p.finish())


def theirs(stream: bytes) -> int:
    # quitonerror=0: ignore (not log) its parse errors, as a ground station reading noise would.
    reader = UBXReader(io.BytesIO(stream), protfilter=UBX_PROTOCOL, validate=VALCKSUM, quitonerror=0)
    return sum(1 for raw, parsed in reader if parsed is not None)


def ours_bytewise(singles: list[bytes]) -> int:
    p = ubx.UbxParser()
    feed = p.feed
    n = 0
    for b in singles:
        out = feed(b)
        if out:
            n += len(out)
    return n


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mb", type=float, default=2.0, help="stream size in MB (default 2)")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    stream, frames = make_stream(int(args.mb * 1e6))
    mb = len(stream) / 1e6
    print(f"stream: {len(stream):,} bytes, {frames:,} UBX frames (NAV-POSLLH/VELNED/SOL/TIMEGPS, "
          f"ACK-ACK, CFG-RATE, line noise)")

    # Rounds interleave the parsers, so a burst of load from another job hits both alike; the
    # ratio is taken per round (ours and pyubx2 back to back) and its median reported.
    ours_t, whole_t, theirs_t = [], [], []
    for _ in range(args.repeat):
        t, n_ours = best_of(1, lambda: ours_chunks(stream))
        ours_t.append(t)
        t, n_whole = best_of(1, lambda: len(ubx.UbxParser().feed(stream)))
        whole_t.append(t)
        t, n_theirs = best_of(1, lambda: theirs(stream))
        theirs_t.append(t)
    assert n_ours == n_whole == frames, (n_ours, n_whole, frames)
    t_ours, t_whole, t_theirs = min(ours_t), min(whole_t), min(theirs_t)
    ratios = sorted(th / o for th, o in zip(theirs_t, ours_t))
    print(f"\n1. big chunks, checksums checked and every field decoded (best of {args.repeat} rounds)")
    print(f"   ours, 4 KiB chunks : {mb / t_ours:8.1f} MB/s  ({frames / t_ours:,.0f} frames/s)")
    print(f"   ours, one feed     : {mb / t_whole:8.1f} MB/s")
    print(f"   pyubx2 UBXReader   : {mb / t_theirs:8.2f} MB/s  ({frames / t_theirs:,.0f} frames/s)")
    print(f"   ratio ours/pyubx2  : {statistics.median(ratios):8.1f} x  (median of the rounds' "
          f"ratios; range {ratios[0]:.1f} .. {ratios[-1]:.1f})")
    print(f"   frames delivered   : ours {n_ours:,} of {frames:,}, pyubx2 {n_theirs:,}"
          + ("" if n_theirs == frames else
             "  (pyubx2 reads a noise byte '$' or 0xD3 plus the next byte as a header and drops "
             "both, losing the B5 of the frame behind it)"))

    part = stream[:200_000]
    singles = [part[i:i + 1] for i in range(len(part))]
    t_byte, _ = best_of(args.repeat, lambda: ours_bytewise(singles))
    rate = len(part) / t_byte
    print("\n2. byte by byte, feed(one byte) per call, as the UART2 RX ISR does")
    print(f"   {rate:,.0f} bytes/s = {1e6 / rate:.2f} us per byte; "
          f"{rate / 5760:,.0f} x the 5,760 bytes/s of 57600 baud "
          f"({5760 / rate:.2%} of one core in real time)")
    print("\n(2-core machine shared with other jobs: absolute figures are noisy; the ratio, "
          "measured in the same process, is the figure to compare)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
