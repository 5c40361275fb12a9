"""The export and the plots read the flight log as a stream: the external sort behind
control.csv is exactly sorted()'s with bounded memory, the streamed replay gives the packets the
whole-log replay gives, and a failed export leaves no file, half or whole."""
import os
import random

import pytest

from groundstation.flightlog import external_sort
from groundstation.flightlog.csv_export import export_csv
from groundstation.flightlog.external_sort import ExternalSort
from groundstation.flightlog.replay import LogReplay, replay_log

from tests.groundstation.test_flightlog import _flight


@pytest.mark.parametrize("run_items", [1, 7, 100, 10_000])
def test_the_external_sort_is_sorted_exactly_and_holds_at_most_a_run(run_items, monkeypatch):
    monkeypatch.setattr(external_sort, "BLOCK_ITEMS", 5)      # runs of several blocks
    rng = random.Random(run_items)
    keys = [(rng.randrange(50) / 4.0, rng.randrange(2), i) for i in range(1000)]
    s = ExternalSort(run_items=run_items)
    most = 0
    for k in keys:
        s.add(k, ("row", k))
        most = max(most, len(s._buffer))
    assert most <= run_items                    # never more than a run in memory while adding
    assert list(s) == [(k, ("row", k)) for k in sorted(keys)]
    s.close()


def test_the_streamed_replay_gives_what_the_whole_replay_gives(tmp_path):
    path, _ = _flight(tmp_path, seconds=2.0)
    whole = replay_log(str(path))
    replay = LogReplay(str(path))
    events = list(replay.events())
    assert [(e[1], e[2].raw) for e in events if e[0] == "imu"] == \
        [(r.t_s, p.raw) for p, r in whole.imu]
    assert [e[3] for e in events if e[0] == "camera"] == [r for _, r in whole.camera]
    assert [(e[1], e[2].raw) for e in events if e[0] == "uplink"] == \
        [(t, p.raw) for t, p in whole.uplink]
    assert [repr(e[2]) for e in events if e[0] == "control"] == [repr(c) for c in whole.control]
    assert replay.report == whole.report and replay.config == whole.config
    # a second pass reads the file again, to the same events
    assert len(list(replay.events())) == len(events)


def test_an_export_that_fails_half_way_leaves_no_file_behind(tmp_path):
    path, _ = _flight(tmp_path, seconds=1.0)
    replay = LogReplay(str(path))

    class Failing:
        config, report, port_stats = replay.config, {}, {}

        def events(self):
            for n, e in enumerate(replay.events()):
                if n == 100:
                    raise OSError(28, "No space left on device")
                yield e
    out = tmp_path / "csv"
    with pytest.raises(OSError):
        export_csv(path, out, data=Failing())
    assert os.listdir(out) == []                 # neither the CSV files nor their .partial
    report = export_csv(path, out)
    assert sorted(os.listdir(out)) == ["camera.csv", "control.csv", "gps.csv", "imu.csv"]
    assert all(n > 0 for n in report.files.values())
