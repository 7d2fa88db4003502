"""Watch mighty replay the walk live in Meshcat (open the printed URL in a browser).

    python examples/live_meshcat.py [--stride 0.1] [--steps 6]

Runs in real time, then keeps serving until you press Enter.
"""

import argparse
import sys

from pydrake.geometry import Meshcat

from simreg_drake.models.mighty_replay import mighty_walk_config, run_mighty_walk


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--stride", type=float, default=0.1)
    p.add_argument("--steps", type=int, default=6)
    args = p.parse_args()
    config = mighty_walk_config().with_overrides(stride_m=args.stride, steps=args.steps)
    meshcat = Meshcat()  # the library never starts one; scripts do
    print(f"open {meshcat.web_url()}", file=sys.stderr)
    result = run_mighty_walk(config, 8.0, meshcat=meshcat, realtime_rate=1.0)
    print(f"{result.summary()['steps']} steps; the recording is under Animations in the Meshcat page")
    if sys.stdin.isatty():
        input("press Enter to quit ")


if __name__ == "__main__":
    main()
