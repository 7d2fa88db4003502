"""Record mighty's replay and export it as one offline HTML file.

    python examples/export_recording.py [OUT.html]

The file embeds Meshcat's viewer and the animation: open it from disk, no
server and no network needed.
"""

import sys

from simreg_drake.models.mighty_replay import mighty_walk_config, run_mighty_walk
from simreg_drake.viz.recording import make_meshcat, save_recording


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "mighty_walk.html"
    meshcat = make_meshcat()  # recording only: no need to announce the server
    result = run_mighty_walk(mighty_walk_config(), 8.0, meshcat=meshcat, record=True)
    path = save_recording(meshcat, out)
    s = result.summary()
    print(f"wrote {path}: {s['steps']} steps, IK max COM error {s['ik_max_com_error_m'] * 1e3:.3f} mm, "
          f"max foot error {s['ik_max_foot_error_m'] * 1e3:.3f} mm")


if __name__ == "__main__":
    main()
