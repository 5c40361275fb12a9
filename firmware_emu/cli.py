"""`airship-emu`: the gondola on the emulated dsPIC, the plant and the links (docs/gondola.md).

    airship-emu run --scenario NAME|FILE [--duration S] [--seed N] [--out DIR] [--realtime]
                    [--speed X] [--tap STREAM=FILE ...] [--vcd FILE] [--timeline FILE] [--plant inprocess|pty]
                    [--gps PORT|FILE] [--peer NAME] [--set section.key=value ...]
    airship-emu serve --scenario NAME|FILE [--speed X] [--duration S] [--out DIR] [--tap ...]
                    [--vcd FILE] [--plant inprocess|pty] [--gps PORT|FILE] [--set ...]
                    [--links DIR] [--disconnect PORT:AT_S[:UNTIL_S] ...]
    airship-emu scenarios
    airship-emu sweep SPEC.toml|--builtin NAME [--out DIR] [--workers N | --scheduler ADDRESS]
                    [--resume] [--quiet]                       (docs/sweeps.md)
    airship-emu faults [--scenario BASE] [--only TARGET,...] [--out DIR] [--jobs N]
                    [--matrix FILE.toml] [--duration S] [--seed N] [--set ...]   (docs/faults.md)

A bad scenario or argument prints one line on stderr, `error: <field>: <problem>` (or
`airship-emu run: <argparse's problem>` for a malformed command line), and exits 2, before
anything in --out is touched: a refused run leaves an earlier run's outputs as they were.
Ctrl-C or SIGTERM during a run stops it at the next slice and still writes its outputs (exit 0);
before the run has begun (while it is being built) it prints one line and exits 130 (Ctrl-C)
or 143 (SIGTERM), the shell's codes for those signals. A plant that will not start or dies
mid-run (--plant pty) prints `error: plant ...` and exits 1, a plant that diverges (its state
no longer finite) `error: plant diverged ...` and exits 3, each after the outputs of what ran.

Bounds (each in its error): --duration and a scenario's duration_s at most 86400 s (one day,
plant/config/bounds.py), --speed 0.001..1000 (bench/kernel/pacer.py).
"""
from __future__ import annotations

import argparse
import contextlib
import signal
import sys

# nothing heavy at import: a Ctrl-C while numpy and the bench load must reach main's handler

__all__ = ["main"]

EXIT_USAGE = 2
EXIT_DIVERGED = 3               # as `python -m plant simulate`
EXIT_SIGTERM = 128 + signal.SIGTERM


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line and exit 2 (the subcommands' parsers too)."""

    def error(self, message: str):
        self.exit(EXIT_USAGE, f"{self.prog}: {message} (see --help)\n")


class Terminated(BaseException):
    """SIGTERM before a run's own handler is in place (stop_signals.py takes over once it runs).
    Not a KeyboardInterrupt: CPython would then end the process by SIGINT (see main)."""


@contextlib.contextmanager
def _sigterm(handler):
    """SIGTERM handled by `handler` inside (nothing changes outside the main thread, where
    Python allows no handler)."""
    try:
        old = signal.signal(signal.SIGTERM, handler)
    except ValueError:
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


def _raise_terminated(signum, frame):
    raise Terminated


def _common(p: argparse.ArgumentParser) -> None:
    from .bench.kernel.taps import STREAMS
    p.add_argument("--scenario", required=True, help="a built-in scenario (airship-emu scenarios) or a TOML file")
    p.add_argument("--duration", type=float, help="virtual seconds, at most 86400 (run: default the "
                   "scenario's duration_s; serve: default until stopped)")
    p.add_argument("--seed", type=int, help="seed (default: the scenario's)")
    p.add_argument("--speed", type=float, default=1.0,
                   help="real-time modes: virtual seconds per wall second, 0.001..1000 (default 1)")
    p.add_argument("--tap", action="append", default=[], metavar="STREAM=FILE",
                   help=f"record a stream's raw bytes; streams: {', '.join(STREAMS)}")
    p.add_argument("--vcd", metavar="FILE", help="write the MCU's waveforms as VCD (GTKWave)")
    p.add_argument("--plant", choices=("inprocess", "pty"), default="inprocess",
                   help="the plant in this process (default) or `python -m plant serve` over a pty")
    p.add_argument("--gps", metavar="PORT|FILE", help="bind UART2 to a UBX file (replayed at 57600) "
                   "or a serial port / pyserial URL (real-time only) instead of the emulated receiver")
    p.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                   help="override a scenario value, e.g. --set tether.length_m=10")


