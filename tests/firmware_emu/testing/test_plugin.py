"""The pytest plugin as a user meets it: registered by the package's entry point, loaded by a
pytest in another directory with no conftest, its fixture flying a scenario once per session;
and docs/testing.md's worked examples being this project's own test file, word for word."""
import pathlib
import re
from importlib.metadata import entry_points

ROOT = pathlib.Path(__file__).resolve().parents[3]


def test_the_package_registers_the_plugin_for_pytest():
    eps = [e for e in entry_points(group="pytest11") if e.name == "airship_rig"]
    assert len(eps) == 1 and eps[0].value == "firmware_emu.testing.plugin"


def test_the_docs_worked_examples_are_the_project_s_timing_tests():
    doc = (ROOT / "docs" / "testing.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", doc, re.S)
    example = (ROOT / "tests" / "e2e" / "test_gondola_timing.py").read_text()
    assert example in blocks, "docs/testing.md quotes tests/e2e/test_gondola_timing.py whole"


USER_TEST = '''
from firmware_emu.testing import assert_period

def test_t1(airship_rig):
    run = airship_rig("checkout", duration_s=0.5, trace=True, taps=["radio-down"])
    assert_period(run.trace.irq("T1"), 147456, tol_cycles=0)
    assert run.taps["radio-down"].data and run.summary["simulated_s"] == 0.5

def test_the_same_run_again_is_the_same_object(airship_rig):
    a = airship_rig("checkout", duration_s=0.5, trace=True, taps=["radio-down"])
    assert a is airship_rig("checkout", duration_s=0.5, trace=True, taps=["radio-down"])

def test_a_moved_period_fails_saying_what_moved(airship_rig):
    run = airship_rig("checkout", duration_s=0.5, trace=True, taps=["radio-down"])
    assert_period(run.trace.irq("T1"), 147455, tol_cycles=0)
'''


def test_a_user_s_repository_gets_the_fixture_from_the_entry_point(pytester):
    pytester.makepyfile(test_user=USER_TEST)
    keep = pytester.path / "kept"
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider", "-q", f"--airship-rig-keep={keep}")
    result.assert_outcomes(passed=2, failed=1)
    result.stdout.fnmatch_lines(["*AssertionError: T1 period 147456 cycles at event 1, expected 147455 +- 0 *"])
    kept = list(keep.glob("main/000-checkout/*"))
    assert {p.name for p in kept} >= {"summary.json", "radio-down.bin", "trace.mcutrace"}
    assert not list(keep.glob("main/001-*")), "one flight for the three tests"
