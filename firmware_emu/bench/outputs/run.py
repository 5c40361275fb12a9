"""`airship-emu run`: one scenario in one process, fast or locked to the wall clock, into
`--out DIR` and the taps asked for.

The ground end is the peer `--peer` names (registry.py; `auto`: the ground station's core when
the scenario has a `[groundstation]` section, else the scripted peer). `--out DIR` gets:

    summary.json        what the run did (summary.py, bench.summary)
    truth.csv           the plant's truth and the references in force at 10 Hz (truth_record.py),
                        streamed there as the run goes
    flight.log          the ground station's flight log (protocol.log records: every packet
                        received and sent, a CONTROL record per controller sample, notes)
    imu.csv gps.csv camera.csv control.csv     that log's CSV export (groundstation's)
    plots/*.png         that log's graphs (groundstation's plot_log, thesis 4.3) and
                        truth_vs_reference.png (truth_plot.py)

Each file is written as `.NAME.partial` beside its place and renamed into place when complete
(groundstation/flightlog/partial_file.py; the taps and --vcd too), so a crash never leaves a half
file under its real name.

The last three only with the ground station's core (a scripted peer keeps no flight log);
`plots=False` (--no-plots) skips the PNG files, the slowest part of the output. Once every input
is checked (the scenario and its overrides, every option, the paths it will write:
output_paths.py) and the bench is built (which checks every section: build.py), and only then,
a run removes these names from `--out` (clear_outputs), so what is left there is its own; a run
refused before that leaves an earlier run's files exactly as they were.
"""
from __future__ import annotations

import contextlib
import json
import os
import signal
import sys

from groundstation.flightlog.partial_file import finish_partial, partial_path
from plant.config import ScenarioError
from plant.divergence import PlantDiverged

from firmware_emu.bench.kernel.build import build_bench, discard_bench
from firmware_emu.bench.ends.hil_gps import gps_source_kind
from firmware_emu.bench.outputs.output_paths import check_output_paths, make_directory, remove_directories
from firmware_emu.bench.kernel.pacer import Pacer, WallClock
from firmware_emu.bench.ends.peers.registry import make_peer, resolve_peer_name
from firmware_emu.bench.ends.plant_driver import PlantLinkError
from firmware_emu.bench.outputs.truth_record import TruthRecord
from firmware_emu.bench.kernel.scenario import load_scenario
from firmware_emu.bench.outputs.stop_signals import stop_on_signals

__all__ = ["run_scenario", "write_summary", "format_summary", "configuration_errors", "write_outputs",
           "as_diverged",
           "clear_outputs", "FLIGHT_LOG", "OUTPUT_FILES",
           "partial_path", "finish_partial"]    # (the one partial-file writer, for other outputs)

FLIGHT_LOG = "flight.log"
# what a run may write into --out (groundstation's csv_export names its four CSV files); plots/
# is the run's too: every PNG in it goes (plot_log's names are not known without matplotlib)
OUTPUT_FILES = ("summary.json", "truth.csv", FLIGHT_LOG, "imu.csv", "gps.csv", "camera.csv",
                "control.csv")
PLOTS_DIR = "plots"


def clear_outputs(out_dir: str) -> None:
    """Remove a previous run's outputs from `out_dir`, so that what is there afterwards is this
    run's only (a --no-plots or scripted-peer run writes fewer files than a full one). Nothing
    else is touched: the taps, and any file of the user's, stay."""
    for name in OUTPUT_FILES:
        for path in (os.path.join(out_dir, name), partial_path(os.path.join(out_dir, name))):
            with contextlib.suppress(FileNotFoundError):     # (and what a crash left half-written)
                os.remove(path)
    plots = os.path.join(out_dir, PLOTS_DIR)
    if os.path.isdir(plots):
        for name in os.listdir(plots):
            if name.endswith((".png", ".png.partial")):
                os.remove(os.path.join(plots, name))
        with contextlib.suppress(OSError):      # (not empty: something of the user's is in it)
            os.rmdir(plots)


