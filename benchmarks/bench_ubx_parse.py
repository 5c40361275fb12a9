"""UBX parse throughput: ours against pyubx2 and against an earlier revision of ours, in one process.

The stream is what a receiver at 4 Hz sends the gondola, plus the host's CFG traffic: per epoch
NAV-POSLLH, NAV-VELNED, NAV-SOL, NAV-TIMEGPS; every 50th epoch an ACK-ACK and a CFG-RATE; 7
bytes of line noise (no 0xB5) every 100th epoch. Every parser validates checksums and decodes
every field (ours into each frame's ``fields`` dict, eagerly); the frames each delivers are
counted too.

Three parsers: the working tree's ``UbxParser``; the same class at git revision REV (``--rev``,
default bfd6582, the parser before the speed-up of docs/protocol.md "UBX parse throughput";
its ``protocol/`` is extracted with ``git archive`` and imported under another name); pyubx2's
``UBXReader``.

Figures:
1. big chunks (the ground station's regime: whatever the port has): MB/s of each, the ratio
   ours/pyubx2 and ours/REV;
2. byte by byte (the gondola's U2RX interrupt calls ``feed(ONE_BYTE[b])`` per byte): bytes/s,
   ours and REV's, the ratio, and the head-room over 57600 baud (5760 bytes/s).

Run: ``.venv/bin/python benchmarks/bench_ubx_parse.py [--mb 2] [--repeat 5] [--rev REV]``. The
machine is shared: times are the process's CPU time (``time.process_time``), each round runs
every parser back to back, a ratio is the median of the rounds' ratios (the figure to compare),
a speed the best round's.
"""
from __future__ import annotations

import argparse
import importlib.util
import io
import os
import random
import statistics
import subprocess
import sys
import time

from pyubx2 import UBX_PROTOCOL, VALCKSUM, UBXReader

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.dirname(HERE))

from check_identical import extract, git          # noqa: E402

from protocol import ubx                           # noqa: E402

ONE_BYTE = [bytes((b,)) for b in range(256)]       # what the firmware's ISR feeds (gps.py)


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


def parser_at(rev: str, work: str):
    """``UbxParser`` of git revision ``rev``: its protocol/ imported as package ``protocol_<sha>``."""
    sha = git("rev-parse", "--short", rev)
    pkg = os.path.join(extract(git("rev-parse", rev), work), "protocol")
    name = f"protocol_{sha}"
    spec = importlib.util.spec_from_file_location(name, os.path.join(pkg, "__init__.py"),
                                                  submodule_search_locations=[pkg])
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return sha, importlib.import_module(f"{name}.ubx").UbxParser


def timed(fn) -> tuple[float, object]:
    # CPU time of this process: time spent waiting for a core on the shared machine is not ours.
    t0 = time.process_time()
    result = fn()
    return time.process_time() - t0, result


def chunks(make_parser, stream: bytes, chunk: int = 4096) -> int:
    p = make_parser()
    n = 0
    for i in range(0, len(stream), chunk):
        n += len(p.feed(stream[i:i + chunk]))
    return n + len(p.finish())


def one_feed(make_parser, stream: bytes) -> int:
    p = make_parser()
    return len(p.feed(stream)) + len(p.finish())


def bytewise(make_parser, stream: bytes) -> int:
    p = make_parser()
    feed = p.feed
    n = 0
    for b in stream:
        out = feed(ONE_BYTE[b])
        if out:
            n += len(out)
    return n


def pyubx2_reader(stream: bytes) -> int:
    # quitonerror=0: ignore (not log) its parse errors, as a ground station reading noise would.
    reader = UBXReader(io.BytesIO(stream), protfilter=UBX_PROTOCOL, validate=VALCKSUM, quitonerror=0)
    return sum(1 for raw, parsed in reader if parsed is not None)


