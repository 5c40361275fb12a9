"""What one interrupt costs, step by step, on a git revision's MCU model and on the working tree.

    .venv/bin/python benchmarks/bench_isr_chain.py [REV] [--isrs N] [--repeat N] [--instructions]

The interrupt: Timer1's match raises T1IF, the CPU takes it from an idle main loop, the ISR
clears its flag (`sfr.bit.T1IF = 0`) and costs 10 cycles, RETFIE, back to the idle main
(docs/mcu.md, "The hot path", walks through it). For REV's firmware_emu/mcu (extracted with
git archive, default bfd6582: the model before issue 10) and the working tree's, in one process:
- the Python calls per interrupt (cProfile's call count, start-up subtracted) and the functions
  called, each with its calls per interrupt;
- the bytecodes executed per interrupt (sys.settrace with opcode events), per function;
- CPU microseconds per interrupt, best of --repeat alternated runs (the machine is shared:
  compare the ratio, not the figures);
- with --instructions (needs valgrind): machine instructions per interrupt, counted by
  callgrind (repeatable whatever the load).
"""
from __future__ import annotations

import argparse
import collections
import cProfile
import os
import pstats
import re
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)
sys.path.insert(0, HERE)

from bench_mcu_vs_rev import extract  # noqa: E402  (the MCU package at a revision, importable)

WORK = r'''
def work(M, n):
    m = M.MCU()
    s = m.sfr

    def main():
        s.PR1 = 999
        s.T1CON = 0x8000
        s.IEC0 = 1 << 3
        while True:
            yield M.IDLE

    def t1():
        s.bit.T1IF = 0
        yield 10
    m.load(main, {"T1": t1})
    m.power_on()
    m.run_until(1000 * n + 500)
    assert m.irq["T1"].count == n, m.irq["T1"].count
'''
exec(WORK)


def calls(M, n):
    """{function: calls} of n interrupts minus one."""
    def profile(k):
        pr = cProfile.Profile()
        pr.enable()
        work(M, k)
        pr.disable()
        return {f"{os.path.basename(f[0])}:{f[2]}": v[1] for f, v in pstats.Stats(pr).stats.items()}
    a, b = profile(1), profile(n + 1)
    return {k: (b[k] - a.get(k, 0)) / n for k in b if b[k] - a.get(k, 0) > 0}


def bytecodes(M, n):
    def count(k):
        c = collections.Counter()

        def tracer(frame, event, arg):
            frame.f_trace_opcodes = True
            frame.f_trace_lines = False

            def t(frame, event, arg):
                if event == "opcode":
                    c[f"{os.path.basename(frame.f_code.co_filename)}:{frame.f_code.co_name}"] += 1
                return t
            return t
        sys.settrace(tracer)
        try:
            work(M, k)
        finally:
            sys.settrace(None)
        return c
    a, b = count(1), count(n + 1)
    return {k: (b[k] - a.get(k, 0)) / n for k in b if b[k] - a.get(k, 0) > 0}


def cpu_us(packages, n, repeat):
    best = {}
    for _ in range(repeat):
        for name, M in packages.items():
            t0 = time.process_time()
            work(M, n)
            dt = (time.process_time() - t0) / n * 1e6
            best[name] = min(best.get(name, dt), dt)
    return best


def instructions(package_dir, package, n):
    code = (f"import sys; sys.path.insert(0, {package_dir!r}); sys.path.insert(0, {ROOT!r}); "
            f"import importlib; M = importlib.import_module({package!r}); exec({WORK!r}); "
            f"work(M, int(sys.argv[1]))")

    def count(k):
        out = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null",
                              sys.executable, "-c", code, str(k)], capture_output=True, text=True)
        m = re.search(r"Collected : (\d+)", out.stderr)
        if m is None:
            raise RuntimeError(out.stderr[-500:])
        return int(m.group(1))
    return (count(n + 1) - count(1)) / n


def main(argv=None):
    p = argparse.ArgumentParser(prog="benchmarks/bench_isr_chain.py", description=__doc__.split("\n")[0])
    p.add_argument("rev", nargs="?", default="bfd6582")
    p.add_argument("--isrs", type=int, default=2000, help="interrupts per measurement (default 2000)")
    p.add_argument("--repeat", type=int, default=5, help="alternated timing runs (default 5)")
    p.add_argument("--instructions", action="store_true", help="also count instructions with callgrind")
    args = p.parse_args(argv)
    if args.isrs < 1 or args.repeat < 1:
        p.error("--isrs and --repeat must be at least 1")
    import firmware_emu.mcu as here
    with tempfile.TemporaryDirectory() as d:
        try:
            extract(args.rev, d, "mcu_at_rev")
        except (subprocess.CalledProcessError, FileNotFoundError) as e:
            print(f"bench_isr_chain: cannot extract firmware_emu/mcu at {args.rev!r} with git ({e})")
            return 1
        sys.path.insert(0, d)
        import mcu_at_rev as old
        packages = {args.rev: old, "worktree": here}
        n = args.isrs
        print(f"== one Timer1 interrupt (ISR: clear the flag, yield 10; idle main), {n} interrupts")
        for name, M in packages.items():
            c = calls(M, n)
            b = bytecodes(M, n)
            print(f"-- {name}: {sum(c.values()):.1f} Python calls, {sum(b.values()):.0f} bytecodes per interrupt")
            for k, v in sorted(b.items(), key=lambda kv: -kv[1]):
                print(f"     {v:6.0f} bytecodes  {c.get(k.split(':')[0] + ':' + k.split(':')[1], 0):4.1f} calls  {k}")
        us = cpu_us(packages, n, args.repeat)
        print("CPU time per interrupt, best of %d alternated runs: " % args.repeat +
              ", ".join(f"{k} {v:.2f} us" for k, v in us.items()) +
              f"  (worktree / {args.rev} = {us['worktree'] / us[args.rev]:.2f})")
        if args.instructions:
            ins = {args.rev: instructions(d, "mcu_at_rev", n), "worktree": instructions(ROOT, "firmware_emu.mcu", n)}
            print("instructions per interrupt (callgrind): " +
                  ", ".join(f"{k} {v:,.0f}" for k, v in ins.items()) +
                  f"  (worktree / {args.rev} = {ins['worktree'] / ins[args.rev]:.2f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
