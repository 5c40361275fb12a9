"""Golden timing traces for a user's run: a checked-in text trace, compared event by event.

    assert_matches_golden(run.trace, "tests/golden/boot.chk", kinds=("FLAG", "ISR_ENTER",
                          "ISR_EXIT"), until_s=0.1)

The golden file has the text form of mcu/trace (`cycle KIND name value` a line, '#' comments);
the selection (kinds, a name prefix, a time window) keeps it small and about what the test is
about. A difference fails with the first differing event (its number, both lines) and then
mcu.trace.golden's aligned account of what moved, is missing or is extra. With
MCU_GOLDEN_REGEN=1 in the environment (or regenerate=True) the file is written instead.
"""
from __future__ import annotations

import os

import numpy as np

from firmware_emu.mcu.trace.golden import diff_traces
from firmware_emu.mcu.trace.reader import KIND_NAMES
from firmware_emu.mcu.trace.tracer import KINDS

__all__ = ["golden_lines", "first_difference", "assert_matches_golden"]


def golden_lines(trace, kinds=None, prefix="", since_s=None, until_s=None):
    """The selected records as `cycle KIND name value` lines."""
    a = trace.arrays
    m = np.ones(len(a), dtype=bool) if kinds is None else np.isin(a.kind, [KINDS[k] for k in kinds])
    if prefix:
        ids = [i for i, n in enumerate(a.names) if n is not None and n.startswith(prefix)]
        m &= np.isin(a.name_id, ids)
    if since_s is not None:
        m &= a.cycle >= round(since_s * a.fcy_hz)
    if until_s is not None:
        m &= a.cycle < round(until_s * a.fcy_hz)
    names = a.names
    return [f"{c} {KIND_NAMES[k]} {names[i]} {v}"
            for c, k, i, v in zip(a.cycle[m].tolist(), a.kind[m].tolist(), a.name_id[m].tolist(), a.value[m].tolist())]


def first_difference(expected, actual):
    """(k, expected line or None, actual line or None) of the first differing event, or None."""
    exp = [ln.strip() for ln in expected if ln.strip() and not ln.startswith("#")]
    act = [ln.strip() for ln in actual if ln.strip() and not ln.startswith("#")]
    for k, (e, a) in enumerate(zip(exp, act)):
        if e != a:
            return k, e, a
    if len(exp) != len(act):
        k = min(len(exp), len(act))
        return k, exp[k] if k < len(exp) else None, act[k] if k < len(act) else None
    return None


def assert_matches_golden(trace, path, kinds=None, prefix="", since_s=None, until_s=None,
                          regenerate=None, limit=10):
    lines = golden_lines(trace, kinds, prefix, since_s, until_s)
    path = os.fspath(path)
    if regenerate is None:
        regenerate = os.environ.get("MCU_GOLDEN_REGEN") == "1"
    if regenerate:
        with open(path, "w") as f:
            f.write("\n".join(lines) + "\n")
        return lines
    if not os.path.exists(path):
        raise AssertionError(f"golden file {path} is missing: run with MCU_GOLDEN_REGEN=1 to write it")
    with open(path) as f:
        expected = f.read().splitlines()
    first = first_difference(expected, lines)
    if first is None:
        return lines
    k, e, a = first
    head = (f"trace differs from {path} at event {k}: expected `{e}`, got `{a}`" if e and a else
            f"trace differs from {path} at event {k}: " +
            (f"expected `{e}`, the run has no more events" if e else f"extra `{a}`, the golden file ends"))
    detail = diff_traces(expected, lines, limit=limit, expected_label=path, actual_label="this run")
    raise AssertionError(head + ("\n" + "\n".join(detail) if detail else ""))
