"""An hour in 4 m/s gusty Dryden wind (plus a 3 m/s 1-cos gust): nothing blows up, the tether
holds, the airship stays on its sphere."""
import numpy as np

from tests.plant.helpers import run_scenario


def test_an_hour_of_gusty_dryden_wind_stays_finite_and_the_tether_within_bounds():
    rows = run_scenario("gusty-dryden-4", 3600.0, rate_hz=20.0)      # every step
    assert np.all(np.isfinite(rows))
    eta = np.linalg.norm(rows[:, 1:4], axis=1)
    stretch = eta - 20.0
    # 1000 N/m: measured max tension 49.8 N (net lift 22 N + drag + gust loads), stretch 4.9 cm;
    # bounds at about 2x: 0.1 m and 100 N. A runaway would be metres.
    assert stretch.max() < 0.1
    assert rows[:, 13].max() < 100.0
    assert np.all(rows[:, 3] < 0.0)                 # never on or below the ground
    assert np.abs(rows[:, 4]).max() < 45.0 and np.abs(rows[:, 5]).max() < 45.0   # roll, pitch deg
    print(f"max stretch {stretch.max():.4f} m, max tension {rows[:, 13].max():.1f} N, "
          f"min altitude {-rows[:, 3].max():.2f} m, max |roll| {np.abs(rows[:, 4]).max():.1f} deg, "
          f"max |pitch| {np.abs(rows[:, 5]).max():.1f} deg")
