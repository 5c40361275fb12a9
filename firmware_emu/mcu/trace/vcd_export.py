"""Convert a binary trace to VCD with pyvcd, for GTKWave.

Scopes: `cpu.ipl`; `irq.<SRC>.flag` and `irq.<SRC>.in_service`; `sig.*` for pins and buses
(`sig.PWM1H`, `sig.SCL`, `sig.SDA`, `sig.RB3`, `sig.IC1`); `uart1.tx` (byte) and `uart1.tx_busy`,
`uart1.rx` (byte | 0x100 on a framing error). Time: unit="ns" stamps each change at
round(cycle x 1e9 / Fcy) ns (timescale 1 ns: exact to 0.5 ns; the default, and the one to use
when times matter). unit="cycle" stamps it at the cycle number; VCD only knows timescales of
1/10/100 s..fs and Tcy (135.634 ns at 7.3728 MHz) is none of them, so the file still declares
`$timescale 1 ns`, and its header comment, ahead of the timescale, opens with "TIME UNIT = 1
INSTRUCTION CYCLE ... NOT 1 ns" (GTKWave's "ns" axis then reads as cycles).

A trace that is truncated or corrupt raises reader.TraceFormatError (one line); so does a value
its VCD variable cannot hold (IPL > 7, a pin level other than 0/1, a UART word > 0x1FF), which
can only come from a corrupt file.

Command line: `python -m firmware_emu.mcu.trace.vcd_export TRACE VCD [--unit ns|cycle]`.
"""
import argparse
import sys

from vcd import VCDWriter

from .reader import TraceFormatError, read_header, read_trace

_EXPORTED = {"FLAG": "irq", "MISSED": "irq", "ISR_ENTER": "irq", "ISR_EXIT": "irq",
             "IPL": "ipl", "SIGNAL": "wire", "BYTE": "byte"}
# largest value each variable holds: IPL 0..7 (3 bits), a pin 0/1, a UART word 9 bits
_MAX = {"ipl": 7, "wire": 1, "byte": 0x1FF}


def _vars_of(path):
    kinds = {}
    for r in read_trace(path):
        k = _EXPORTED.get(r.kind)
        if k is None:
            continue
        had = kinds.setdefault(r.name, k)
        if had != k:
            raise TraceFormatError(f"{path}: {r.name} appears as {had} and as {r.kind} "
                                   f"(cycle {r.cycle}): corrupt trace")
        if k != "irq" and r.value > _MAX[k]:
            raise TraceFormatError(f"{path}: {r.kind} {r.name} = {r.value} at cycle {r.cycle} is out of "
                                   f"range (max {_MAX[k]}): corrupt trace")
    return kinds


def export_vcd(trace_path, vcd_path, unit="ns"):
    if unit not in ("ns", "cycle"):
        raise ValueError(f"export_vcd: unit must be 'ns' or 'cycle', got {unit!r}")
    fcy = read_header(trace_path)["fcy_hz"]
    kinds = _vars_of(trace_path)     # one full pass first: a corrupt file fails before the VCD is opened
    tcy = f"Tcy = {1e9 / fcy:.3f} ns"
    if unit == "ns":
        comment = (f"dsPIC30F4011 model trace; Fcy = {fcy} Hz ({tcy}); time unit = 1 ns "
                   f"(each change at round(cycle x 1e9 / Fcy), within 0.5 ns)")
    else:
        # VCD can only declare 1/10/100 s..fs; Tcy is none of them, so say it first and loudly
        comment = (f"TIME UNIT = 1 INSTRUCTION CYCLE (Tcy = {1e9 / fcy:.3f} ns), NOT 1 ns: the "
                   f"$timescale 1 ns below is a placeholder VCD requires; read every ns as one "
                   f"cycle. dsPIC30F4011 model trace; Fcy = {fcy} Hz")
    if unit == "ns":
        def ts(c):
            return round(c * 1e9 / fcy)
    else:
        def ts(c):
            return c
    with open(vcd_path, "w") as f, VCDWriter(f, timescale="1 ns", date="(deterministic)", comment=comment,
                                           version="airship-rig firmware_emu.mcu") as w:
        var = {}
        for name in sorted(kinds):
            k = kinds[name]
            scope, _, leaf = name.rpartition(".")
            if k == "irq":
                var[(name, "flag")] = w.register_var(name, "flag", "wire", size=1, init=0)
                var[(name, "in_service")] = w.register_var(name, "in_service", "wire", size=1, init=0)
            elif k == "ipl":
                var[(name, None)] = w.register_var(scope, leaf, "integer", size=3, init=0)
            elif k == "wire":
                var[(name, None)] = w.register_var(scope, leaf, "wire", size=1, init=1 if leaf in ("SCL", "SDA") else 0)
            else:
                var[(name, None)] = w.register_var(scope, leaf, "integer", size=9, init=0)
        last = 0
        for r in read_trace(trace_path):
            t = ts(r.cycle)
            if t < last:
                t = last
            last = t
            if r.kind == "FLAG":
                w.change(var[(r.name, "flag")], t, r.value & 1)
            elif r.kind == "ISR_ENTER":
                w.change(var[(r.name, "in_service")], t, 1)
            elif r.kind == "ISR_EXIT":
                w.change(var[(r.name, "in_service")], t, 0)
            elif r.kind in ("IPL", "SIGNAL", "BYTE"):
                w.change(var[(r.name, None)], t, r.value)


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m firmware_emu.mcu.trace.vcd_export",
                                description="Convert an MCU event trace (mcu.trace_to) to VCD for GTKWave.")
    p.add_argument("trace", help="binary trace file written by mcu.trace_to()")
    p.add_argument("vcd", help="VCD file to write")
    p.add_argument("--unit", choices=("ns", "cycle"), default="ns",
                   help="time axis: nanoseconds (default) or instruction cycles (the VCD still declares "
                        "$timescale 1 ns; its header comment says 1 unit = 1 Tcy)")
    args = p.parse_args(argv)
    try:
        export_vcd(args.trace, args.vcd, unit=args.unit)
    except (TraceFormatError, OSError) as e:
        print(f"vcd_export: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