@contextlib.contextmanager
def configuration_errors():
    """While a run is being built, a ValueError is a bad scenario or argument: report it as a
    ScenarioError (one line, exit 2). Errors once the run is going are bugs and keep their
    traceback."""
    try:
        yield
    except ScenarioError:
        raise
    except ValueError as e:
        raise ScenarioError(str(e)) from None


def as_diverged(e: FloatingPointError, bench) -> PlantDiverged:
    """A plant that stopped being one mid-run as plant.divergence.PlantDiverged: the lockstep's
    own (a state past the speed of sound), or the in-process plant's non-finite state
    (FloatingPointError) dated at the bench's instant. The run then writes the outputs of what
    ran and raises it: one line, exit 3, as `python -m plant simulate` says it."""
    if isinstance(e, PlantDiverged):
        return e
    return PlantDiverged(bench.now_s, bench.params.plant_step_s, "bench.plant_step_s")


def write_summary(summary: dict, out_dir: str) -> str:
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, "summary.json")
    text = json.dumps(summary, indent=2, allow_nan=False, default=_json_default)   # (whole, then
    with open(partial_path(path), "w") as f:                                       # written)
        f.write(text + "\n")
    return finish_partial(path)


def _json_default(v):
    if isinstance(v, tuple):
        return list(v)
    raise TypeError(f"summary.json: cannot write {type(v).__name__}")


