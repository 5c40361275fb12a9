"""Deterministic noise: pure in time, seeded, with the statistics it claims."""
import math
import random

import numpy as np
import pytest

from firmware_emu.devices.noise import BLOCK, GaussMarkov, GridNoise, sequential_generator, stream_id


def test_grid_noise_is_a_pure_function_of_time_whatever_the_order_of_evaluation():
    times = [i * 0.0137 for i in range(3 * BLOCK)]        # spans several blocks
    forward = GridNoise(7, "s", 1.0, 0.005)
    a = [forward.value(t) for t in times]
    shuffled = list(times)
    random.Random(1).shuffle(shuffled)
    other = GridNoise(7, "s", 1.0, 0.005)
    b = dict((t, other.value(t)) for t in shuffled)
    assert a == [b[t] for t in times]                       # bit-identical
    assert forward.value(times[5]) == a[5]                  # asking again changes nothing


def test_grid_noise_holds_one_value_per_cell():
    n = GridNoise(3, "s", 1.0, 0.01)
    assert n.value(0.0101) == n.value(0.0199) != n.value(0.0201)


def test_seeds_and_streams_are_independent():
    t = [i * 0.01 for i in range(2000)]
    a = np.array([GridNoise(1, "x", 1.0, 0.01).value(x) for x in t])
    b = np.array([GridNoise(2, "x", 1.0, 0.01).value(x) for x in t])
    c = np.array([GridNoise(1, "y", 1.0, 0.01).value(x) for x in t])
    # independent N(0,1) series of 2000: |correlation| < 4 / sqrt(2000) = 0.09 (4 sigma)
    assert abs(np.corrcoef(a, b)[0, 1]) < 0.09
    assert abs(np.corrcoef(a, c)[0, 1]) < 0.09


def test_grid_noise_has_the_stated_rms():
    n = GridNoise(11, "rms", 0.4, 0.0125)
    v = np.array([n.value((k + 0.5) * 0.0125) for k in range(20000)])
    # std of the sample std for N = 20000 is 0.4 / sqrt(2N) = 0.5 %: 3 % is > 5 sigma
    assert v.std() == pytest.approx(0.4, rel=0.03)
    assert abs(v.mean()) < 5 * 0.4 / math.sqrt(20000)


def test_zero_std_draws_nothing_and_is_exactly_zero():
    assert GridNoise(1, "z", 0.0, 0.01).value(123.0) == 0.0


def test_bad_seed_and_negative_time_are_refused():
    with pytest.raises(ValueError, match="seed"):
        GridNoise(-1, "x", 1.0, 0.01)
    with pytest.raises(ValueError, match="negative time"):
        GridNoise(1, "x", 1.0, 0.01).value(-0.1)


def test_stream_ids_are_stable_across_processes():
    # SHA-256 based, not Python's salted hash(): a fixed value forever
    assert stream_id("gyro.rate") == int.from_bytes(
        __import__("hashlib").sha256(b"gyro.rate").digest()[:8], "little")


def test_gauss_markov_has_its_sigma_and_correlation_time():
    sigma, tau, dt = 2.0, 60.0, 0.25
    gm = GaussMarkov(sequential_generator(5, "gm"), sigma, tau)
    x = np.array([gm.at(k * dt) for k in range(400_000)])      # 100 000 s = 1667 tau
    # about N / (2 tau / dt) = 830 independent pieces: the std is good to ~1/sqrt(2 x 830) = 2.5 %
    assert x.std() == pytest.approx(sigma, rel=0.1)
    lag = int(tau / dt)
    r = np.corrcoef(x[:-lag], x[lag:])[0, 1]
    assert r == pytest.approx(math.exp(-1.0), abs=0.08)       # e^-1 at one time constant
    with pytest.raises(ValueError, match="before"):
        gm.at(1.0)


@pytest.mark.parametrize("block", [2, 6, 1024])
def test_normal_draws_in_blocks_are_the_generators_pairs_call_after_call(block):
    """The camera's pixel noise is drawn in blocks; every pair must be the one
    standard_normal(2) would have given at that call (==: the bench's bytes must not move),
    across block boundaries."""
    from firmware_emu.devices.noise import NormalDraws

    draws = NormalDraws(sequential_generator(4, "camera.pixels"), block)
    reference = sequential_generator(4, "camera.pixels")
    for _ in range(700):
        want = tuple(float(x) for x in reference.standard_normal(2))
        got = draws.pair()
        assert got == want and all(type(x) is float for x in got)


def test_normal_draws_refuse_an_odd_block():
    from firmware_emu.devices.noise import NormalDraws

    with pytest.raises(ValueError, match="block"):
        NormalDraws(sequential_generator(1, "x"), 7)
