"""Building a bench for a command, and letting go of one that never ran, without leaving a file
behind or touching an earlier run's.

    bench = build_bench(scenario, taps=taps, vcd=vcd, ...)     # Bench(...) or an error
    ...                                                       # a later refusal:
    discard_bench(bench)

Building the bench checks every section of the scenario (the plant's, the devices', [gondola],
[faults], [bench], [summary], the peer's) and opens the taps, each as `.NAME.partial`. If it
is refused, the partial files it had opened go. A bench refused after it was built (the run's
`--out` cannot be prepared) is discarded: its taps' partial files go too, where Bench.close()
would rename them into place over an earlier run's files.
"""
from __future__ import annotations

import contextlib
import os

from groundstation.flightlog.partial_file import partial_path

from firmware_emu.bench.kernel.bench import Bench

__all__ = ["build_bench", "discard_bench"]


def build_bench(scenario, *, taps: dict[str, str] | None = None, **kwargs) -> Bench:
    fresh = [partial_path(p) for p in (taps or {}).values() if not os.path.exists(partial_path(p))]
    try:
        return Bench(scenario, taps=taps, **kwargs)
    except BaseException:
        for path in fresh:
            with contextlib.suppress(FileNotFoundError):
                os.remove(path)
        raise


def discard_bench(bench: Bench) -> None:
    for tap in bench.taps:
        tap.discard()
    bench.close()
