"""The flight-log plots keep a bounded amount of data whatever the flight's length (issue 10:
memory flat with plots): the one pass over a synthetic flight keeps no more for a flight 6x as
long once its series are past their exact form, and every line drawn from a long flight has at
most its envelope's bound of points."""
import math
import os
import tracemalloc
from types import SimpleNamespace

from groundstation.config import GroundStationConfig
from groundstation.flightlog import envelope, plots
from groundstation.flightlog.envelope import MAX_BUCKETS


def _noise(i: int, salt: int) -> float:
    """Deterministic noise in [-1, 1) (a linear congruence), with a spike now and then."""
    x = ((i * 1103515245 + salt * 12345) % 2**31) / 2**30 - 1.0
    return x * 40.0 if i % 997 == salt else x


class SyntheticFlight:
    """What LogReplay.events() gives for a flight, made up: the 50 Hz IMU, 5 Hz GPS with a
    5 s dropout every 2 minutes (its values None: gaps), the 25 Hz camera (every 9th fix
    invalid), 2 Hz control records and 10 Hz MOTORS commands."""

    config = GroundStationConfig()

    def __init__(self, seconds: float):
        self.seconds = seconds

    def require_flight_log(self, source=None) -> None:
        pass                                    # it is one

    def events(self):
        for i in range(int(self.seconds * 50)):
            t = i * 0.02
            yield "imu", t, None, SimpleNamespace(t_s=t, **{
                name: 10.0 * math.sin(t / 30.0 + j) + _noise(i, j)
                for j, name in enumerate(plots.IMU_DRAWN)})
            if i % 10 == 0:
                dropout = 60.0 <= (t % 120.0) < 65.0
                yield "gps", t, None, SimpleNamespace(t_s=t, **{
                    name: None if dropout else 5.0 * math.cos(t / 60.0 + j) + _noise(i, 20 + j)
                    for j, name in enumerate(plots.GPS_DRAWN)})
            if i % 2 == 0:
                yield "camera", t, None, SimpleNamespace(t_s=t, valid=i % 18 != 0, **{
                    name: 3.0 * math.sin(t / 45.0 + j) + 0.1 * _noise(i, 40 + j)
                    for j, name in enumerate(plots.CAMERA_DRAWN)})
            if i % 25 == 0:
                yield "control", t, {"t_s": t, "heading_ref_deg": 90.0 * ((i // 3000) % 4)}, None
            if i % 5 == 0:
                yield "uplink", t, SimpleNamespace(name="MOTORS", fields={
                    "motor1_permille": int(600 * _noise(i, 60)),
                    "motor2_permille": int(600 * _noise(i, 61))}), None


def _peak_bytes_of_the_data_pass(seconds: float) -> int:
    tracemalloc.start()
    try:
        kept = plots._columns(SyntheticFlight(seconds))
        assert all(kept)
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_the_plots_data_pass_keeps_no_more_for_a_longer_flight(monkeypatch):
    # with a bound of 16 buckets (every series exact up to 64 rows) a 3 min flight has every
    # series past its exact form (the 2 Hz control: 360 rows); 18 min are 6x the rows. The
    # columns kept before (8 bytes a value) would take 6x; allowed: 10 % more
    monkeypatch.setattr(envelope, "MAX_BUCKETS", 16)
    short = _peak_bytes_of_the_data_pass(3 * 60)
    long = _peak_bytes_of_the_data_pass(18 * 60)
    assert long <= 1.10 * short, (short, long)


def test_every_line_of_a_long_flight_s_plots_has_a_bounded_number_of_points(tmp_path,
                                                                             monkeypatch):
    most, in_pieces = {}, {}
    save = plots.save_figure

    def counting(fig, path, dpi, decimated=False):
        most[os.path.basename(path)] = max(
            (len(line.get_xdata()) for ax in fig.axes for line in ax.get_lines()), default=0)
        in_pieces[os.path.basename(path)] = decimated
        save(fig, path, dpi, decimated)
    monkeypatch.setattr(plots, "save_figure", counting)
    paths = plots.plot_log("synthetic", tmp_path, data=SyntheticFlight(6 * 60))
    assert [os.path.basename(p) for p in paths] == [f"{n}.png" for n in plots.PLOT_NAMES]
    # at most 4 rows a bucket with no gap; the IMU's lines are decimated (18 000 rows each to
    # at most 16 384 points, at least 2 a bucket of the 2048 over the flight); the rest, fewer
    # than 16 384 rows, drawn point for point
    assert most["acceleration.png"] <= 4 * MAX_BUCKETS and most["yaw_rate.png"] >= 2 * 2048
    assert most["gps_position.png"] == 6 * 60 * 5               # 1800 GPS packets
    assert most["ground_track.png"] == 6 * 60 * 25 * 8 // 9     # 8000 valid camera fixes
    # a figure with a decimated line is drawn in small pieces (Agg's memory), the rest whole
    assert in_pieces == {name + ".png": name in ("acceleration", "yaw_rate", "heading", "wind",
                                                 "pitch_roll", "motor_thrust")
                         for name in plots.PLOT_NAMES}
