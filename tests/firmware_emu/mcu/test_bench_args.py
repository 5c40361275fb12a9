"""The MCU benchmarks' command lines: bad arguments get argparse's usage line and the problem
(exit 2), not a traceback; good ones parse to what the scripts run."""
import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))
BENCH = os.path.join(ROOT, "benchmarks")
sys.path.insert(0, BENCH)


@pytest.mark.parametrize("argv,problem", [
    (["abc"], "virtual_seconds must be a number of seconds, got 'abc'"),
    (["-5"], "virtual_seconds must be positive"),
    (["1", "--repeat=0"], "--repeat must be at least 1"),
    (["1", "--repeat=x"], "--repeat must be a whole number"),
    (["1", "--tx=nope"], "invalid choice: 'nope'"),
    (["1", "2"], "unrecognized arguments: 2"),
])
def test_bench_mcu_rejects_bad_arguments_with_a_usage_error(argv, problem, capsys):
    import bench_mcu
    with pytest.raises(SystemExit) as e:
        bench_mcu.parse_args(argv)
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: benchmarks/bench_mcu.py") and problem in err and "Traceback" not in err


def test_bench_mcu_parses_good_arguments():
    import bench_mcu
    a = bench_mcu.parse_args(["2.5", "--tx=interrupt", "--repeat=4", "--no-profile"])
    assert (a.virtual_seconds, a.tx, a.repeat, a.no_profile) == (2.5, "interrupt", 4, True)
    a = bench_mcu.parse_args([])
    assert (a.virtual_seconds, a.tx, a.repeat, a.no_profile) == (60.0, "both", 3, False)


@pytest.mark.parametrize("script,argv,problem", [
    ("bench_mcu.py", ["abc"], "got 'abc'"),
    ("bench_mcu_vs_rev.py", ["main", "abc"], "expected a float, got 'abc'"),
    ("bench_mcu_vs_rev.py", ["main", "1", "0"], "must be at least 1"),
    ("bench_mcu_ops.py", ["abc"], "unrecognized arguments: abc"),
])
def test_each_mcu_benchmark_script_exits_2_with_one_error_line(script, argv, problem):
    r = subprocess.run([sys.executable, os.path.join(BENCH, script), *argv], capture_output=True,
                       text=True, cwd=ROOT, timeout=60)
    assert r.returncode == 2 and r.stdout == ""
    assert "Traceback" not in r.stderr and problem in r.stderr.splitlines()[-1], r.stderr
