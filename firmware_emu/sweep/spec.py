"""A sweep's spec (docs/sweeps.md): the TOML file `airship-emu sweep SPEC.toml` reads.

    scenario = "thesis-wind-3-30"      # a built-in name, or a file (relative: to the spec's folder)
    duration_s = 120                   # default: the scenario's
    seeds = [1, 2, 3]                  # default: [the scenario's seed]
    [axes]                             # any --set key: a list of values or {from, to, steps}
    "wind.speed_mps" = [1.0, 2.0, 3.0]
    "motors.max_forward_thrust_n" = { from = 1.0, to = 3.0, steps = 5 }
    [links]                            # keys that follow an axis: the same value, or scale/offset
    "groundstation.mixer.max_forward_thrust_n" = "motors.max_forward_thrust_n"
    "groundstation.mixer.max_yaw_moment_nm" = { axis = "motors.max_forward_thrust_n", scale = 0.857 }
    [sample]                           # optional: instead of the full grid
    method = "latin-hypercube"         # or "random"
    count = 200
    seed = 7
    [criteria]                         # upper bounds on metrics: what "held" means
    position_error_max_m = 2.0
    heading_error_max_deg = 10.0
    [report]                           # optional: the least value of an axis that holds
    least = "motors.max_forward_thrust_n"

Everything is checked here, before any flight: unknown keys, empty axes, a range that is not
one, a link to no axis, a criterion that is no metric, and (check_against_scenario) every
axis value and linked value applied to the scenario one axis at a time, and the first point
with every axis at once, through the bench's own loaders (a key the scenario does not accept,
a value out of range). Each problem is one SpecError line naming the key (exit 2).
"""
from __future__ import annotations

import hashlib
import math
import pathlib
import tomllib
from dataclasses import dataclass, field
from importlib import resources

from plant.config import ScenarioError
from plant.config.bounds import check_duration

from .metrics import NUMERIC_METRICS

__all__ = ["SpecError", "Axis", "Link", "Sample", "SweepSpec", "load_spec", "parse_spec",
           "builtin_specs", "builtin_spec_path", "check_against_scenario", "toml_literal",
           "DEFAULT_CRITERIA", "SAMPLE_METHODS"]

TOP_LEVEL = ("scenario", "duration_s", "seeds", "axes", "links", "sample", "criteria", "report")
SAMPLE_METHODS = ("latin-hypercube", "random")
# the example, and what a spec without [criteria] is judged by (docs/sweeps.md)
DEFAULT_CRITERIA = {"position_error_max_m": 2.0, "heading_error_max_deg": 10.0}
# scenario keys a sweep sets in its own words (duration_s, seeds), or that name no flight
RESERVED_KEYS = ("name", "description", "duration_s", "seed")


class SpecError(ScenarioError):
    """A bad spec: one line naming the key (the command line prints it and exits 2)."""


def _quote(key: str) -> str:
    return f'"{key}"' if "." in key else key


