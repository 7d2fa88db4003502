"""Prints how the literal and the modified readings walk across strides and step counts.

    python examples/compare_readings.py [--duration 10]

Each row is one headless pendulum run: steps landed, whether it fell, the
largest sideward deviation of a footprint (m), the COM speed at the end
(m/s), the desired ZMP's largest distance outside the support (m), and the
first lift-off / touchdown times (s).
"""

import argparse

from simreg_drake.config import WalkConfig
from simreg_drake.models.pendulum import run_walk


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=10.0, help="simulated seconds per run")
    args = p.parse_args()
    print(f"{'reading':9} {'stride':>6} {'steps':>5} {'landed':>6} {'fell':>5} {'side dev':>8} "
          f"{'v_end':>7} {'zmp out':>8} {'lift1':>6} {'td1':>6}")
    for reading in ("literal", "modified"):
        for stride, steps in [(0.1, 6), (0.15, 6), (0.2, 6), (0.25, 6), (0.3, 6), (0.3, 1), (0.3, 3), (0.3, 10)]:
            cfg = WalkConfig(reading=reading, stride_m=stride, steps=steps).validate()
            r = run_walk(cfg, args.duration)
            s = r.summary()
            dev = max((abs(abs(e["y"]) - cfg.foot_y_m) for e in r.events), default=0.0)
            lift = s["first_liftoff_time"]
            td = s["first_touchdown_time"]
            print(f"{reading:9} {stride:6.2f} {steps:5d} {s['steps']:6d} {str(s['fell']):>5} {dev:8.3f} "
                  f"{s['final_com_speed']:7.4f} {s['max_zmp_outside_support']:8.1e} "
                  f"{lift if lift is not None else float('nan'):6.3f} {td if td is not None else float('nan'):6.3f}")


if __name__ == "__main__":
    main()
