"""The plots' min/max envelope (groundstation/flightlog/envelope.py): for any series, what it
keeps is rows of the series in their order, each bucket's min and max and the series' first and
last row exactly, a bounded number of buckets and rows, gaps never bridged across a bucket's
edge, a short series kept whole, and the same result whenever its reductions ran."""
import math

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

from groundstation.flightlog.envelope import MAX_BUCKETS, Envelope

NAN = math.nan

values = st.one_of(st.floats(-1e6, 1e6, allow_nan=False), st.just(NAN),
                   st.sampled_from([0.0, 1.0, -1.0]))          # repeats: ties for the extremes


@st.composite
def series(draw, n_values=1, max_rows=600, distinct_times=False):
    """Rows (t_s, v...) with non-decreasing times (repeats allowed unless distinct_times) and
    NaN gaps."""
    step = st.floats(1e-3, 50.0)
    steps = draw(st.lists(step if distinct_times else st.one_of(st.just(0.0), step), min_size=1,
                          max_size=max_rows))
    t0 = draw(st.floats(-1e4, 1e4))
    ts = list(np.cumsum([t0] + steps[1:]))
    rows = [(float(t),) + tuple(draw(values) for _ in range(n_values)) for t in ts]
    return rows


def envelope_of(rows, n_values=1, **kw):
    env = Envelope(n_values, **kw)
    for r in rows:
        env.add(*r)
    t, cols = env.drawn()
    return env, list(zip(t, *cols))


def same(a, b) -> bool:
    """Rows (tuples of floats) equal, or lists of them; NaN equal to NaN."""
    if isinstance(a, float):
        return a == b or (a != a and b != b)
    return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))


def is_gap(row) -> bool:
    return any(math.isnan(v) for v in row[1:])


def matched_positions(drawn, rows):
    """Where each drawn row is in the series, matching in order (None if it is not a
    subsequence)."""
    pos, i = [], 0
    for d in drawn:
        while i < len(rows) and not same(rows[i], d):
            i += 1
        if i == len(rows):
            return None
        pos.append(i)
        i += 1
    return pos


SMALL = dict(max_buckets=8, exact_rows=12, chunk_rows=5)       # every path, on short series


@settings(max_examples=300, deadline=None)
@given(series())
def test_the_envelope_keeps_rows_of_the_series_in_order_and_each_bucket_extreme(rows):
    env, drawn = envelope_of(rows, **SMALL)
    pos = matched_positions(drawn, rows)
    assert pos is not None                                  # rows of the series, in its order
    assert same(drawn[0], rows[0]) and same(drawn[-1], rows[-1])    # first and last exact
    if env.exact:
        assert len(rows) <= SMALL["exact_rows"] and len(drawn) == len(rows)
        return
    k_rows = env.bucket_of([r[0] for r in rows])
    k_drawn = env.bucket_of([d[0] for d in drawn])
    assert int(k_rows.max()) < SMALL["max_buckets"]                  # bounded buckets
    assert len(set(k_drawn.tolist())) <= SMALL["max_buckets"]
    assert list(k_drawn) == [k_rows[p] for p in pos]        # each row kept in its own bucket
    for k in set(k_rows.tolist()):
        here = [r[1] for r, kr in zip(rows, k_rows) if kr == k and not is_gap(r)]
        kept = [d[1] for d, kd in zip(drawn, k_drawn) if kd == k and not is_gap(d)]
        assert bool(here) == bool(kept)
        if here:
            assert min(kept) == min(here) and max(kept) == max(here)
        # a bucket with a gap draws one
        assert any(is_gap(r) for r, kr in zip(rows, k_rows) if kr == k) == \
            any(is_gap(d) for d, kd in zip(drawn, k_drawn) if kd == k)
    # bounded rows: a bucket draws at most 4 rows a part (3 parts) and 2 NaN rows
    assert len(drawn) <= SMALL["max_buckets"] * (3 * 4 + 2)
    assert env.stored_rows <= len(drawn) + SMALL["chunk_rows"]


# a bucket with two gaps and finite rows around both (the rows next to each gap must stay;
# random series seldom have it with buckets of a few rows)
TWO_GAPS = [(i * 1.0, v) for i, v in enumerate(
    [1.0, 2.0, 3.0, NAN, 5.0, 6.0, 7.0, NAN, 9.0, 8.0, 7.0, 6.0, 5.0, 4.0, 3.0, 2.0, 1.0] * 3)]


