"""summary.json's error statistics: moments over the run and after the settling time, and the
time to settle within a band since the latest change of reference."""
import math

import pytest

from firmware_emu.bench.outputs.summary import ErrorSeries


def test_moments_over_the_run_and_after_the_settling_time():
    s = ErrorSeries(band=1.0, settle_after_s=2.0)
    for t, x in ((0.0, 4.0), (1.0, -3.0), (2.0, 0.5), (3.0, -0.5)):
        s.add(t, x)
    d = s.to_dict()
    assert d["samples"] == 4 and d["mean"] == pytest.approx(0.25) and d["max_abs"] == 4.0
    assert d["rms"] == pytest.approx(math.sqrt((16 + 9 + 0.25 + 0.25) / 4))
    assert d["final"] == -0.5
    assert d["after_settling"] == {"samples": 2, "mean": 0.0, "rms": 0.5, "max_abs": 0.5, "final": -0.5}


def test_settling_is_the_start_of_the_last_in_band_stretch_counted_from_the_epoch():
    s = ErrorSeries(band=1.0, settle_after_s=100.0)
    for t, x in ((0.0, 5.0), (1.0, 0.5), (2.0, 1.5), (3.0, 0.9), (4.0, 0.2)):
        s.add(t, x, epoch_s=0.0)
    d = s.to_dict()
    assert d["settled_at_s"] == 3.0 and d["time_to_settle_s"] == 3.0
    assert d["after_settling"] is None, "no sample after 100 s"
    # a new reference restarts the clock; leaving the band at the end means not settled
    s.add(5.0, 3.0, epoch_s=5.0)
    d = s.to_dict()
    assert d["settled_at_s"] is None and d["time_to_settle_s"] is None and d["epoch_s"] == 5.0
    s.add(6.0, 0.1, epoch_s=5.0)
    assert s.to_dict()["time_to_settle_s"] == 1.0
