"""The pacer on a fake wall clock: it waits until each slice is due, notes lag, and skips ahead
(counting) when the host falls more than max_lag_s behind."""
import pytest

from firmware_emu.bench.kernel.pacer import Pacer


class FakeClock:
    def __init__(self):
        self.t = 100.0
        self.slept = []

    def now_s(self):
        return self.t

    def sleep(self, s):
        self.slept.append(s)
        self.t += s


def test_waits_until_each_virtual_instant_is_due():
    c = FakeClock()
    p = Pacer(speed=1.0, slice_s=0.002, clock=c)
    p.start(0.0)
    for k in range(1, 6):
        assert p.wait_until(0.002 * k) == 0.0
        assert c.t == pytest.approx(100.0 + 0.002 * k, abs=1e-12)
    assert p.late_slices == 0 and p.skips == 0


def test_speed_compresses_wall_time():
    c = FakeClock()
    p = Pacer(speed=10.0, clock=c)
    p.start(0.0)
    p.wait_until(1.0)
    assert c.t == pytest.approx(100.1, abs=1e-12), "10 virtual s per wall s"


def test_a_small_lag_is_noted_but_kept_so_virtual_time_catches_up():
    c = FakeClock()
    p = Pacer(slice_s=0.002, max_lag_s=0.1, clock=c)
    p.start(0.0)
    c.t += 0.05                       # the host stalls 50 ms
    assert p.wait_until(0.002) == pytest.approx(0.048, abs=1e-12)
    assert p.late_slices == 1 and p.skips == 0
    # no re-anchoring below max_lag: the next slices run at once until back on schedule
    assert p.wait_until(0.05) == pytest.approx(0.0, abs=1e-12)
    assert p.due(0.06) == pytest.approx(100.06, abs=1e-12)


def test_a_lag_beyond_max_lag_is_skipped_and_counted():
    c = FakeClock()
    p = Pacer(slice_s=0.002, max_lag_s=0.1, clock=c)
    p.start(0.0)
    c.t += 0.5                        # half a second lost (e.g. the machine was suspended)
    lag = p.wait_until(0.002)
    assert lag == pytest.approx(0.498, abs=1e-12)
    assert p.skips == 1 and p.skipped_wall_s == pytest.approx(0.498, abs=1e-12)
    # re-anchored: the next slice is due one slice later, not 0.5 s of flat-out catching up
    p.wait_until(0.004)
    assert c.t == pytest.approx(100.502, abs=1e-12)
    assert p.stats()["max_lag_seen_s"] == pytest.approx(0.498, abs=1e-12)


def test_bad_parameters_are_refused():
    with pytest.raises(ValueError, match="--speed"):
        Pacer(speed=0)
    with pytest.raises(ValueError, match="slice_s"):
        Pacer(slice_s=-1)
