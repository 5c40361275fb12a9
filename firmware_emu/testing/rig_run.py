"""Fly a scenario and hand back what it produced, as data (the `airship_rig` fixture's run).

    run = fly("checkout", out_dir="out/t", duration_s=3, taps=("gps", "radio-up"), trace=True)
    run.summary                     # summary.json as a dict
    run.taps["gps"].data            # the stream's bytes; .packets: the decoded frames
    run.log_records                 # the ground station's flight log (protocol.log.LogRecord)
    run.trace                       # the MCU event trace (trace_query.Trace), if trace=True
    run.vcd, run.timeline           # the files, if asked for

The run is `airship-emu run` in this process (bench/outputs/run.py run_scenario): the same scenario,
seed and overrides give the same bytes, so a fixture may cache it (plugin.py does, per session).
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from protocol import camera, link, ubx

__all__ = ["fly", "RigRun", "TapCapture", "STREAM_PARSERS"]

# how each tap's stream is decoded
STREAM_PARSERS = {
    "radio-down": lambda: link.LinkParser("down"), "radio-down@gondola": lambda: link.LinkParser("down"),
    "radio-up": lambda: link.LinkParser("up"), "radio-up@ground": lambda: link.LinkParser("up"),
    "gps": ubx.UbxParser, "gps-tx": ubx.UbxParser, "camera": camera.CameraParser,
}


@dataclass
class TapCapture:
    stream: str
    path: Path
    _data: bytes | None = None
    _packets: list | None = None
    _stats: dict | None = None

    @property
    def data(self) -> bytes:
        if self._data is None:
            self._data = self.path.read_bytes()
        return self._data

    @property
    def packets(self) -> list:
        """The frames of the stream, decoded with protocol/'s parser for it."""
        if self._packets is None:
            parser = STREAM_PARSERS[self.stream]()
            self._packets = parser.feed(self.data) + parser.finish()
            self._stats = parser.stats
        return self._packets

    @property
    def parser_stats(self) -> dict:
        """The parser's counters (frames, checksum_errors, bytes_skipped, ...)."""
        self.packets
        return self._stats


@dataclass
class RigRun:
    scenario: str
    out_dir: Path
    summary: dict
    taps: dict = field(default_factory=dict)
    trace_path: Path | None = None
    vcd: Path | None = None
    timeline: Path | None = None
    entry_latency_cycles: int = 4
    _trace: object = None
    _log: list | None = None

    @property
    def trace(self):
        """The MCU's event trace (firmware_emu.testing.Trace); the run must have been flown
        with trace=True."""
        if self.trace_path is None:
            raise AttributeError("this run has no trace: fly it with trace=True")
        if self._trace is None:
            from .trace_query import Trace
            self._trace = Trace.load(self.trace_path, self.entry_latency_cycles)
        return self._trace

    @property
    def log_records(self) -> list:
        """The flight log's records (the ground station's core writes one; a scripted peer
        does not: then [])."""
        if self._log is None:
            from protocol.log import read_log
            path = self.out_dir / "flight.log"
            self._log = read_log(str(path))[0] if path.exists() else []
        return self._log

    @property
    def fcy_hz(self) -> int:
        return self.summary["cpu"]["fcy_hz"]


def fly(scenario, *, out_dir, duration_s=None, seed=None, overrides=(), taps=(), trace=False,
        vcd=False, timeline=False, peer="auto", plots=False) -> RigRun:
    """Fly `scenario` (a built-in name or a TOML file) into `out_dir`. `taps`: stream names
    (files `<stream>.bin` in out_dir); `trace`: keep the MCU's event trace (`trace.mcutrace`);
    `vcd` / `timeline`: also write `trace.vcd` (+ `trace.gtkw`) / `timeline.json`."""
    from firmware_emu.bench.outputs.run import run_scenario
    from firmware_emu.bench.kernel.taps import STREAMS
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for s in taps:
        if s not in STREAMS:
            raise ValueError(f"taps: unknown stream {s!r} (streams: {', '.join(STREAMS)})")
    tap_paths = {s: str(out / f"{s}.bin") for s in taps}
    want_trace = trace or vcd or timeline
    trace_path = out / "trace.mcutrace" if want_trace else None
    summary = run_scenario(os.fspath(scenario), duration_s=duration_s, seed=seed, overrides=tuple(overrides),
                           out_dir=str(out), taps=tap_paths, peer=peer, quiet=True, plots=plots,
                           vcd=str(out / "trace.vcd") if vcd else None,
                           timeline=str(out / "timeline.json") if timeline else None,
                           trace=str(trace_path) if trace_path else None)
    return RigRun(scenario=str(scenario), out_dir=out, summary=summary,
                  taps={s: TapCapture(s, Path(p)) for s, p in tap_paths.items()},
                  trace_path=trace_path, vcd=out / "trace.vcd" if vcd else None,
                  timeline=out / "timeline.json" if timeline else None)
