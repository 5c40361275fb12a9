"""How often does a corrupted ground-link packet pass its check? Fletcher-8 against two CRC-16s.

Packets: IMU (downlink, 34 checked bytes + 2 check bytes) and MOTORS (uplink, 7 + 2), each trial
with a fresh random payload (Fletcher's blind spots depend on the data; a CRC's do not). The
check field is 2 bytes for every code, so the comparison is like for like:
- Fletcher-8 as the link uses it (CK_A CK_B);
- CRC-16/CCITT-FALSE (crcmod "crc-ccitt-false": poly 0x1021, MSB-first, init 0xFFFF), sent MSB first;
- CRC-16/KERMIT (crcmod "kermit": the same poly reflected, LSB-first like a UART), sent LSB first.
Errors hit data and check bytes alike; bit order on the wire is the UART's (LSB first within a
byte); start/stop bits are not modelled (a hit there is a framing error the UART reports), nor
is the STOP byte, so these are the checksum's own figures (the stop byte only adds detection).

Error models:
1. independent bit errors at a bit-error rate (BER), Monte Carlo;
2. bursts of b bits (first and last flipped, the ones between random) at a uniform position,
   for every b from 2 to 16 and for 17 and 24;
3. errors of exactly k bits (k = 2, 3, 4) at uniform positions, Monte Carlo, which give the
   undetected rate at any BER: P_ud(BER) ~= sum_k C(n, k) BER^k (1 - BER)^(n - k) u_k
   (k >= 5 left out: at BER 1e-3 the k = 5 term is about 6 % of the k = 4 term, and falls
   tenfold with every tenfold lower BER).

4. Cost per frame: the CRC-32 the plant link and the log use (crcmod's "crc-32") and this
   package's Fletcher-8, timed on a STEP-sized (32 checked bytes) and a TRUTH-sized (249) frame,
   best of 5 repeats, with the ratio between them (same process, so load shifts both alike).

Run: ``.venv/bin/python benchmarks/bench_checksum_strength.py [--trials N] [--seed S]``
(defaults: 1,000,000 trials per BER, 200,000 per burst length and per k; about a minute).
"""
from __future__ import annotations

import argparse
import math
import sys
import time
import timeit

import crcmod
import crcmod.predefined
import numpy as np

from protocol import link
from protocol.fletcher import fletcher8

CHUNK = 100_000


# -- the three codes, vectorised over rows of a uint8 matrix ----------------------------------
def fletcher_rows(d: np.ndarray) -> np.ndarray:
    n = d.shape[1]
    x = d.astype(np.int64)
    a = x.sum(axis=1) & 0xFF
    b = (x @ np.arange(n, 0, -1, dtype=np.int64)) & 0xFF   # B = sum (n - i) d_i
    return np.stack([a, b], axis=1).astype(np.uint8)


class Crc16Rows:
    def __init__(self, name: str) -> None:
        spec = crcmod.predefined.Crc(name)
        self.name = name
        self.reflected = spec.reverse
        self.init = spec.crcValue
        self.table = np.array(spec.table, dtype=np.int64)
        self.reference = crcmod.predefined.mkCrcFun(name)

    def __call__(self, d: np.ndarray) -> np.ndarray:
        crc = np.full(d.shape[0], self.init, dtype=np.int64)
        t = self.table
        if self.reflected:
            for i in range(d.shape[1]):
                crc = t[(crc ^ d[:, i]) & 0xFF] ^ (crc >> 8)
            lo, hi = crc & 0xFF, crc >> 8
            return np.stack([lo, hi], axis=1).astype(np.uint8)      # LSB first, like the bits
        for i in range(d.shape[1]):
            crc = ((crc << 8) & 0xFFFF) ^ t[((crc >> 8) ^ d[:, i]) & 0xFF]
        return np.stack([crc >> 8, crc & 0xFF], axis=1).astype(np.uint8)  # MSB first

    def self_check(self, rng: np.random.Generator) -> None:
        rows = rng.integers(0, 256, size=(50, 34), dtype=np.uint8)
        mine = self(rows)
        for r, m in zip(rows, mine):
            v = self.reference(bytes(r))
            want = (v & 0xFF, v >> 8) if self.reflected else (v >> 8, v & 0xFF)
            assert tuple(m) == want, f"{self.name}: vectorised CRC disagrees with crcmod"


def fletcher_self_check(rng: np.random.Generator) -> None:
    rows = rng.integers(0, 256, size=(50, 34), dtype=np.uint8)
    for r, m in zip(rows, fletcher_rows(rows)):
        assert tuple(m) == fletcher8(bytes(r))


