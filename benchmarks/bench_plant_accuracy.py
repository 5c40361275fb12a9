"""The error table of docs/plant.md: RK4 at the default step against solve_ivp (DOP853,
rtol = atol = 1e-9) over each named scenario (plant/scenarios), one sample a second.

    .venv/bin/python benchmarks/bench_plant_accuracy.py [--step S] [--only NAME,...] [--duration S]

--duration replaces each scenario's own. gusty-dryden-4 runs its first 620 s unless --duration is
given (through its gust at 600 s): its hour would cost solve_ivp about an hour, the Dryden wind
being interpolated linearly between 50 ms samples, a kink every sample.
"""
from __future__ import annotations

import argparse

from plant.config import named_scenarios
from plant.plant import DEFAULT_STEP_S
from plant.validation import compare_with_solve_ivp

# the thesis's simulations first (section 2.4.2), then section 5.3's varied wind and the gusty hour
FIRST = ["thesis-sim1", "thesis-sim2-1", "thesis-sim2-2.5", "thesis-sim2-4", "thesis-sim3-yaw",
         "thesis-sim3-thrust-0", "thesis-sim3-thrust-2"]
SCENARIOS = FIRST + [n for n in named_scenarios() if n not in FIRST]
DEFAULT_DURATION_S = {"gusty-dryden-4": 620.0}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--step", type=float, default=DEFAULT_STEP_S)
    ap.add_argument("--only", help="comma-separated scenario names (default: every named scenario)")
    ap.add_argument("--duration", type=float, help="seconds (default: each scenario's duration_s)")
    args = ap.parse_args()
    scenarios = args.only.split(",") if args.only else SCENARIOS
    print(f"RK4 at {args.step * 1000:g} ms vs solve_ivp DOP853 rtol=atol=1e-9")
    print("| scenario | duration s | max position error m | max attitude error rad | max velocity error m/s | RK4 wall s | solve_ivp wall s |")
    print("|---|---|---|---|---|---|---|")
    for sc in scenarios:
        r = compare_with_solve_ivp(sc, args.duration or DEFAULT_DURATION_S.get(sc), step_s=args.step)
        print(f"| {sc} | {r['duration_s']:.0f} | {r['max_position_error_m']:.1e} | {r['max_attitude_error_rad']:.1e} | "
              f"{r['max_velocity_error_mps']:.1e} | {r['rk4_wall_s']:.2f} | {r['solve_ivp_wall_s']:.2f} |")


if __name__ == "__main__":
    main()