@settings(max_examples=300, deadline=None)
@given(series(distinct_times=True))
@example(TWO_GAPS)
def test_gaps_are_bridged_only_inside_a_bucket_and_end_at_the_series_own_samples(rows):
    # distinct times: each drawn row is found where it is in the series
    env, drawn = envelope_of(rows, **SMALL)
    pos = matched_positions(drawn, rows)
    assert pos is not None
    if env.exact:
        return
    k_rows = env.bucket_of([r[0] for r in rows])
    k_drawn = env.bucket_of([d[0] for d in drawn])
    drawn_at = set(pos)
    # each bucket's first and last NaN rows are drawn
    gaps_of = {}
    for i, (r, k) in enumerate(zip(rows, k_rows)):
        if is_gap(r):
            gaps_of.setdefault(int(k), []).append(i)
    for k, gaps in gaps_of.items():
        assert gaps[0] in drawn_at and gaps[-1] in drawn_at, (k, gaps)
    # a line joins two drawn rows across a gap of the series only inside one bucket's middle:
    # between its first and last NaN rows
    for a in range(len(drawn) - 1):
        if not is_gap(drawn[a]) and not is_gap(drawn[a + 1]):
            if any(is_gap(r) for r in rows[pos[a] + 1:pos[a + 1]]):
                k = int(k_drawn[a])
                assert k_drawn[a + 1] == k
                assert gaps_of[k][0] < pos[a] and pos[a + 1] < gaps_of[k][-1]
    # a gap drawn starts and ends at the series' own samples: a drawn NaN row's finite
    # neighbours in the series are drawn too (the line stops and restarts where it did)
    for p in pos:
        if is_gap(rows[p]):
            for q in (p - 1, p + 1):
                if 0 <= q < len(rows) and not is_gap(rows[q]):
                    assert q in drawn_at, (p, q)


@settings(max_examples=150, deadline=None)
@given(series(n_values=2))
def test_a_track_keeps_the_extremes_of_both_coordinates(rows):
    env, drawn = envelope_of(rows, n_values=2, **SMALL)
    assert matched_positions(drawn, rows) is not None
    assert same(drawn[0], rows[0]) and same(drawn[-1], rows[-1])
    if env.exact:
        return
    k_rows = env.bucket_of([r[0] for r in rows])
    k_drawn = env.bucket_of([d[0] for d in drawn])
    for k in set(k_rows.tolist()):
        for j in (1, 2):
            here = [r[j] for r, kr in zip(rows, k_rows) if kr == k and not is_gap(r)]
            kept = [d[j] for d, kd in zip(drawn, k_drawn) if kd == k and not is_gap(d)]
            assert (min(here), max(here)) == (min(kept), max(kept)) if here else not kept


@settings(max_examples=150, deadline=None)
@given(series(), st.integers(1, 40))
def test_the_result_does_not_depend_on_when_the_reductions_ran(rows, chunk_rows):
    # reducing kept rows with new ones is reducing the whole series once
    _, every_few = envelope_of(rows, max_buckets=8, exact_rows=12, chunk_rows=chunk_rows)
    _, once = envelope_of(rows, max_buckets=8, exact_rows=12, chunk_rows=10**6)
    assert same(every_few, once)


@settings(max_examples=100, deadline=None)
@given(series(max_rows=60))
def test_a_short_series_is_kept_whole(rows):
    _, drawn = envelope_of(rows)                            # the defaults: 16 384 rows exact
    assert same(drawn, rows)


def test_the_default_bound_covers_every_pixel_column_twice_at_any_length():
    # one value a 50 Hz sample for 2 h, noisy: buckets at most 4096, at least 2048 over the
    # span (2.56 to the 800 pixel columns of an 8 in figure at 100 dpi), rows at most 4 a bucket
    env = Envelope()
    rng = np.random.default_rng(7)
    noise = rng.normal(size=360_000)
    for i, v in enumerate(noise):
        env.add(i * 0.02, float(v))
    t, (v,) = env.drawn()
    k = env.bucket_of(t)
    assert 2048 <= int(k[-1]) + 1 <= MAX_BUCKETS
    assert len(set(k.tolist())) == int(k[-1]) + 1           # no bucket empty
    assert len(t) <= 4 * MAX_BUCKETS
    assert min(v) == noise.min() and max(v) == noise.max()


def test_rows_added_after_drawing_continue_the_envelope():
    rows = [(i * 0.5, float((i * 7) % 11)) for i in range(200)]
    env = Envelope(**SMALL)
    for r in rows[:100]:
        env.add(*r)
    env.drawn()
    for r in rows[100:]:
        env.add(*r)
    _, whole = envelope_of(rows, **SMALL)
    t, (v,) = env.drawn()
    assert list(zip(t, v)) == whole