def _parser() -> argparse.ArgumentParser:
    from .bench.ends.peers.registry import peer_names
    ap = _Parser(prog="airship-emu", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="fly a scenario in one process (fast, or --realtime)")
    _common(run)
    run.add_argument("--out", default="out", help="output directory: summary.json, truth.csv and, with the "
                     "ground station, flight.log, its CSV files and plots/ (default out)")
    run.add_argument("--realtime", action="store_true", help="lock virtual time to the wall clock")
    run.add_argument("--peer", default="auto", help=f"the in-process ground peer ({', '.join(peer_names())}; "
                     "auto: the ground station's core if the scenario has [groundstation], else scripted)")
    run.add_argument("--no-plots", action="store_true", help="skip the PNG plots in --out")
    run.add_argument("--timeline", metavar="FILE", help="write the interrupt timeline as Chrome trace-event "
                     "JSON (ui.perfetto.dev; the event trace is kept as FILE.mcutrace unless --vcd keeps it)")
    run.add_argument("--quiet", action="store_true", help="print nothing (summary.json only)")
    serve = sub.add_parser("serve", help="real time, radio and camera on pseudo-terminals")
    _common(serve)
    serve.add_argument("--out", help="write summary.json here when stopped")
    serve.add_argument("--links", metavar="DIR", help="keep DIR/radio and DIR/camera symlinks to the ptys "
                       "(stable paths for a ground station, also across --disconnect)")
    serve.add_argument("--disconnect", action="append", default=[], metavar="PORT:AT_S[:UNTIL_S]",
                       help="hang up the radio or camera pty at AT_S virtual seconds and open it again "
                       "at UNTIL_S (a cable pulled, as the ground station sees it; needs --links)")
    sub.add_parser("scenarios", help="list the built-in scenarios")
    from .sweep.command import add_sweep_parser
    add_sweep_parser(sub)
    from .campaign.command import add_faults_parser
    add_faults_parser(sub)
    return ap


def main(argv=None) -> int:
    try:
        # until a run's own handler is in place (stop_signals.py), SIGTERM is one line and exit
        # 143, not a silent kill
        with _sigterm(_raise_terminated):
            return _main(argv)
    except Terminated:
        print("airship-emu: terminated before the run began", file=sys.stderr)
        return EXIT_SIGTERM
    except KeyboardInterrupt:       # the run's own handler (stop_signals.py) was not in place yet
        print("airship-emu: interrupted before the run began", file=sys.stderr)
        # CPython 3.11 marks a KeyboardInterrupt that passed through an exec() of a string (scipy
        # runs one while it loads) as unhandled and, under `python -m`, exits by SIGINT (-2)
        # although we caught it; an exec that ends cleanly clears that mark (pythonrun.c
        # run_eval_code_obj), so the exit status is the 130 returned here
        exec("None")
        return 130


def _main(argv) -> int:
    args = _parser().parse_args(argv)
    if args.command == "scenarios":
        from .bench.kernel.scenario import load_scenario, named_scenarios
        for name in named_scenarios():
            s = load_scenario(name)
            print(f"{name:28s} {s.duration_s:7.0f} s  {s.description}")
        return 0
    from plant.config import ScenarioError
    from plant.divergence import PlantDiverged

    from .bench.ends.plant_driver import PlantLinkError
    try:
        if args.command == "sweep":
            from .sweep.command import sweep_command
            with _sigterm(signal.SIG_DFL):      # as before: its worker processes must not inherit
                return sweep_command(args)      # a handler that raises
        if args.command == "faults":
            from .campaign.command import faults_command
            with _sigterm(signal.SIG_DFL):      # likewise (--jobs N worker processes)
                return faults_command(args)
        return _fly(args)
    except ScenarioError as e:      # anything wrong with what was asked (not a crash mid-run)
        print(f"error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except OSError as e:
        if e.filename is None:      # not a file that was asked for: a failure while running
            print(f"error: {e.strerror or e}", file=sys.stderr)
            return 1
        print(f"error: {e.filename}: {e.strerror or e}", file=sys.stderr)
        return EXIT_USAGE
    except PlantLinkError as e:     # the plant would not start, or went away mid-run (the
        print(f"error: {e}", file=sys.stderr)      # outputs of what ran are written by then)
        return 1
    except PlantDiverged as e:      # likewise, after the outputs
        print(f"error: {e}; the outputs hold the flight before t = {e.t_s:.3f} s", file=sys.stderr)
        return EXIT_DIVERGED


def _fly(args) -> int:
    """run and serve: the options checked here, the rest by the run before anything is written."""
    from plant.config import ScenarioError
    from plant.config.bounds import check_duration

    from .bench.kernel.pacer import check_speed
    from .bench.kernel.taps import parse_tap_args
    try:
        taps = parse_tap_args(args.tap)
        check_speed(args.speed)
    except ValueError as e:
        raise ScenarioError(str(e)) from None
    if args.duration is not None:
        check_duration("--duration", args.duration)
    if args.command == "run":
        from .bench.outputs.run import run_scenario
        run_scenario(args.scenario, duration_s=args.duration, seed=args.seed, overrides=args.set,
                     out_dir=args.out, realtime=args.realtime, speed=args.speed, taps=taps,
                     vcd=args.vcd, plant=args.plant, peer=args.peer, gps=args.gps, quiet=args.quiet,
                     plots=not args.no_plots, timeline=args.timeline)
    else:
        from .bench.ends.port_disconnects import parse_disconnect
        from .bench.outputs.serve import serve_scenario
        disconnects = [parse_disconnect(a) for a in args.disconnect]
        serve_scenario(args.scenario, duration_s=args.duration, seed=args.seed, overrides=args.set,
                       out_dir=args.out, speed=args.speed, taps=taps, vcd=args.vcd,
                       plant=args.plant, gps=args.gps, links_dir=args.links, disconnects=disconnects)
    return 0


if __name__ == "__main__":
    sys.exit(main())
