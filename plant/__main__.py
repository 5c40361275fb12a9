"""python -m plant simulate --scenario NAME|FILE [--duration S] [--seed N] --csv OUT [--rate HZ]
                           [--step S] [--set section.key=value ...]
python -m plant scenarios            (list the named scenarios)
python -m plant serve --scenario FILE [--seed N] [--step S] [--set ...] [--pty]
                                     (the plant behind the lockstep plant link, plant/serve.py)"""
from __future__ import annotations

import argparse
import math
import sys

from plant.config import ScenarioError, named_scenarios
from plant.config.bounds import check_step
from plant.plant import DEFAULT_STEP_S


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line and exit 2 (the subcommands' parsers too)."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: {message} (see --help)\n")


def main(argv=None) -> int:
    ap = _Parser(prog="python -m plant", description="The tethered airship alone.")
    sub = ap.add_subparsers(dest="command", required=True)
    sim = sub.add_parser("simulate", help="fly a scenario and write the truth trajectory as CSV")
    sim.add_argument("--scenario", required=True, help="a named scenario or a TOML file")
    sim.add_argument("--duration", type=float, help="seconds (default: the scenario's duration_s)")
    sim.add_argument("--seed", type=int, help="seed for the random wind (default: the scenario's)")
    sim.add_argument("--csv", required=True, help="output CSV file")
    sim.add_argument("--rate", type=float, default=10.0, help="output rows per second (default 10)")
    sim.add_argument("--step", type=float, default=DEFAULT_STEP_S, help=f"RK4 step, s (default {DEFAULT_STEP_S})")
    sim.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                     help="override a scenario value, e.g. --set tether.length_m=10")
    sub.add_parser("scenarios", help="list the named scenarios")
    sv = sub.add_parser("serve", help="serve the plant over the lockstep plant link (stdio or a pty)")
    sv.add_argument("--scenario", required=True, help="a named scenario or a TOML file")
    sv.add_argument("--seed", type=int, help="seed for the random wind (default: the scenario's)")
    sv.add_argument("--step", type=float, default=DEFAULT_STEP_S, help=f"RK4 step, s (default {DEFAULT_STEP_S})")
    sv.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                    help="override a scenario value (the same overrides as the client's)")
    sv.add_argument("--pty", action="store_true",
                    help='serve on a new pseudo-terminal and print {"plant": PATH}; default stdin/stdout')
    args = ap.parse_args(argv)
    if args.command == "serve":
        from plant.serve import main_serve       # only serve needs the plant link (protocol/)
        return main_serve(args)
    if args.command == "scenarios":
        print("\n".join(named_scenarios()))
        return 0
    from plant.simulate import PlantDiverged, prepare, write_csv
    try:
        check_step("--step", args.step)         # bounds.py; --duration in prepare()
        if not (math.isfinite(args.rate) and args.rate > 0):
            raise ScenarioError(f"--rate: must be a finite number > 0, got {args.rate:g}")
        run = prepare(args.scenario, args.duration, args.seed, args.set, args.step)
        n = write_csv(run, args.csv, args.rate)
    except ScenarioError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"error: {args.csv}: {e.strerror}", file=sys.stderr)
        return 2
    except PlantDiverged as e:
        print(f"error: {e}; {args.csv} holds the rows before t = {e.t_s:g} s", file=sys.stderr)
        return 3
    print(f"{run.name}: {run.duration_s:g} s simulated, {n} rows -> {args.csv}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
