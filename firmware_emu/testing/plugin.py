"""The pytest plugin (entry point `pytest11`: loaded by any pytest in an environment where
airship-rig is installed): the `airship_rig` fixture.

    def test_t1_is_20_ms(airship_rig):
        run = airship_rig("checkout", duration_s=3, trace=True)
        assert_period(run.trace.irq("T1"), 147456, tol_cycles=0)

`airship_rig(scenario, *, duration_s=None, seed=None, overrides=(), taps=(), trace=False,
vcd=False, timeline=False, peer="auto")` flies the scenario (a built-in name or a TOML file) in
this process and returns a rig_run.RigRun. A run is deterministic, so the same arguments give
the same run: it is flown once per test session (per xdist worker) and shared; each run has a
directory of its own under pytest's tmp_path_factory, so parallel workers share no files.

`--airship-rig-keep DIR`: fly into DIR/<n>-<scenario> instead, and keep the files (taps, trace,
VCD, timeline, summary.json) for a look in GTKWave, PulseView or Perfetto.
"""
from __future__ import annotations

import os
import re

import pytest

__all__ = ["airship_rig"]


def pytest_addoption(parser):
    group = parser.getgroup("airship-rig")
    group.addoption("--airship-rig-keep", metavar="DIR", default=None,
                    help="fly the airship_rig runs into DIR and keep their files")


class _RigFlier:
    def __init__(self, base_dir):
        self.base_dir = base_dir
        self.cache = {}

    def __call__(self, scenario, *, duration_s=None, seed=None, overrides=(), taps=(), trace=False,
                 vcd=False, timeline=False, peer="auto"):
        from .rig_run import fly
        key = (os.fspath(scenario), duration_s, seed, tuple(overrides), tuple(sorted(taps)), bool(trace),
               bool(vcd), bool(timeline), peer)
        run = self.cache.get(key)
        if run is None:
            label = re.sub(r"[^A-Za-z0-9_.-]+", "_", os.path.basename(os.fspath(scenario)))[:40]
            out = os.path.join(self.base_dir, f"{len(self.cache):03d}-{label}")
            run = fly(scenario, out_dir=out, duration_s=duration_s, seed=seed, overrides=overrides,
                      taps=taps, trace=trace, vcd=vcd, timeline=timeline, peer=peer)
            self.cache[key] = run
        return run


@pytest.fixture(scope="session")
def _airship_rig_flier(request, tmp_path_factory):
    keep = request.config.getoption("--airship-rig-keep")
    if keep:
        # this process's xdist worker ("gw0", ...; "main" without xdist): from the config, not
        # the environment, which a pytest started by a test would inherit
        worker = getattr(request.config, "workerinput", {}).get("workerid", "main")
        base = os.path.join(keep, worker)
        os.makedirs(base, exist_ok=True)
    else:
        base = str(tmp_path_factory.mktemp("airship_rig"))
    return _RigFlier(base)


@pytest.fixture
def airship_rig(_airship_rig_flier):
    """A function that flies a scenario and returns its RigRun (see this module's docstring)."""
    return _airship_rig_flier