# -- packets ------------------------------------------------------------------------------------
PACKETS = {"IMU": link.IMU, "MOTORS": link.MOTORS}
RATE_HZ = {"IMU": 50, "MOTORS": 10}      # architecture.md: IMU every T1 tick, MOTORS repeated at 10 Hz
#: The verdict's criterion: fewer than one corrupt packet accepted per 100 flight hours.
ACCEPTABLE_PER_HOUR = 0.01
#: Every burst length the issue asks for (2 .. 16 bits), and two longer than a CRC-16 covers.
BURST_LENGTHS = tuple(range(2, 17)) + (17, 24)


def random_packets(ptype, rows: int, rng: np.random.Generator) -> np.ndarray:
    """SIG0 SIG1 and a random payload: the bytes the check covers."""
    d = rng.integers(0, 256, size=(rows, 2 + ptype.layout.size), dtype=np.uint8)
    d[:, 0] = 0xA5
    d[:, 1] = ptype.signature
    return d


def undetected(code, ptype, masks: np.ndarray, rng: np.random.Generator) -> int:
    """Count rows whose error mask (over data + 2 check bytes) changes the frame undetected."""
    data = random_packets(ptype, masks.shape[0], rng)
    frame = np.concatenate([data, code(data)], axis=1)
    bad = frame ^ masks
    n = data.shape[1]
    passes = np.all(code(bad[:, :n]) == bad[:, n:], axis=1)
    changed = np.any(masks != 0, axis=1)
    return int(np.count_nonzero(passes & changed))


def bits_to_mask(bits: np.ndarray) -> np.ndarray:
    return np.packbits(bits.astype(np.uint8), axis=1, bitorder="little")   # bit 0 first = UART order


def ber_masks(rows: int, nbits: int, ber: float, rng) -> np.ndarray:
    return bits_to_mask(rng.random((rows, nbits)) < ber)


def burst_masks(rows: int, nbits: int, length: int, rng) -> np.ndarray:
    bits = np.zeros((rows, nbits), dtype=bool)
    start = rng.integers(0, nbits - length + 1, size=rows)
    inner = rng.random((rows, length)) < 0.5
    inner[:, 0] = inner[:, -1] = True
    idx = start[:, None] + np.arange(length)[None, :]
    np.put_along_axis(bits, idx, inner, axis=1)
    return bits_to_mask(bits)


def weight_masks(rows: int, nbits: int, k: int, rng) -> np.ndarray:
    # k distinct positions per row: the first k of a random permutation (argsort of uniforms).
    pos = np.argsort(rng.random((rows, nbits)), axis=1)[:, :k]
    bits = np.zeros((rows, nbits), dtype=bool)
    np.put_along_axis(bits, pos, True, axis=1)
    return bits_to_mask(bits)


def run(code, ptype, trials: int, make_mask, rng) -> int:
    nbits = (2 + ptype.layout.size + 2) * 8
    total = 0
    for start in range(0, trials, CHUNK):
        rows = min(CHUNK, trials - start)
        total += undetected(code, ptype, make_mask(rows, nbits, rng), rng)
    return total


def fmt_rate(count: int, trials: int) -> str:
    if count == 0:
        return f"0 (<{3 / trials:.1e})"          # rule of three: 95 % upper bound
    return f"{count / trials:.2e}"