def _ratios(slow: list[float], fast: list[float]) -> tuple[float, float, float]:
    r = sorted(s / f for s, f in zip(slow, fast))
    return statistics.median(r), r[0], r[-1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mb", type=float, default=2.0, help="stream size in MB (default 2)")
    ap.add_argument("--repeat", type=int, default=5, help="interleaved rounds (default 5)")
    ap.add_argument("--rev", default="bfd6582",
                    help="git revision to compare with (default bfd6582; '' for none)")
    ap.add_argument("--work", default=os.path.join("/tmp", f"check_identical_{os.getuid()}"),
                    help="where revisions are extracted (shared with check_identical.py)")
    args = ap.parse_args(argv)
    if not args.mb > 0 or args.repeat < 1:
        ap.error("--mb must be > 0 and --repeat >= 1")
    stream, frames = make_stream(int(args.mb * 1e6))
    part = stream[:200_000]
    parsers = {"ours": ubx.UbxParser}
    if args.rev:
        try:
            sha, parsers[f"rev {args.rev}"] = parser_at(args.rev, args.work)
        except (subprocess.CalledProcessError, OSError) as err:
            print(f"(no comparison with {args.rev}: {err})")
    print(f"stream: {len(stream):,} bytes, {frames:,} UBX frames (NAV-POSLLH/VELNED/SOL/TIMEGPS, "
          f"ACK-ACK, CFG-RATE, line noise)")

    # Rounds interleave the parsers, so a burst of load from another job hits all alike; ratios
    # are taken per round and their median reported.
    t_chunks = {k: [] for k in parsers}
    t_whole = {k: [] for k in parsers}
    t_byte = {k: [] for k in parsers}
    t_pyubx2: list[float] = []
    delivered: dict[str, set] = {}
    for _ in range(args.repeat):
        for k, make in parsers.items():
            t, n1 = timed(lambda: chunks(make, stream))
            t_chunks[k].append(t)
            t, n2 = timed(lambda: one_feed(make, stream))
            t_whole[k].append(t)
            t, n3 = timed(lambda: bytewise(make, part))
            t_byte[k].append(t)
            delivered.setdefault(k, set()).update({n1, n2})
        t, n_theirs = timed(lambda: pyubx2_reader(stream))
        t_pyubx2.append(t)
    for k, counts in delivered.items():
        assert counts == {frames}, (k, counts, frames)
    mb = len(stream) / 1e6
    ours = "ours"
    revs = [k for k in parsers if k != ours]

    def line(label: str, text: str) -> None:
        print(f"   {label:19s}: {text}")

    def speed(t: list[float]) -> str:
        return (f"{mb / min(t):6.2f} MB/s = {len(stream) / min(t):12,.0f} bytes/s  "
                f"({frames / min(t):,.0f} frames/s)")

    def ratio(slow: list[float], fast: list[float], digits: int = 1) -> str:
        med, lo, hi = _ratios(slow, fast)
        return (f"{med:6.{digits}f} x  (median of the rounds' ratios; range {lo:.{digits}f} .. "
                f"{hi:.{digits}f})")

    print(f"\n1. big chunks, checksums checked and every field decoded "
          f"({args.repeat} interleaved rounds; speeds: the best round)")
    line("ours, 4 KiB chunks", speed(t_chunks[ours]))
    line("ours, one feed", f"{mb / min(t_whole[ours]):6.2f} MB/s")
    line("pyubx2 UBXReader", speed(t_pyubx2))
    line("ratio ours/pyubx2", ratio(t_pyubx2, t_chunks[ours]))
    line("frames delivered", f"ours {frames:,} of {frames:,}, pyubx2 {n_theirs:,}"
         + ("" if n_theirs == frames else
            "  (pyubx2 reads a noise byte '$' or 0xD3 plus the next byte as a header and drops "
            "both, losing the B5 of the frame behind it)"))
    for k in revs:
        print(f"   {k}, in the same rounds:")
        line("rev, 4 KiB chunks", speed(t_chunks[k]))
        line("rev, one feed", f"{mb / min(t_whole[k]):6.2f} MB/s")
        line("ratio rev/pyubx2", ratio(t_pyubx2, t_chunks[k]))
        line("ratio ours/rev", ratio(t_chunks[k], t_chunks[ours], 2))

    print(f"\n2. byte by byte, feed(ONE_BYTE[b]) per call, as the U2RX ISR does "
          f"(the first {len(part):,} bytes)")
    for k in parsers:
        rate = len(part) / min(t_byte[k])
        line("ours" if k == ours else "rev", f"{rate:12,.0f} bytes/s = {1e6 / rate:.3f} us per byte; "
             f"{rate / 5760:,.0f} x the 5,760 bytes/s of 57600 baud ({5760 / rate:.2%} of one core "
             f"in real time)")
    for k in revs:
        line("ratio ours/rev", ratio(t_byte[k], t_byte[ours], 2))
    print("\n(2-core machine shared with other jobs: absolute figures are noisy; the ratios, "
          "measured in the same process, are the figures to compare)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