def toml_literal(v) -> str:
    """A value as TOML writes it (the `--set` syntax and spec.toml as run)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_literal(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_quote(k)} = {toml_literal(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"no TOML literal for {type(v).__name__}")


def _tidy(x: float) -> float:
    """A computed grid value without binary noise in its last digits (1.5, not 1.5000000000000002)."""
    return float(f"{x:.12g}")


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _kind(v) -> str:
    return "number" if _is_number(v) else "bool" if isinstance(v, bool) else "string"


@dataclass(frozen=True)
class Axis:
    """One axis: `values` (the grid's, in order) or, sampled, the interval `low`..`high`."""

    key: str
    kind: str                       # "number", "string" or "bool"
    values: tuple = ()              # list axes, and range axes with steps
    low: float | None = None        # range axes
    high: float | None = None
    written: object = None          # as the spec wrote it (spec.toml as run)

    @property
    def is_range(self) -> bool:
        return self.low is not None

    @property
    def is_float(self) -> bool:
        return self.is_range or any(isinstance(v, float) for v in self.values)

    def check_values(self) -> tuple:
        """The values worth checking against the scenario: every listed one, a range's ends."""
        return (self.low, self.high) if self.is_range else self.values


@dataclass(frozen=True)
class Link:
    """`key` takes `scale * axis + offset` (or the axis's own value, scale 1 and offset 0)."""

    key: str
    axis: str
    scale: float = 1.0
    offset: float = 0.0
    written: object = None

    def value(self, x):
        if self.scale == 1.0 and self.offset == 0.0:
            return x
        return _tidy(self.scale * x + self.offset)


@dataclass(frozen=True)
class Sample:
    method: str
    count: int
    seed: int


@dataclass(frozen=True)
class SweepSpec:
    scenario: str                   # as written
    scenario_path: pathlib.Path
    scenario_bytes: bytes = field(repr=False)
    duration_s: float
    seeds: tuple[int, ...]
    axes: tuple[Axis, ...]
    links: tuple[Link, ...] = ()
    sample: Sample | None = None
    criteria: dict = field(default_factory=lambda: dict(DEFAULT_CRITERIA))
    least: str | None = None        # [report] least
    path: pathlib.Path | None = None
    scenario_name: str = ""         # the scenario's `name` (its file's stem if it has none)

    @property
    def scenario_sha256(self) -> str:
        return hashlib.sha256(self.scenario_bytes).hexdigest()

    @property
    def scenario_text(self) -> str:
        return self.scenario_bytes.decode("utf-8")

    def axis(self, key: str) -> Axis:
        return next(a for a in self.axes if a.key == key)

    def as_toml(self, scenario_file: str) -> str:
        """The spec as run, with `scenario` pointing at `scenario_file` (the copy beside it)."""
        lines = [f"# airship-emu sweep: the spec as run; scenario {self.scenario!r} copied to "
                 f"{scenario_file} (sha256 {self.scenario_sha256})",
                 f"scenario = {toml_literal(scenario_file)}",
                 f"duration_s = {toml_literal(self.duration_s)}",
                 f"seeds = {toml_literal(list(self.seeds))}", "", "[axes]"]
        lines += [f"{toml_literal(a.key)} = {toml_literal(a.written)}" for a in self.axes]
        if self.links:
            lines += ["", "[links]"]
            lines += [f"{toml_literal(k.key)} = {toml_literal(k.written)}" for k in self.links]
        if self.sample is not None:
            s = self.sample
            lines += ["", "[sample]", f"method = {toml_literal(s.method)}", f"count = {s.count}",
                      f"seed = {s.seed}"]
        lines += ["", "[criteria]"] + [f"{k} = {toml_literal(v)}" for k, v in self.criteria.items()]
        if self.least is not None:
            lines += ["", "[report]", f"least = {toml_literal(self.least)}"]
        return "\n".join(lines) + "\n"


# -- files -----------------------------------------------------------------------------------------
def builtin_specs() -> list[str]:
    """The built-in specs (firmware_emu/sweep/specs/*.toml, package data)."""
    d = resources.files("firmware_emu.sweep") / "specs"
    return sorted(p.name[:-5] for p in d.iterdir() if p.name.endswith(".toml"))


def builtin_spec_path(name: str) -> pathlib.Path:
    f = resources.files("firmware_emu.sweep") / "specs" / f"{name}.toml"
    if not f.is_file():
        raise SpecError(f"--builtin: no built-in spec {name!r} (built-in: {', '.join(builtin_specs())})")
    return pathlib.Path(str(f))


def load_spec(path: str | pathlib.Path) -> SweepSpec:
    """Read and check a spec file (not yet against the scenario: check_against_scenario)."""
    path = pathlib.Path(path)
    try:
        raw = path.read_bytes()
    except OSError as e:
        raise SpecError(f"spec {path}: cannot be read: {e.strerror or e}") from None
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as e:
        raise SpecError(f"spec {path}: not valid TOML: not UTF-8 text (byte {e.start})") from None
    except tomllib.TOMLDecodeError as e:
        raise SpecError(f"spec {path}: not valid TOML: {e}") from None
    return parse_spec(data, base_dir=path.parent, path=path)


def _scenario_file(name: str, base_dir: pathlib.Path | None) -> pathlib.Path:
    from ..bench.kernel.scenario import named_scenarios, scenario_file
    if name in named_scenarios():
        return scenario_file(name)
    p = pathlib.Path(name)
    if not p.is_absolute() and base_dir is not None:
        p = base_dir / p
    if p.is_file():
        return p
    raise SpecError(f"scenario: no file {str(p)!r} and no built-in scenario {name!r} "
                    f"(built-in: {', '.join(named_scenarios())})")


def _number(label: str, v, *, positive=False, integer=False) -> float:
    if integer:
        if isinstance(v, bool) or not isinstance(v, int):
            raise SpecError(f"{label}: expected an integer, got {toml_literal(v) if _ok(v) else v!r}")
    elif not _is_number(v):
        raise SpecError(f"{label}: expected a number, got {toml_literal(v) if _ok(v) else v!r}")
    if not math.isfinite(v):
        raise SpecError(f"{label}: must be finite, got {v}")
    if positive and not v > 0:
        raise SpecError(f"{label}: must be > 0, got {v}")
    return v


def _ok(v) -> bool:
    try:
        toml_literal(v)
        return True
    except TypeError:
        return False


def _table(label: str, v, known: tuple[str, ...]) -> dict:
    if not isinstance(v, dict):
        raise SpecError(f"{label}: expected a table, got {toml_literal(v) if _ok(v) else v!r}")
    for k in v:
        if k not in known:
            raise SpecError(f"{label}.{_quote(k)}: unknown key (known: {', '.join(known)})")
    return v


def _any_table(label: str, v) -> dict:
    if not isinstance(v, dict):
        raise SpecError(f"{label}: expected a table ([{label}]), got {toml_literal(v) if _ok(v) else v!r}")
    return v


def _check_key(label: str, key: str) -> None:
    from ..bench.kernel.scenario import ARRAY_SECTIONS, SECTIONS
    if key in RESERVED_KEYS:
        raise SpecError(f"{label}: {key} is set by the spec itself (duration_s, seeds), not an axis")
    parts = key.split(".")
    if len(parts) < 2 or not all(parts):
        raise SpecError(f"{label}: expected a SECTION.KEY of the scenario (as --set takes), got {key!r}")
    if parts[0] in ARRAY_SECTIONS:
        raise SpecError(f"{label}: [[{parts[0]}]] is an array of tables; --set cannot reach into it")
    if parts[0] not in SECTIONS:
        raise SpecError(f"{label}: unknown section {parts[0]!r} (known: {', '.join(SECTIONS)})")


def _axis(key: str, v, sampled: bool) -> Axis:
    label = f"axes.{_quote(key)}"
    _check_key(label, key)
    if isinstance(v, list):
        if not v:
            raise SpecError(f"{label}: empty (give at least one value)")
        kinds = {_kind(x) for x in v}
        if any(isinstance(x, (list, dict)) for x in v) or len(kinds) > 1:
            raise SpecError(f"{label}: expected a list of numbers, strings or booleans of one kind, "
                            f"got {toml_literal(v) if _ok(v) else v!r}")
        for i, x in enumerate(v):
            if _is_number(x):
                _number(f"{label}[{i}]", x)
        if len(set(v)) != len(v) or (kinds == {"number"} and len({float(x) for x in v}) != len(v)):
            raise SpecError(f"{label}: a value is listed twice: {toml_literal(v)}")
        return Axis(key, kinds.pop(), tuple(v), written=list(v))
    if isinstance(v, dict):
        _table(label, v, ("from", "to", "steps"))
        for k in ("from", "to"):
            if k not in v:
                raise SpecError(f"{label}.{k}: missing (a range is {{ from = A, to = B, steps = N }})")
        lo, hi = _number(f"{label}.from", v["from"]), _number(f"{label}.to", v["to"])
        if not hi > lo:
            raise SpecError(f"{label}.to: must be greater than from ({lo}), got {hi}")
        if sampled:
            if "steps" in v:
                raise SpecError(f"{label}.steps: not used with [sample] (a range is sampled "
                                "continuously between from and to)")
            return Axis(key, "number", (), float(lo), float(hi), written=dict(v))
        if "steps" not in v:
            raise SpecError(f"{label}.steps: missing (the full grid needs it; or give [sample])")
        steps = _number(f"{label}.steps", v["steps"], integer=True)
        if steps < 2:
            raise SpecError(f"{label}.steps: must be >= 2 (a single value is a list of one), got {steps}")
        values = tuple(_tidy(lo + (hi - lo) * i / (steps - 1)) for i in range(steps))
        return Axis(key, "number", values, float(lo), float(hi), written=dict(v))
    raise SpecError(f"{label}: expected a list of values or {{ from, to, steps }}, "
                    f"got {toml_literal(v) if _ok(v) else v!r}")


def _link(key: str, v, axes: dict[str, Axis]) -> Link:
    label = f"links.{_quote(key)}"
    _check_key(label, key)
    if key in axes:
        raise SpecError(f"{label}: is an axis already; a key is either an axis or linked to one")
    if isinstance(v, str):
        v = {"axis": v}
        written = v["axis"]
    else:
        written = v
        _table(label, v, ("axis", "scale", "offset"))
        if "axis" not in v:
            raise SpecError(f"{label}.axis: missing (the axis this key follows)")
    name = v["axis"]
    if not isinstance(name, str) or name not in axes:
        raise SpecError(f"{label}: links to {name!r}, which is not an axis (axes: {', '.join(axes)})")
    scale = _number(f"{label}.scale", v.get("scale", 1.0))
    offset = _number(f"{label}.offset", v.get("offset", 0.0))
    if (scale != 1.0 or offset != 0.0) and axes[name].kind != "number":
        raise SpecError(f"{label}: scale and offset need a numeric axis; {name!r} is not")
    return Link(key, name, float(scale), float(offset), written=written)


def parse_spec(data: dict, *, base_dir: pathlib.Path | None = None,
               path: pathlib.Path | None = None) -> SweepSpec:
    """Check a parsed spec (a dict as tomllib gives it)."""
    from ..bench.kernel.scenario import load_scenario
    for k in data:
        if k not in TOP_LEVEL:
            raise SpecError(f"{_quote(k)}: unknown key (known: {', '.join(TOP_LEVEL)})")
    if "scenario" not in data:
        raise SpecError("scenario: missing (a built-in scenario's name or a file)")
    if not isinstance(data["scenario"], str):
        raise SpecError(f"scenario: expected a string, got {data['scenario']!r}")
    scenario_path = _scenario_file(data["scenario"], base_dir)
    base = load_scenario(str(scenario_path))          # the scenario's own errors, as run gives them
    duration = check_duration("duration_s", data.get("duration_s", base.duration_s))   # (a day at most)
    seeds = data.get("seeds", [base.seed])
    if not isinstance(seeds, list) or not seeds:
        raise SpecError(f"seeds: expected a non-empty list of integers, got {seeds!r}")
    for i, s in enumerate(seeds):
        _number(f"seeds[{i}]", s, integer=True)
        if not 0 <= s < 2 ** 63:
            raise SpecError(f"seeds[{i}]: expected an integer in 0..2**63-1, got {s}")
    if len(set(seeds)) != len(seeds):
        raise SpecError(f"seeds: a seed is listed twice: {toml_literal(seeds)}")
    sample = None
    if "sample" in data:
        t = _table("sample", data["sample"], ("method", "count", "seed"))
        method = t.get("method", "latin-hypercube")
        if method not in SAMPLE_METHODS:
            raise SpecError(f"sample.method: expected one of {', '.join(SAMPLE_METHODS)}, got {method!r}")
        if "count" not in t:
            raise SpecError("sample.count: missing (how many points to draw)")
        count = _number("sample.count", t["count"], integer=True)
        if count < 1:
            raise SpecError(f"sample.count: must be >= 1, got {count}")
        seed = _number("sample.seed", t.get("seed", 0), integer=True)
        if seed < 0:
            raise SpecError(f"sample.seed: must be >= 0, got {seed}")
        sample = Sample(method, count, seed)
    if "axes" not in data:
        raise SpecError("axes: missing (at least one SECTION.KEY to sweep)")
    axes_table = _any_table("axes", data["axes"])
    if not axes_table:
        raise SpecError("axes: empty (at least one SECTION.KEY to sweep)")
    axes = {k: _axis(k, v, sample is not None) for k, v in axes_table.items()}
    links_table = _any_table("links", data.get("links", {}))
    links = tuple(_link(k, v, axes) for k, v in links_table.items())
    criteria = dict(DEFAULT_CRITERIA)
    if "criteria" in data:
        t = _table("criteria", data["criteria"], NUMERIC_METRICS)
        criteria = {k: float(_number(f"criteria.{k}", v)) for k, v in t.items()}
    least = None
    if "report" in data:
        t = _table("report", data["report"], ("least",))
        least = t.get("least")
        if least is not None and least not in axes:
            raise SpecError(f"report.least: {least!r} is not an axis (axes: {', '.join(axes)})")
        if least is not None and axes[least].kind != "number":
            raise SpecError(f"report.least: {least!r} is not a numeric axis")
    return SweepSpec(scenario=data["scenario"], scenario_path=scenario_path,
                     scenario_bytes=scenario_path.read_bytes(), duration_s=duration,
                     seeds=tuple(seeds), axes=tuple(axes.values()), links=links, sample=sample,
                     criteria=criteria, least=least, path=path, scenario_name=base.name)


# -- against the scenario --------------------------------------------------------------------------
def check_against_scenario(spec: SweepSpec, first_point: dict | None = None) -> int:
    """Build (not fly) the bench for every axis value alone (with its links) and for the first
    point, so that a key the scenario does not accept, or a value its loaders refuse, is one
    line before any flight. Returns how many benches were built."""
    from .flight import build_bench
    built = 0

    def attempt(label: str, values: dict) -> None:
        nonlocal built
        try:
            build_bench(spec.scenario_text, spec.scenario_name, values, spec.duration_s,
                        spec.seeds[0]).close()
        except (ScenarioError, ValueError, TypeError) as e:
            raise SpecError(f"{label}: {e}") from None
        built += 1

    for axis in spec.axes:
        for v in axis.check_values():
            values = {axis.key: v}
            values.update({k.key: k.value(v) for k in spec.links if k.axis == axis.key})
            attempt(f"axes.{_quote(axis.key)} = {toml_literal(v)}", values)
    if first_point is not None and len(spec.axes) > 1:
        attempt("the first point " + ", ".join(f"{k} = {toml_literal(v)}" for k, v in first_point.items()),
                first_point)
    return built
