"""Walk-anywhere measured: goal poses and a velocity-command sequence on each model.

    python -m simreg_drake.experiments.walk_anywhere [--model pendulum|mighty|mighty-dynamic ...]
        [--goals "1,0;0,0.3;..."] [--no-commands] [--json FILE]

For each goal: whether the walk fell, its steps, the final COM's distance
to the goal and the feet heading's error to the goal yaw, the desired ZMP's
largest distance outside the real (turned) support polygon, the least gap
between the soles (the standing soles and the swinging sole's footprint
against the pivot's; > 0: disjoint).  For the command sequence: each
segment's mean forward and leftward speed (the COM's displacement in the
heading frame at the segment's start over its duration), the least-squares
slope of the COM's path and of the heading over it (insensitive to the
COM's sway and to the step the two ends fall in), and the mean yaw rate (the turn of the heading over it: the mean of
the standing soles' yaws, the frame of the command), and whether
the walk ends at rest.
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from ..core.command import TimedCommand, WalkCommand, parse_goal
from ..core.gait import LEFT, RIGHT, GaitState
from ..core.heading import Pose2, angle_difference, feet_heading, rotated_sole_polygon, separating_gap, to_heading
from ..sim.results import goal_errors

#: The goals measured (x m, y m, yaw deg): on the pendulum and the replay, and on the full body.
GOALS = ((1.0, 0.0, 0.0), (0.0, 0.3, 0.0), (-0.5, 0.0, 0.0), (0.6, 0.4, 90.0), (0.0, 0.0, 180.0))
FULL_BODY_GOALS = ((0.5, 0.0, 0.0), (0.0, 0.2, 0.0), (0.3, 0.3, 90.0))
#: The command sequence: forward 0.2 m/s for 3 s, 30 deg/s of turning for 3 s, 0.05 m/s leftward for 3 s, stop.
COMMAND_SEQUENCE = (TimedCommand(0.0, WalkCommand.velocity(0.2, 0.0, 0.0)),
                    TimedCommand(3.0, WalkCommand.velocity(0.0, 0.0, math.radians(30.0))),
                    TimedCommand(6.0, WalkCommand.velocity(0.0, 0.05, 0.0)),
                    TimedCommand(9.0, WalkCommand.stand()))


def _gaits(result) -> list:
    return [GaitState(*row) for row in result.gait_state.tolist()]


def min_sole_gap_m(result, every: int = 5) -> float:
    """The least separating gap (m) over the run between the two soles' footprints: both standing in
    double support, the swinging sole's (its filtered position and yaw) against the pivot's in single
    support; every ``every`` ticks and at each change of phase.  > 0: the soles never overlapped."""
    sole = tuple(result.config.sole)
    gaits = _gaits(result)
    yaws = result.foot_yaws
    feet = result.foot_positions
    gap = math.inf
    for i, g in enumerate(gaits):
        if i % every and not (i and gaits[i - 1].phase != g.phase):
            continue
        poses = [g.foot_pose(LEFT), g.foot_pose(RIGHT)]
        if g.is_single:
            k = g.kicking_foot
            yaw = yaws[i][k] if yaws is not None else poses[k].yaw
            poses[k] = Pose2(feet[i][3 * k], feet[i][3 * k + 1], yaw)
        gap = min(gap, separating_gap(rotated_sole_polygon(poses[0], sole), rotated_sole_polygon(poses[1], sole)))
    return gap


def headings(result) -> list:
    """The robot's heading at each sample (rad): the mean of the standing soles' yaws (the frame of a
    velocity command's vx, vy)."""
    return [feet_heading(g.foot_pose(LEFT), g.foot_pose(RIGHT)).yaw for g in _gaits(result)]


def segment_means(result, t0: float, t1: float) -> dict:
    """The mean forward / leftward speed (m/s, in the heading frame at ``t0``) and yaw rate (deg/s) of the
    walk between ``t0`` and ``t1`` (s), and the least-squares slopes of the COM's path."""
    t = result.t
    if len(t) == 0 or t[-1] < t1 - 1e-9 or not np.all(np.isfinite(result.com_state)):
        # The walk ended (fell) before the segment did: no mean to speak of.
        nan = math.nan
        return {"forward_mps": nan, "leftward_mps": nan, "yaw_rate_degps": nan, "forward_fit_mps": nan,
                "leftward_fit_mps": nan, "yaw_rate_fit_degps": nan}
    i, j = (min(int(np.searchsorted(t, v)), len(t) - 1) for v in (t0, t1))
    yaws = headings(result)[i:j + 1]
    com = result.com_state
    du, dw = to_heading(Pose2(com[i][0], com[i][1], yaws[0]), com[j][0], com[j][1])
    turn = sum(angle_difference(b, a) for a, b in zip(yaws, yaws[1:]))
    dt = t[j] - t[i]
    # Besides the mean (end to end): the least-squares slope of the COM's path, which the lateral sway of
    # the COM at the two ends does not move.
    frame = Pose2(com[i][0], com[i][1], yaws[0])
    uw = np.array([to_heading(frame, c[0], c[1]) for c in com[i:j + 1]])
    slope_u, slope_w = np.polyfit(t[i:j + 1] - t[i], uw, 1)[0]
    # The heading changes at touchdowns only: its slope too, so the step the segment's ends fall in does
    # not count.
    unwrapped = np.cumsum([0.0] + [angle_difference(b, a) for a, b in zip(yaws, yaws[1:])])
    slope_yaw = np.polyfit(t[i:j + 1] - t[i], unwrapped, 1)[0]
    return {"forward_mps": du / dt, "leftward_mps": dw / dt, "yaw_rate_degps": math.degrees(turn / dt),
            "forward_fit_mps": float(slope_u), "leftward_fit_mps": float(slope_w),
            "yaw_rate_fit_degps": math.degrees(float(slope_yaw))}


def walk_metrics(result) -> dict:
    """fell (with its time, s, and reason), steps, settled, the desired ZMP's largest distance outside the real
    support (m), the least sole gap (m), the final COM speed (m/s)."""
    g = result.gait(-1)
    com = result.com_state[-1]
    return {"fell": bool(result.fell), "fall_time_s": float(result.fall_time_s), "fall_reason": result.fall_reason,
            "steps": int(g.steps_done), "settled": g.stage == 2.0,
            "zmp_outside_m": float(result.max_zmp_outside_support()), "min_sole_gap_m": float(min_sole_gap_m(result)),
            "final_speed_mps": float(math.hypot(com[2], com[3]))}


def _runner(model: str):
    from ..models.registry import model_spec
    spec = model_spec(model)
    return spec, spec.preset()


def run_goal(model: str, goal, duration_s: float | None = None) -> dict:
    """Walks ``model`` to ``goal`` (x m, y m, yaw deg) and measures it."""
    spec, cfg = _runner(model)
    cmd = WalkCommand.goal(goal[0], goal[1], math.radians(goal[2]))
    duration = duration_s or (25.0 if model == "mighty-dynamic" else 16.0)
    result = spec.run(cfg, duration, walk_command=cmd)
    out = walk_metrics(result)
    out["goal"] = list(goal)
    out["goal_position_error_m"], out["goal_yaw_error_deg"] = goal_errors(result, cmd.goal_pose)
    return out


def run_commands(model: str, schedule=COMMAND_SEQUENCE, duration_s: float = 13.0) -> dict:
    """Walks ``model`` on the command ``schedule`` and measures each segment between two commands."""
    spec, cfg = _runner(model)
    result = spec.run(cfg, duration_s, walk_command=tuple(schedule))
    out = walk_metrics(result)
    times = [e.t_s for e in schedule]
    out["segments"] = []
    for e, t1 in zip(schedule, times[1:]):
        seg = segment_means(result, e.t_s, t1)
        seg.update(t0_s=e.t_s, t1_s=t1, command=[e.command.vx_mps, e.command.vy_mps, math.degrees(e.command.wz_radps)])
        out["segments"].append(seg)
    return out


def _goal_list(text: str) -> tuple:
    goals = []
    for part in text.split(";"):
        c = parse_goal(part)
        goals.append((c.goal_x, c.goal_y, math.degrees(c.goal_yaw)))
    return tuple(goals)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--model", action="append", choices=("pendulum", "mighty", "mighty-dynamic"),
                   help="models to measure (repeatable; default pendulum and mighty)")
    p.add_argument("--goals", type=_goal_list, help='goals "X,Y[,YAW_DEG];..." (default: GOALS, or FULL_BODY_GOALS on the full body)')
    p.add_argument("--no-commands", action="store_true", help="skip the command sequence")
    p.add_argument("--json", help="write every figure to this file")
    args = p.parse_args(argv)
    report = {}
    for model in args.model or ("pendulum", "mighty"):
        goals = args.goals or (FULL_BODY_GOALS if model == "mighty-dynamic" else GOALS)
        rows = report.setdefault(model, {"goals": []})
        for goal in goals:
            m = run_goal(model, goal)
            rows["goals"].append(m)
            print(f"{model:15s} goal ({goal[0]:g}, {goal[1]:g}, {goal[2]:g} deg): fell {m['fell']}, "
                  f"{m['steps']} steps, settled {m['settled']}, position error {m['goal_position_error_m']*1e3:.1f} mm, "
                  f"yaw error {m['goal_yaw_error_deg']:.2f} deg, ZMP outside {m['zmp_outside_m']:.1e} m, "
                  f"least sole gap {m['min_sole_gap_m']*1e3:.1f} mm", flush=True)
        if not args.no_commands and model != "mighty-dynamic":
            c = run_commands(model)
            rows["commands"] = c
            for s in c["segments"]:
                vx, vy, wz = s["command"]
                print(f"{model:15s} {s['t0_s']:g}-{s['t1_s']:g} s command ({vx:g} m/s, {vy:g} m/s, {wz:.0f} deg/s): "
                      f"mean forward {s['forward_mps']:.3f} m/s, leftward {s['leftward_mps']:.3f} m/s, yaw rate "
                      f"{s['yaw_rate_degps']:.1f} deg/s; fitted forward {s['forward_fit_mps']:.3f}, leftward "
                      f"{s['leftward_fit_mps']:.3f} m/s, yaw rate {s['yaw_rate_fit_degps']:.1f} deg/s", flush=True)
            print(f"{model:15s} commands: fell {c['fell']}, {c['steps']} steps, final speed "
                  f"{c['final_speed_mps']:.1e} m/s, least sole gap {c['min_sole_gap_m']*1e3:.1f} mm", flush=True)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(report, f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