def print_cost_per_frame(repeats: int = 5, number: int = 20_000) -> None:
    """Section 4: microseconds per frame, best of `repeats` (the least disturbed by other jobs)."""
    from protocol.plantlink import crc32      # the function the plant link and the log call
    ext = "C extension" if "crcmod._crcfunext" in sys.modules else "pure Python (no C extension)"
    print(f"\n4. Cost per frame, best of {repeats} x {number:,} calls (crcmod {ext})")
    print(f"{'checked bytes':>13} {'CRC-32 [us]':>12} {'Fletcher-8 [us]':>16} {'Fletcher/CRC':>13}")
    rng = np.random.default_rng(0)
    for nbytes in (32, 249):                 # a STEP frame's 4 + 28, a TRUTH frame's 4 + 245
        data = rng.integers(0, 256, nbytes, dtype=np.uint8).tobytes()
        t_crc, t_fl = (min(timeit.repeat(lambda f=f: f(data), number=number, repeat=repeats)) / number
                       for f in (crc32, fletcher8))
        print(f"{nbytes:13d} {t_crc * 1e6:12.2f} {t_fl * 1e6:16.2f} {t_fl / t_crc:13.1f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trials", type=int, default=1_000_000, help="trials per BER (default 1e6)")
    ap.add_argument("--burst-trials", type=int, default=200_000)
    ap.add_argument("--seed", type=int, default=2009)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    t0 = time.perf_counter()

    codes = {"Fletcher-8": fletcher_rows, "CRC-16/CCITT-FALSE": Crc16Rows("crc-ccitt-false"),
             "CRC-16/KERMIT": Crc16Rows("kermit")}
    fletcher_self_check(rng)
    for c in codes.values():
        if isinstance(c, Crc16Rows):
            c.self_check(rng)

    print(f"Undetected-error rate per packet (seed {args.seed}); '0 (<x)' = none seen, "
          f"x = 95 % upper bound (3/N)")
    print(f"\n1. Independent bit errors, {args.trials:,} trials per cell")
    print(f"{'packet':8} {'BER':>7} {'P(corrupt)':>11}" + "".join(f" {n:>20}" for n in codes))
    for pname, ptype in PACKETS.items():
        nbits = (ptype.layout.size + 4) * 8
        for ber in (1e-3, 1e-2, 3e-2):
            cells = [fmt_rate(run(c, ptype, args.trials,
                                  lambda r, n, g, ber=ber: ber_masks(r, n, ber, g), rng), args.trials)
                     for c in codes.values()]
            p_corrupt = 1 - (1 - ber) ** nbits
            print(f"{pname:8} {ber:7.0e} {p_corrupt:11.3f}" + "".join(f" {c:>20}" for c in cells))

    print(f"\n2. Bursts of b bits (first and last flipped), {args.burst_trials:,} trials per cell")
    print(f"{'packet':8} {'b':>3}" + "".join(f" {n:>20}" for n in codes))
    for pname, ptype in PACKETS.items():
        for b in BURST_LENGTHS:
            cells = [fmt_rate(run(c, ptype, args.burst_trials,
                                  lambda r, n, g, b=b: burst_masks(r, n, b, g), rng), args.burst_trials)
                     for c in codes.values()]
            print(f"{pname:8} {b:3d}" + "".join(f" {c:>20}" for c in cells))

    print(f"\n3. Errors of exactly k bits, {args.burst_trials:,} trials per cell, and the rate "
          f"they imply at low BER")
    u: dict[tuple[str, str, int], float] = {}
    print(f"{'packet':8} {'k':>3}" + "".join(f" {n:>20}" for n in codes))
    for pname, ptype in PACKETS.items():
        for k in (2, 3, 4):
            cells = []
            for cname, c in codes.items():
                cnt = run(c, ptype, args.burst_trials, lambda r, n, g, k=k: weight_masks(r, n, k, g), rng)
                u[(pname, cname, k)] = cnt / args.burst_trials
                cells.append(fmt_rate(cnt, args.burst_trials))
            print(f"{pname:8} {k:3d}" + "".join(f" {c:>20}" for c in cells))
    def p_ud(pname: str, cname: str, ber: float) -> float:
        nbits = (PACKETS[pname].layout.size + 4) * 8
        return sum(math.comb(nbits, k) * ber ** k * (1 - ber) ** (nbits - k) * u[(pname, cname, k)]
                   for k in (2, 3, 4))

    def per_hour(cname: str, ber: float) -> float:
        return sum(p_ud(p, cname, ber) * RATE_HZ[p] * 3600 for p in PACKETS)

    print(f"\n{'packet':8} {'BER':>7}" + "".join(f" {n:>20}" for n in codes))
    for pname in PACKETS:
        for ber in (1e-5, 1e-4, 1e-3):
            print(f"{pname:8} {ber:7.0e}" + "".join(f" {p_ud(pname, c, ber):20.2e}" for c in codes))
    print(f"\nAccepted corrupt packets per flight hour (IMU at 50 Hz + MOTORS at 10 Hz)")
    print(f"{'BER':>7}" + "".join(f" {n:>20}" for n in codes))
    for ber in (1e-6, 1e-5, 1e-4, 1e-3):
        print(f"{ber:7.0e}" + "".join(f" {per_hour(c, ber):20.3g}" for c in codes))

    def max_ber(cname: str) -> float:
        lo, hi = -9.0, -1.0          # bisection on log10(BER); per_hour rises with BER here
        for _ in range(60):
            mid = (lo + hi) / 2
            lo, hi = (mid, hi) if per_hour(cname, 10 ** mid) < ACCEPTABLE_PER_HOUR else (lo, mid)
        return 10 ** lo

    print_cost_per_frame()

    print(f"\n(wall time {time.perf_counter() - t0:.0f} s; CPU shared with other jobs, so only "
          "the counts matter, not the time)")
    limits = {c: max_ber(c) for c in codes}
    best_crc = max((c for c in codes if c != "Fletcher-8"), key=lambda c: limits[c])
    print(f"\nConclusion: Fletcher-8 misses {u[('IMU', 'Fletcher-8', 2)]:.2%} of 2-bit errors in an "
          f"IMU packet (CRC-16s: {max(u[('IMU', c, 2)] for c in codes if c != 'Fletcher-8'):.2%}), so "
          f"it keeps below {ACCEPTABLE_PER_HOUR} accepted corrupt packets per flight hour only while "
          f"the radio's residual bit-error rate stays below {limits['Fletcher-8']:.1e}; {best_crc} in "
          f"the same two bytes holds that up to {limits[best_crc]:.1e}. Fletcher-8 is enough for the "
          f"radio only if its own error detection leaves a BER under {limits['Fletcher-8']:.0e}.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