def run_scenario(scenario_name: str, *, duration_s=None, seed=None, overrides=(), out_dir="out",
                 realtime=False, speed=1.0, taps=None, vcd=None, plant="inprocess", peer="auto",
                 gps=None, make_board=None, quiet=False, plots=True, timeline=None, trace=None) -> dict:
    """Build, run and summarise; returns the summary (also written to out_dir/summary.json).
    Nothing in `out_dir` is touched until every input is checked and the bench is built: a
    refused run (ScenarioError) leaves an earlier run's outputs as they were. A plant link that
    fails mid-run (`--plant pty`, the plant process died) or a plant that diverges ends the
    run: the outputs of what ran are written, with the summary's "error", then the
    PlantLinkError or PlantDiverged is raised."""
    # everything is checked before --out is touched: the scenario, the overrides, every option
    # and (by building the bench) every section; a refused run leaves the old outputs as they were
    scenario = load_scenario(scenario_name, overrides, duration_s=duration_s, seed=seed)
    check_output_paths(out_dir, taps, vcd, outputs=OUTPUT_FILES, outputs_under={PLOTS_DIR: (".png",)},
                       files={"--timeline": timeline, "trace": trace})
    with configuration_errors():
        gps_kind = gps_source_kind(gps) if gps is not None else None     # (a missing file: refused)
    if gps_kind == "port" and not realtime:
        raise ScenarioError(f"--gps {gps}: a live receiver needs --realtime (virtual time would "
                            "run ahead of it); give a UBX file to replay in fast mode")
    made = []       # the directories of --out this run made (removed again if it is refused)
    try:
        with configuration_errors():
            pacer = Pacer(speed=speed) if realtime else None
            peer_name = resolve_peer_name(peer, scenario)
            if out_dir:                 # (a tap may be written into it)
                made = make_directory(out_dir)
            bench = build_bench(scenario, plant=plant, peer=make_peer(peer_name, scenario),
                                taps=taps, vcd=vcd, gps=gps, make_board=make_board,
                                timeline=timeline, trace=trace)
    except BaseException:
        remove_directories(made)
        raise
    log = truth = None
    if out_dir:
        try:
            clear_outputs(out_dir)      # a new run's files only (and its log, not appended to)
            if peer_name == "groundstation":
                from protocol.log import LogWriter
                log = LogWriter(partial_path(os.path.join(out_dir, FLIGHT_LOG)))
                # from the first instant, as if given to the core when it was made (the same bytes)
                bench.peer.core.start_logging(log)
            # streamed to truth.csv as the run goes (memory flat in the flight's length); last
            truth = TruthRecord(bench.errors.references, path=os.path.join(out_dir, "truth.csv"))
        except BaseException:
            discard_bench(bench)
            if log is not None:
                log.close()
                os.remove(partial_path(os.path.join(out_dir, FLIGHT_LOG)))
            remove_directories(made)
            raise
        bench.lockstep.recorders.append(truth.record)
    # Ctrl-C or SIGTERM from here on stops the run at the next slice and still writes the
    # outputs of what ran (a second one while they are written is ignored: they would be left
    # half-written); before here Ctrl-C is a KeyboardInterrupt and SIGTERM cli.py's Terminated,
    # one line and exit 130 or 143 from the command line
    with stop_on_signals([], (signal.SIGINT, signal.SIGTERM)) as stopping:
        if not quiet:       # on stderr, so stdout stays the summary; a script can wait for it
            mode = f"real time, speed {speed:g}" if realtime else "fast"
            print(f"running {scenario.duration_s:g} s of virtual time ({mode}); Ctrl-C stops the run",
                  file=sys.stderr, flush=True)
        clock = WallClock()
        failure = None
        try:
            t0 = clock.now_s()
            try:
                bench.run(scenario.duration_s, pacer=pacer, stop=lambda: bool(stopping))
            except PlantLinkError as e:     # the plant went away: what ran is still worth writing
                failure = e
            except FloatingPointError as e:     # the plant diverged: likewise
                failure = as_diverged(e, bench)
            wall_s = clock.now_s() - t0
            summary = bench.summary(wall_s, "realtime" if realtime else "fast", pacer)
            summary["interrupted"] = bool(stopping)
            if failure is not None:
                summary["error"] = str(failure)
        finally:
            bench.close()
            if truth is not None:
                truth.close()
            if log is not None:
                if bench.peer is not None and bench.peer.core is not None:
                    bench.peer.core.stop_logging()
                log.close()
                finish_partial(os.path.join(out_dir, FLIGHT_LOG))
        if out_dir:
            summary["outputs"] = write_outputs(out_dir, truth, with_log=log is not None, plots=plots,
                                               title=scenario.name)
            write_summary(summary, out_dir)
    if not quiet:
        print(format_summary(summary))
        if out_dir:
            print(f"  written to {out_dir}/: {', '.join(summary['outputs']['files'])}"
                  + (f" and {len(summary['outputs']['plots'])} plots in plots/"
                     if summary["outputs"]["plots"] else ""))
    if failure is not None:
        raise failure           # after the outputs: the command line's one `error:` line, exit 1 or 3
    return summary


def write_outputs(out_dir: str, truth: TruthRecord, *, with_log: bool, plots: bool,
                  title: str = "") -> dict:
    """truth.csv (streamed there by `truth` as the run went, or written now from a record that
    kept its rows), and from the flight log the CSV export and the plots; returns what was
    written (names relative to out_dir) and any damage the export reported."""
    files = ["summary.json", "truth.csv"]
    truth_path = os.path.join(out_dir, "truth.csv")
    if truth.rows is not None:
        truth.write_csv(truth_path)
    truth.close()
    plot_files: list[str] = []
    damage: list[str] = []
    plots_dir = os.path.join(out_dir, PLOTS_DIR)
    if with_log:
        from groundstation.flightlog.csv_export import export_csv
        from groundstation.flightlog.replay import LogReplay
        log_path = os.path.join(out_dir, FLIGHT_LOG)
        data = LogReplay(log_path)      # streamed: one pass for the export, one for the plots
        report = export_csv(log_path, out_dir, data=data)
        damage = list(report.damage)
        files += [FLIGHT_LOG] + [os.path.basename(p) for p in report.files]
        if plots:
            from groundstation.flightlog.plots import plot_log
            plot_files += [os.path.basename(p) for p in plot_log(log_path, plots_dir, data=data)]
    if plots and with_log:
        from firmware_emu.bench.outputs.truth_plot import plot_truth_csv
        plot_files.append(os.path.basename(
            plot_truth_csv(truth_path, os.path.join(plots_dir, "truth_vs_reference.png"), title)))
    return {"files": files, "plots": plot_files, "log_damage": damage}


