"""Suite-wide settings: hypothesis profiles (ci is derandomised so CI runs are reproducible, and
keeps no example database: .hypothesis/ would be one file tree shared by the xdist workers, and
examples replayed from an earlier run would make a run depend on the one before it)."""
import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci", derandomize=True, deadline=None, max_examples=100, database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("dev", deadline=None, max_examples=1000)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
pytest_plugins = ["pytester"]      # tests/firmware_emu/testing/test_plugin.py runs a user's pytest
