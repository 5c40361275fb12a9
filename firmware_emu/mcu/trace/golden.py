"""Golden timing traces (gpsfake's .chk files are the model): compare a run's text trace with a
checked-in one and say what moved.

Lines are `cycle KIND name value`. The two traces are aligned by longest common subsequences
(difflib.SequenceMatcher), first of whole lines, then, inside each stretch that differs, of the
events without their cycles; only then are cycles compared. So one event inserted early reads as
one "extra" line, not as "every later one moved"; an event found in both at another cycle reads
"moved: ISR_ENTER irq.T1 1 #3: cycle 104 -> 108 (+4)" (#k = its k-th occurrence in the expected
trace); events only in one trace are "missing" or "extra"; the same event at the same cycle in
another place is an order change within that cycle.
"""
import difflib
import os


class GoldenFormatError(ValueError):
    """A trace line is not `cycle KIND name value`."""


def _parse(lines, label):
    """[(event text, occurrence k from 0, cycle)] of the meaningful lines; '#' comments and blank
    lines are skipped."""
    seen = {}
    out = []
    for n, line in enumerate(lines, 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        parts = line.split(" ", 1)
        fields = parts[1].split() if len(parts) == 2 else []
        if not parts[0].isdigit() or len(fields) != 3 or not fields[2].isdigit():
            raise GoldenFormatError(f"{label} line {n}: {line[:60]!r} is not `cycle KIND name value`")
        rest = " ".join(fields)
        k = seen.get(rest, 0)
        seen[rest] = k + 1
        out.append((rest, k, int(parts[0])))
    return out


def diff_traces(expected_lines, actual_lines, limit=20, expected_label="expected", actual_label="actual"):
    """Return a list of human-readable differences (empty when the traces agree). Raises
    GoldenFormatError naming the trace and line for a malformed line."""
    exp = _parse(expected_lines, expected_label)
    act = _parse(actual_lines, actual_label)
    moved, missing, extra, order = [], [], [], []
    # first the lines that agree exactly (event and cycle), so an inserted event does not pull
    # the later identical ones out of place; then, inside each stretch that does not agree, the
    # events alone, so an event present in both at different cycles reads as moved
    top = difflib.SequenceMatcher(None, [(e[0], e[2]) for e in exp], [(a[0], a[2]) for a in act],
                                  autojunk=False)
    for tag, i1, i2, j1, j2 in top.get_opcodes():
        if tag == "equal":
            continue
        e_run, a_run = exp[i1:i2], act[j1:j2]
        sub = difflib.SequenceMatcher(None, [e[0] for e in e_run], [a[0] for a in a_run], autojunk=False)
        for stag, p1, p2, q1, q2 in sub.get_opcodes():
            if stag == "equal":
                for (key, k, c), (_, _, a) in zip(e_run[p1:p2], a_run[q1:q2]):
                    if a != c:
                        moved.append(f"moved: {key} #{k + 1}: cycle {c} -> {a} ({a - c:+d})")
                    else:
                        order.append(f"order: {key} #{k + 1} at cycle {c} changed place within its cycle")
                continue
            missing.extend(e_run[p1:p2])
            extra.extend(a_run[q1:q2])
    # an event on both sides at the same cycle that the alignment could not pair is a reordering
    # within that cycle, not a loss and a gain
    unpaired = {}
    for i, (key, _, a) in enumerate(extra):
        unpaired.setdefault((key, a), []).append(i)
    taken = set()
    kept_missing = []
    for key, k, c in missing:
        idx = unpaired.get((key, c))
        if idx:
            taken.add(idx.pop(0))
            order.append(f"order: {key} #{k + 1} at cycle {c} changed place within its cycle")
        else:
            kept_missing.append(f"missing: {key} #{k + 1} (expected at cycle {c})")
    kept_extra = [f"extra: {key} #{k + 1} at cycle {a}" for i, (key, k, a) in enumerate(extra) if i not in taken]
    out = moved + kept_missing + kept_extra + order
    if len(out) > limit:
        out = out[:limit] + [f"... and {len(out) - limit} more"]
    return out


def check_golden(path, actual_lines, regenerate=None):
    """Compare with the golden file at `path`; with MCU_GOLDEN_REGEN=1 (or regenerate=True)
    rewrite it instead. Returns the list of differences."""
    actual_lines = list(actual_lines)
    if regenerate is None:
        regenerate = os.environ.get("MCU_GOLDEN_REGEN") == "1"
    if regenerate or not os.path.exists(path):
        if not regenerate:
            raise FileNotFoundError(f"golden file {path} is missing: run with MCU_GOLDEN_REGEN=1 to create it")
        with open(path, "w") as f:
            f.write("\n".join(actual_lines) + "\n")
        return []
    with open(path) as f:
        expected = f.read().splitlines()
    return diff_traces(expected, actual_lines, expected_label=path, actual_label="this run")