def _stat(d, unit=""):
    if d is None:
        return "n/a"
    settle = d.get("time_to_settle_s")
    text = (f"mean {d['mean']:.3g}, rms {d['rms']:.3g}, max |.| {d['max_abs']:.3g}, "
            f"final {d['final']:.3g}{unit}")
    if "band" in d:
        since = "the start" if d["epoch_s"] == 0 else f"{d['epoch_s']:.1f} s"
        text += (f"; settled within +-{d['band']:g}{unit} {settle:.1f} s after {since}"
                 if settle is not None else f"; not settled within +-{d['band']:g}{unit}")
    after = d.get("after_settling")
    if after:
        text += f"; after {d['settle_after_s']:g} s: rms {after['rms']:.3g}, max |.| {after['max_abs']:.3g}"
    return text


def format_summary(s: dict) -> str:
    """A few lines for the terminal (summary.json has everything)."""
    lines = [f"{s['scenario']['name']}: {s['simulated_s']:.2f} s simulated in {s['wall_s']:.2f} s wall "
             f"({s['real_time_factor']:.1f}x real time, {s['mode']}, plant {s['plant']['driver']}, "
             f"peer {(s.get('peer') or {}).get('kind', 'external')})"
             if s.get("wall_s") else f"{s['scenario']['name']}: {s['simulated_s']:.2f} s simulated"]
    e = s["errors"]
    refs = e["references"]
    for key, label, unit in (("heading_deg", "heading error", " deg"),
                             ("heading_vs_wind_deg", "heading - wind from", " deg"),
                             ("position_m", "position error", " m")):
        d = e.get(key)
        if d is not None:
            d = dict(d, settle_after_s=e.get("settle_after_s"))
        if d is not None or key != "heading_vs_wind_deg":
            lines.append(f"  {label + ':':21s}{_stat(d, unit)}")
    if refs.get("heading_deg") is not None or refs.get("position_ned_m") is not None:
        h = refs.get("heading_deg")
        p = refs.get("position_ned_m")
        lines.append(f"  references at the end: heading {'none' if h is None else f'{h:.1f} deg'}, "
                     f"point {'none' if p is None else f'({p[0]:.2f}, {p[1]:.2f}) m NED'}")
    links = s["links"]
    down = links["radio-down"].get("peer")
    if down:
        lines.append(f"  radio-down packets at the ground: {down['good']} good, {down['bad']} bad "
                     f"{down['messages']}")
    fw = links["radio-up"].get("firmware")
    if fw:
        lines.append(f"  radio-up packets as the firmware counted: {fw['good']} good, {fw['bad']} bad")
    cam = links["camera"].get("peer")
    if cam:
        lines.append(f"  camera packets: {cam['good']} good, {cam['bad']} bad")
    trust = s.get("trust") or {}
    if trust:
        lines.append("  corrupt packets accepted: " + ", ".join(
            f"{name} {a['accepted_corrupt']} of {a['accepted']}" for name, a in trust.items()))
    for entry in (s.get("peer") or {}).get("operator", []):
        if "refused" in entry:
            lines.append(f"  operator at {entry['t_s']:.2f} s: {entry['command']!r} refused: {entry['refused']}")
    lines.append(f"  CPU load {s['cpu']['load']:.1%}, max nesting {s['cpu']['max_nesting']}, "
                 f"UART OERR {s['overruns']['uart1_oerr']}/{s['overruns']['uart2_oerr']}, "
                 f"missed interrupts {s['overruns']['missed_interrupts']}")
    return "\n".join(lines)
