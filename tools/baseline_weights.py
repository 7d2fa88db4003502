"""The time-slaved baseline's robustness for each COM-acceleration weight R of Drake's ZmpPlanner.

    python tools/baseline_weights.py [--stride 0.3] [--weights 1e-6,1e-5,1e-4,1e-3] [--tolerance 0.25]

For each R: the zmp-preview controller on the pendulum, on the footstep
schedule of the undisturbed simreg walk, pushed for 0.1 s in 4 directions
(0, 90, 180, 270 deg) in 2 phases (double support, mid single support of
the second step); per cell the largest impulse survived (N s, bisection on
[0, 10] N s to ``--tolerance``) and their sum.  Prints one line per R.  It
chose ``baseline.zmp_preview.DEFAULT_COMDD_WEIGHT`` (docs/push_recovery.md).
"""

import argparse
import time

from simreg_drake.baseline.schedule import FootstepSchedule
from simreg_drake.config import WalkConfig
from simreg_drake.core.push import Push
from simreg_drake.experiments.push_sweep import PUSH_DURATION_S, push_phase_times
from simreg_drake.experiments.trials import classify
from simreg_drake.models.pendulum import build_walking_diagram, build_zmp_preview_diagram
from simreg_drake.sim.run import simulate_walking

DURATION_S = 8.0
CELLS = [(phase, direction) for phase in ("double", "mid") for direction in (0.0, 90.0, 180.0, 270.0)]


def largest_survived(walking, t_s: float, direction_deg: float, tolerance_ns: float, hi: float = 10.0) -> float:
    """Bisection on the impulse (N s) of a push at ``t_s`` along ``direction_deg``: the largest survived."""
    lo = 0.0
    while hi - lo > tolerance_ns:
        mid = 0.5 * (lo + hi)
        push = Push.from_impulse(t_s, mid, direction_deg, PUSH_DURATION_S)
        result = simulate_walking(walking, DURATION_S, pushes=(push,))[0]
        lo, hi = (mid, hi) if classify(result, DURATION_S).survived else (lo, mid)
    return lo


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stride", type=float, default=0.3, help="stride of the walk (m, default 0.3)")
    parser.add_argument("--weights", default="1e-6,1e-5,1e-4,1e-3", help="comma-separated R values (s^4/m^2)")
    parser.add_argument("--tolerance", type=float, default=0.25, help="bisection tolerance (N s, default 0.25)")
    args = parser.parse_args()
    config = WalkConfig(stride_m=args.stride).validate()
    nominal = simulate_walking(build_walking_diagram(config), DURATION_S)[0]
    schedule = FootstepSchedule.from_events(nominal.events, config.initial_feet, config.first_swing_foot)
    times = push_phase_times(nominal.events, config)
    print("R (s^4/m^2)  " + "  ".join(f"{p}/{d:g}" for p, d in CELLS) + "  sum (N s)  wall (s)")
    for weight in (float(w) for w in args.weights.split(",")):
        walking = build_zmp_preview_diagram(config, schedule, DURATION_S, comdd_weight=weight)
        start = time.perf_counter()
        cells = [largest_survived(walking, times[p], d, args.tolerance) for p, d in CELLS]
        print(f"{weight:<11g}  " + "  ".join(f"{v:.2f}" for v in cells)
              + f"  {sum(cells):.2f}  {time.perf_counter() - start:.0f}", flush=True)


if __name__ == "__main__":
    main()
