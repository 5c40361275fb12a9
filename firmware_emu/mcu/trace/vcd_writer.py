"""A small VCD (IEEE 1364 sec 18) writer: scopes, 1-bit wires and real variables, changes in
time order. Written for the MCU traces (vcd_export.py), where it replaces pyvcd: millions of
changes are written from numpy arrays, and every detail a reader trips on is under our control.

Only two variable types are written, because they are the two both GTKWave and sigrok read:
`wire 1` (values 0/1) and `real 64` (values "r<number>"). A multi-bit integer written as a
`b101` vector is what stops libsigrok 0.5's VCD input (it accepts `b` vectors of one digit
only: "Unexpected vector format!", and the rest of the file is dropped); a real is skipped by
it whole, identifier included, and shown by GTKWave as a number.
"""
from __future__ import annotations

__all__ = ["VcdWriter", "ident"]


def ident(n: int) -> str:
    """The n-th short identifier: printable ASCII 33..126, base 94."""
    out = ""
    n += 1
    while n:
        n -= 1
        out += chr(33 + n % 94)
        n //= 94
    return out


class VcdWriter:
    def __init__(self, f, *, timescale: str, comment: str, version: str, date: str = "(deterministic)"):
        self.f = f
        self.header = [f"$comment {comment} $end", f"$date {date} $end", f"$timescale {timescale} $end",
                       f"$version {version} $end"]
        self.vars: list[tuple[str, str, str, str, str]] = []   # (scope, name, type, id, init)
        self._ended = False

    def var(self, scope: str, name: str, real: bool, init) -> str:
        """Declare a variable; returns its identifier."""
        if self._ended:
            raise RuntimeError("VcdWriter.var after the header was written")
        if " " in name or " " in scope:
            raise ValueError(f"VCD names cannot hold spaces: {scope!r} {name!r}")
        i = ident(len(self.vars))
        self.vars.append((scope, name, "real" if real else "wire", i, self.value(real, init)))
        return i

    @staticmethod
    def value(real: bool, v) -> str:
        if real:
            return "r%.16g " % v
        return "1" if v else "0"

    def end_header(self) -> None:
        lines = list(self.header)
        scope = None
        for sc, name, typ, i, _ in self.vars:
            if sc != scope:
                if scope is not None:
                    lines.append("$upscope $end")
                lines.append(f"$scope module {sc} $end")
                scope = sc
            lines.append(f"$var {typ} {64 if typ == 'real' else 1} {i} {name} $end")
        if scope is not None:
            lines.append("$upscope $end")
        lines.append("$enddefinitions $end")
        lines.append("#0")
        lines.append("$dumpvars")
        lines.extend(init + i for _, _, _, i, init in self.vars)
        lines.append("$end")
        self.f.write("\n".join(lines) + "\n")
        self._ended = True

    def changes(self, times, texts) -> None:
        """Write value changes: `times` non-decreasing ints, `texts` each "<value><id>" (a wire
        "0!" or a real "r3 !"), in the same order."""
        out = []
        last = 0                 # the header ends with "#0"
        for t, s in zip(times, texts):
            if t != last:
                out.append(f"#{t}")
                last = t
            out.append(s)
            if len(out) >= 65536:
                self.f.write("\n".join(out) + "\n")
                out.clear()
        if out:
            self.f.write("\n".join(out) + "\n")
