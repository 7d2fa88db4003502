"""The output files of a run (``events.csv``, ``trajectory.csv``, ``summary.json``), written atomically.

Every file is written to a temporary file in the same folder and renamed
into place (:func:`atomic_write`): a failed or interrupted write leaves the
previous file whole.
"""

import csv
import json
import os
import tempfile
from pathlib import Path

from .results import WalkResult

EVENT_COLUMNS = ("t", "event", "foot", "x", "y", "fx", "fy", "duration", "yaw")
"""``events.csv``: ``liftoff`` / ``touchdown`` rows give the foot, its position (m) and its sole's yaw (rad,
from the gait state: 0 in the paper's straight walk), fx/fy/duration empty; ``push`` rows the COM position
at the push's start (m), its force (N) and duration (s), foot and yaw empty."""

TRAJECTORY_COLUMNS = (
    "t", "ref_x", "ref_y", "com_x", "com_y", "comdot_x", "comdot_y", "zmp_sim_x", "zmp_sim_y",
    "zmp_des_x", "zmp_des_y", "left_target_x", "left_target_y", "right_target_x", "right_target_y",
    "left_x", "left_y", "left_z", "right_x", "right_y", "right_z", "support", "theta")
"""``trajectory.csv``'s standard columns, one row per control tick (s, m, m/s; ``support`` =
``double`` / ``left`` / ``right``; ``theta`` the swing progress of eq. 10)."""

WALK_ANYWHERE_COLUMNS = ("ref_yaw", "left_yaw", "right_yaw", "cmd_vx", "cmd_vy", "cmd_wz")
"""``trajectory.csv``'s last columns (walk-anywhere, :meth:`~simreg_drake.sim.results.WalkResult.walk_anywhere_values`):
the pivot foot's yaw (the frame of eq. 11), the left and right sole yaws (rad), the commanded vx, vy (m/s,
heading frame) and wz (rad/s); zeros in the paper's straight walk.  They come after the model's own columns
so that every earlier column keeps its position."""


def file_mode() -> int:
    """0666 less the process umask: the mode ``open()`` would give a new file."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def atomic_write(path: Path, write, *, binary: bool = False) -> None:
    """Writes through a temporary file in the same folder and renames it into place.

    ``write(f)`` writes into the open temporary file (text, or bytes with
    ``binary``).  The old file stays whole until the new one is complete
    and flushed to disk (``fsync``), and the temporary file is removed
    whatever goes wrong (an exception, Ctrl-C); a crash of the machine
    leaves at worst a stray ``.NAME.*`` file next to an intact old one.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        os.chmod(tmp, file_mode())  # mkstemp makes 0600; outputs are ordinary files
        with os.fdopen(fd, "wb" if binary else "w", **({} if binary else {"newline": ""})) as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_events_csv(result: WalkResult, path: Path) -> None:
    def write(f):
        w = csv.writer(f)
        w.writerow(EVENT_COLUMNS)
        for e in result.events:
            is_push = e["event"] == "push"
            push = [f"{e[k]:.6f}" for k in ("fx", "fy", "duration")] if is_push else ["", "", ""]
            yaw = "" if is_push else f"{e.get('yaw', 0.0):.6f}"
            w.writerow([f"{e['t']:.4f}", e["event"], e["foot"], f"{e['x']:.6f}", f"{e['y']:.6f}", *push, yaw])
    atomic_write(path, write)


def trajectory_rows(result: WalkResult):
    """The rows of ``trajectory.csv``: :data:`TRAJECTORY_COLUMNS`, the model's own columns, then
    :data:`WALK_ANYWHERE_COLUMNS`."""
    labels = result.support_labels()
    theta = result.swing_progress()
    anywhere = result.walk_anywhere_values()
    for i in range(len(result.t)):
        yield [result.t[i], *result.reference_com[i], *result.com_state[i],
               *result.simulated_zmp[i], *result.desired_zmp[i], *result.foot_targets[i],
               *result.foot_positions[i], labels[i], theta[i], *result.extra_trajectory_values(i), *anywhere[i]]


def trajectory_columns(result: WalkResult) -> tuple:
    """The header of ``trajectory.csv`` for ``result`` (the order of :func:`trajectory_rows`)."""
    return TRAJECTORY_COLUMNS + tuple(result.extra_trajectory_columns()) + WALK_ANYWHERE_COLUMNS


def write_trajectory_csv(result: WalkResult, path: Path) -> None:
    def write(f):
        w = csv.writer(f)
        w.writerow(trajectory_columns(result))
        for row in trajectory_rows(result):
            w.writerow([r if isinstance(r, str) else f"{r:.6f}" for r in row])
    atomic_write(path, write)


def write_summary_json(summary: dict, path: Path) -> None:
    atomic_write(path, lambda f: json.dump(summary, f, indent=2))


def write_outputs(result: WalkResult, out_dir: Path) -> dict:
    """Writes ``events.csv``, ``trajectory.csv`` and ``summary.json`` into ``out_dir``; returns the summary.

    (The figures and the recording are :mod:`simreg_drake.viz`'s.)
    """
    out_dir = Path(out_dir)
    write_events_csv(result, out_dir / "events.csv")
    write_trajectory_csv(result, out_dir / "trajectory.csv")
    summary = result.summary()
    write_summary_json(summary, out_dir / "summary.json")
    return summary
