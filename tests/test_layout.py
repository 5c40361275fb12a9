"""The house's one-way import rule (DESIGN.md): protocol <- plant, groundstation <- firmware_emu.

DESIGN.md: "firmware_emu/ ... Imports protocol and plant; its bench may host the ground
station's core for in-process runs." So of firmware_emu only the bench (firmware_emu/bench/)
may import groundstation, and only the parts a bench hosting the core on virtual time uses:
- the core and what it is built from: groundstation.core, .clock, .config, .control,
  .calibration (the core's own configuration types and references);
- the operator's command language, groundstation.cli.commands and groundstation.cli.script:
  a scenario's [[operator]] is written in `airship-gs --headless`'s words, and the bench
  hosts the operator that speaks them, so it is part of what the bench hosts;
- groundstation.flightlog: `airship-emu run` writes out/'s CSV files and plots with the
  ground station's own exporters, so that they are the ones an operator would get.
Not the live side (groundstation.links, .ui, .cli.main, .cli.headless): those read the wall
clock and open ports, which an in-process, deterministic run must not.
"""
import ast
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
ALLOWED = {
    "protocol": set(),
    "plant": {"protocol"},
    "groundstation": {"protocol"},
    "firmware_emu": {"protocol", "plant"},
}
BENCH = "firmware_emu/bench/"
BENCH_MAY_IMPORT_FROM_GROUNDSTATION = (
    "groundstation.core", "groundstation.clock", "groundstation.config",
    "groundstation.control", "groundstation.calibration",
    "groundstation.cli.commands", "groundstation.cli.script",
    "groundstation.flightlog",
)


def _imports(path: pathlib.Path):
    tree = ast.parse(path.read_text(), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.lineno, node.module


def _under(name: str, prefix: str) -> bool:
    return name == prefix or name.startswith(prefix + ".")


def violation(rel_path: str, module: str) -> str | None:
    """Why the file at rel_path (from the repository root, '/'-separated) may not import
    module, or None if it may."""
    pkg = rel_path.split("/")[0]
    root = module.split(".")[0]
    if pkg not in ALLOWED or root not in ALLOWED or root == pkg or root in ALLOWED[pkg]:
        return None
    if pkg == "firmware_emu" and root == "groundstation":
        if not rel_path.startswith(BENCH):
            return "only firmware_emu/bench/ may import groundstation (DESIGN.md)"
        if any(_under(module, p) for p in BENCH_MAY_IMPORT_FROM_GROUNDSTATION):
            return None
        return ("the bench may import groundstation's core, command language and flight-log "
                "exporters only, not its live side")
    return f"{pkg} may import only {sorted(ALLOWED[pkg]) or 'nothing of ours'}"


def test_packages_import_only_downstream():
    bad = []
    for pkg in ALLOWED:
        for f in (ROOT / pkg).rglob("*.py"):
            rel = f.relative_to(ROOT).as_posix()
            for lineno, name in _imports(f):
                why = violation(rel, name)
                if why:
                    bad.append(f"{rel}:{lineno} imports {name}: {why}")
    assert not bad, "imports against the one-way rule:\n" + "\n".join(bad)


@pytest.mark.parametrize("rel_path, module, allowed", [
    # the bench hosts the core and the operator's command language
    ("firmware_emu/bench/ends/peers/ground_station.py", "groundstation.core", True),
    ("firmware_emu/bench/ends/peers/ground_station.py", "groundstation.cli.commands", True),
    ("firmware_emu/bench/ends/peers/operator.py", "groundstation.cli.script", True),
    ("firmware_emu/bench/outputs/run.py", "groundstation.flightlog.csv_export", True),
    # ... but not the live, wall-clock side
    ("firmware_emu/bench/outputs/run.py", "groundstation.links.live", False),
    ("firmware_emu/bench/outputs/run.py", "groundstation.ui.app", False),
    ("firmware_emu/bench/outputs/run.py", "groundstation.cli.headless", False),
    # the rest of firmware_emu may not import groundstation at all, not even the commands
    ("firmware_emu/devices/wind_vane.py", "groundstation.calibration", False),
    ("firmware_emu/firmware/main_loop.py", "groundstation.core", False),
    ("firmware_emu/mcu/peripherals/uart.py", "groundstation.cli.commands", False),
    ("firmware_emu/benchmarks.py", "groundstation.core", False),   # "bench" is a folder
    # the other directions of the rule
    ("firmware_emu/devices/wind_vane.py", "plant.wind", True),
    ("groundstation/core/station.py", "protocol.link", True),
    ("groundstation/core/station.py", "firmware_emu.bench", False),
    ("groundstation/core/station.py", "plant", False),
    ("plant/serve.py", "protocol.plantlink", True),
    ("plant/hull.py", "groundstation.config", False),
    ("protocol/link.py", "plant", False),
])
def test_the_rule_itself(rel_path, module, allowed):
    assert (violation(rel_path, module) is None) == allowed, violation(rel_path, module)


def test_groundstation_core_does_not_import_firmware_or_plant():
    # groundstation must run unchanged against the real gondola: protocol only.
    for f in (ROOT / "groundstation").rglob("*.py"):
        for _, name in _imports(f):
            assert name.split(".")[0] not in {"plant", "firmware_emu"}, f


# -- the scheduler owns its entries (issue 10) ---------------------------------------------------
SCHEDULER_PRIVATE = {"_heap", "_seq", "_cpu_seq", "_cpu_fn"}
SCHEDULER = "firmware_emu/mcu/scheduler.py"


def _private_scheduler_reads(path: pathlib.Path):
    """(line, text) of every `x._heap`/`x._seq`/... where x is not `self`, and of `self._heap`
    (only the scheduler has a heap)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and node.attr in SCHEDULER_PRIVATE:
            own = isinstance(node.value, ast.Name) and node.value.id == "self"
            if not own or node.attr == "_heap":
                yield node.lineno, ast.unparse(node)


def test_no_module_but_the_scheduler_touches_its_heap_or_insertion_numbers():
    found = []
    for pkg in ALLOWED:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            rel = path.relative_to(ROOT).as_posix()
            if rel == SCHEDULER:
                continue
            found += [f"{rel}:{line}: {text}" for line, text in _private_scheduler_reads(path)]
    assert found == [], "outside scheduler.py (use push/cancel/reserve/set_cpu):\n" + "\n".join(found)


def test_the_scheduler_rule_sees_a_reach_into_the_heap(tmp_path):
    p = tmp_path / "m.py"
    p.write_text("def f(sched):\n    sched._seq += 1\n    return sched._heap[0]\n")
    assert [t for _, t in _private_scheduler_reads(p)] == ["sched._seq", "sched._heap"]
