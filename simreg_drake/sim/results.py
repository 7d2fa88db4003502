"""The results of a run: every logged signal, the events, and the summary figures.

:class:`WalkResult` is what every model's run returns; :class:`ReplayResult`
(the mighty replay) and :class:`FullBodyResult` (mighty in full dynamics)
add what those models measure.  Arrays are sampled every control tick,
shape (n, k); SI units, world frame.
"""

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ..config import WalkConfig
from ..core.command import WalkCommand
from ..core.gait import LEFT, RIGHT, GaitState, support_region
from ..core.heading import Pose2, angle_difference, feet_heading
from ..core.polygon import polygon_edges, project_edges
from ..core.swing import swing_progress


@dataclass
class WalkResult:
    """Logged signals of one run, sampled every control tick (arrays of shape (n, k)).

    ``t`` (n,) s; ``reference_com`` (ref x, y), ``com_state`` (x, y, xdot,
    ydot), ``simulated_zmp``, ``desired_zmp`` (x, y), ``foot_targets``
    (left x, y, right x, y: unfiltered, eq. 6-8), ``foot_positions`` (left
    x, y, z, right x, y, z: filtered, with the eq. 9 height), ``gait_state``
    (the fields of :class:`~simreg_drake.core.gait.GaitState`),
    ``support`` (the fields of :class:`~simreg_drake.core.gait.Support`), m and m/s.

    Walk-anywhere (docs/walk_anywhere.md): ``walk_command`` (n, 8), the
    logged ``walk_command`` port (:class:`~simreg_drake.core.command.WalkCommand`),
    and ``foot_yaws`` (n, 2), the left and right sole yaws commanded to the
    feet (rad), are None when the run had no command (the paper's walk);
    ``goal`` is the commanded goal pose (x, y, yaw: m, m, rad) or None.
    """

    config: WalkConfig
    t: np.ndarray
    reference_com: np.ndarray
    com_state: np.ndarray
    simulated_zmp: np.ndarray
    desired_zmp: np.ndarray
    foot_targets: np.ndarray
    foot_positions: np.ndarray
    gait_state: np.ndarray
    support: np.ndarray
    sim_time: float
    wall_time: float
    fell: bool
    events: list = field(default_factory=list)
    partial: bool = False
    """True when the run was interrupted (Ctrl-C) before its duration: the logs end there."""
    pushes: tuple = ()
    """The :class:`~simreg_drake.core.push.Push` es applied during the run."""
    controller: str = "simreg"
    """``simreg`` (the paper) or ``zmp-preview`` (the time-slaved baseline)."""
    fall_reason: str = ""
    """Why the run counts as fallen (empty when it did not fall)."""
    fall_time_s: float = math.nan
    """When it fell (s), NaN when it did not."""
    walk_command: np.ndarray | None = None
    """Walk-anywhere: the logged ``walk_command`` (n, 8) when a command drove the walk, else None."""
    foot_yaws: np.ndarray | None = None
    """Walk-anywhere: the logged ``foot_yaws`` (n, 2; left, right sole yaw commanded to the feet, rad), else None."""
    goal: object = None
    """Walk-anywhere: the goal pose of ``--goal`` (a :class:`~simreg_drake.core.heading.Pose2` or (x, y, yaw):
    m, m, rad; world), None without a goal."""

    @classmethod
    def extending(cls, base: "WalkResult", **extra) -> "WalkResult":
        """A ``cls`` holding every field of ``base`` plus ``extra`` (a model's own results; a field of
        ``base`` named in ``extra`` takes the value given there)."""
        return cls(**{**{f.name: getattr(base, f.name) for f in dataclasses.fields(WalkResult)}, **extra})

    def add_walk_anywhere_logs(self, data: dict) -> None:
        """Takes the ``walk_command`` and ``foot_yaws`` logs from ``data`` (log name -> (n, size) array) when
        present (cut to the result's samples); the other logs are left alone."""
        n = len(self.t)
        for name in ("walk_command", "foot_yaws"):
            if data.get(name) is not None:
                setattr(self, name, np.asarray(data[name], dtype=float)[:n])

    def gait(self, i: int) -> GaitState:
        """The gait state of sample ``i``."""
        return GaitState(*self.gait_state[i].tolist())

    def support_labels(self) -> list[str]:
        return [GaitState(*g).support_label() for g in self.gait_state.tolist()]

    def swing_progress(self) -> np.ndarray:
        """theta of eq. (10) at every sample (0 in double support), from the filtered feet."""
        out = np.zeros(len(self.t))
        for i, row in enumerate(self.gait_state.tolist()):
            g = GaitState(*row)
            if g.is_single:
                k = g.kicking_foot
                out[i] = swing_progress(self.foot_positions[i, 3 * k:3 * k + 2], g.kick0_xy, g.radius)
        return out

    def _gait_column(self, name: str) -> np.ndarray:
        """The gait-state log's field ``name`` at every sample (0 where the log predates the field)."""
        j = GaitState._fields.index(name)
        g = np.asarray(self.gait_state, dtype=float)
        return g[:, j].copy() if g.ndim == 2 and g.shape[1] > j else np.zeros(len(self.t))

    def walk_anywhere_values(self) -> np.ndarray:
        """(n, 6) at every sample: ``ref_yaw`` (the pivot foot's yaw in the gait state: the frame eq. 11 is
        evaluated in), ``left_yaw``, ``right_yaw`` (the ``foot_yaws`` log, else the gait state's standing
        yaws), ``cmd_vx``, ``cmd_vy`` (m/s), ``cmd_wz`` (rad/s) of the ``walk_command`` log (0 without it);
        rad.  All zero in the paper's straight walk."""
        n = len(self.t)
        left, right = self._gait_column("left_yaw"), self._gait_column("right_yaw")
        pivot_right = np.rint(self._gait_column("pivot")) == RIGHT
        out = np.zeros((n, 6))
        out[:, 0] = np.where(pivot_right, right, left)
        if self.foot_yaws is not None and len(self.foot_yaws) >= n:
            out[:, 1:3] = np.asarray(self.foot_yaws, dtype=float)[:n, 0:2]
        else:
            out[:, 1], out[:, 2] = left, right
        if self.walk_command is not None and len(self.walk_command) >= n:
            fields = WalkCommand._fields
            cmd = np.asarray(self.walk_command, dtype=float)[:n]
            out[:, 3:6] = cmd[:, [fields.index("vx_mps"), fields.index("vy_mps"), fields.index("wz_radps")]]
        return out

    def goal_pose(self) -> Pose2 | None:
        """:attr:`goal` as a :class:`~simreg_drake.core.heading.Pose2` (yaw 0 if it has none), None without."""
        return _as_pose(self.goal)

    def goal_summary(self) -> dict:
        """``goal`` ([x, y, yaw_deg] or None), ``goal_position_error_m`` (the final COM (x, y) to the goal's,
        m) and ``goal_yaw_error_deg`` (|the final feet heading - the goal yaw|, wrapped, deg; None without a
        goal): :func:`goal_errors`."""
        goal = self.goal_pose()
        if goal is None or len(self.t) == 0:
            return {"goal": None if goal is None else [goal.x, goal.y, math.degrees(goal.yaw)],
                    "goal_position_error_m": None, "goal_yaw_error_deg": None}
        position, yaw = goal_errors(self, goal)
        return {"goal": [goal.x, goal.y, math.degrees(goal.yaw)], "goal_position_error_m": position,
                "goal_yaw_error_deg": yaw}

    def extra_trajectory_columns(self) -> tuple:
        """Columns a model adds after the standard ones in ``trajectory.csv`` (none here)."""
        return ()

    def extra_trajectory_values(self, i: int) -> list:
        """The values of :meth:`extra_trajectory_columns` at sample ``i``."""
        return []

    def max_zmp_outside_support(self) -> float:
        """Largest distance (m) of the desired ZMP outside the hull of the grounded soles."""
        c = self.config
        worst = 0.0
        regions = {}  # the support changes a few times a walk: one hull per distinct support
        for (zx, zy), sup in zip(self.desired_zmp.tolist(), map(tuple, self.support.tolist())):
            edges = regions.get(sup)
            if edges is None:
                edges = regions[sup] = polygon_edges(support_region(sup, c.sole_toe_m, c.sole_heel_m,
                                                                    c.sole_side_m))
            nx, ny = project_edges(edges, zx, zy)
            worst = max(worst, math.hypot(zx - nx, zy - ny))
        return worst

    def summary(self) -> dict:
        v = self.com_state[-1, 2:4]
        steps = int(round(self.gait(-1).steps_done))
        return {
            "steps": steps,
            "steps_commanded": self.config.steps,
            "recovery_steps": int(round(self.gait(-1).recovery_steps)),
            "adaptive_stepping": bool(self.config.adapts_steps),
            "stride_m": self.config.stride_m,
            "reading": self.config.reading,
            "fell": bool(self.fell),
            "fall_reason": self.fall_reason,
            "fall_time_s": None if math.isnan(self.fall_time_s) else float(self.fall_time_s),
            "partial": bool(self.partial),
            "final_com_speed": float(np.hypot(*v)),
            "final_com": [float(x) for x in self.com_state[-1, 0:2]],
            "final_feet_midpoint": [float(x) for x in 0.5 * (self.support[-1, 0:2] + self.support[-1, 2:4])],
            "max_zmp_outside_support": float(self.max_zmp_outside_support()),
            "first_liftoff_time": _first(self.events, "liftoff"),
            "first_touchdown_time": _first(self.events, "touchdown"),
            "sim_time": float(self.sim_time),
            "wall_time": float(self.wall_time),
            "controller": self.controller,
            "pushes": [[p.t_s, p.fx_n, p.fy_n, p.duration_s] for p in self.pushes],
            **self.goal_summary(),
        }


def goal_errors(result: WalkResult, goal) -> tuple:
    """(the final COM's distance to ``goal``'s (x, y), m; the final feet heading's error to its yaw, deg)."""
    last = result.gait(-1)
    heading = feet_heading(last.foot_pose(LEFT), last.foot_pose(RIGHT))
    x, y = (float(v) for v in result.com_state[-1, 0:2])
    return (float(math.hypot(x - goal[0], y - goal[1])),
            float(abs(math.degrees(angle_difference(heading.yaw, goal[2])))))


def _as_pose(goal) -> Pose2 | None:
    """A goal given as None, a Pose2, (x, y[, yaw]) or a goal WalkCommand, as a Pose2 of floats (or None)."""
    if goal is None:
        return None
    if isinstance(goal, WalkCommand):
        goal = goal.goal_pose
    values = [float(v) for v in goal]
    if len(values) not in (2, 3):
        raise ValueError(f"goal: must be (x, y) or (x, y, yaw), got {goal!r}")
    return Pose2(values[0], values[1], values[2] if len(values) == 3 else 0.0)


def _first(events, kind):
    for e in events:
        if e["event"] == kind:
            return e["t"]
    return None


@dataclass
class ReplayResult(WalkResult):
    """A :class:`WalkResult` of the mighty replay plus the IK's logs and statistics.

    ``mighty_positions`` (n, 27), ``com_error`` and ``foot_error`` (n,), m.
    ``joint_names`` are the 20 revolute joints, ``joint_range_fraction``
    (20,) the part of each joint's range the run swept, (max - min) /
    (upper - lower), and ``joint_limit_margin_rad`` (20,) each joint's
    smallest distance to a limit over the run.
    """

    mighty_positions: np.ndarray = field(default_factory=lambda: np.zeros((0, 27)))
    com_error: np.ndarray = field(default_factory=lambda: np.zeros(0))
    foot_error: np.ndarray = field(default_factory=lambda: np.zeros(0))
    joint_names: tuple = ()
    joint_range_fraction: np.ndarray = field(default_factory=lambda: np.zeros(0))
    joint_limit_margin_rad: np.ndarray = field(default_factory=lambda: np.zeros(0))
    unreachable_m: float = 1e-3

    @property
    def max_com_error_m(self) -> float:
        return float(np.max(self.com_error)) if len(self.com_error) else 0.0

    @property
    def max_foot_error_m(self) -> float:
        return float(np.max(self.foot_error)) if len(self.foot_error) else 0.0

    def unreachable_time_s(self) -> float:
        """Time (s) during which the IK residual exceeded ``unreachable_m``."""
        if len(self.t) < 2:
            return 0.0
        bad = np.maximum(self.com_error, self.foot_error) > self.unreachable_m
        return float(np.count_nonzero(bad) * np.median(np.diff(self.t)))

    def ik_summary(self) -> dict:
        i_frac = int(np.argmax(self.joint_range_fraction)) if len(self.joint_range_fraction) else 0
        i_marg = int(np.argmin(self.joint_limit_margin_rad)) if len(self.joint_limit_margin_rad) else 0
        return {
            "ik_max_com_error_m": self.max_com_error_m,
            "ik_max_foot_error_m": self.max_foot_error_m,
            "ik_unreachable_time_s": self.unreachable_time_s(),
            "ik_max_joint_range_fraction": float(self.joint_range_fraction[i_frac]) if self.joint_names else 0.0,
            "ik_max_joint_range_fraction_joint": self.joint_names[i_frac] if self.joint_names else None,
            "ik_min_joint_limit_margin_rad": float(self.joint_limit_margin_rad[i_marg]) if self.joint_names else 0.0,
            "ik_min_joint_limit_margin_joint": self.joint_names[i_marg] if self.joint_names else None,
        }

    def summary(self) -> dict:
        s = super().summary()
        s.update(self.ik_summary())
        return s


@dataclass
class FullBodyResult(WalkResult):
    """A :class:`WalkResult` of the full-body run plus what the plant measured.

    Arrays sampled every control tick: ``measured_zmp`` (n, 2) m (NaN with
    no load), ``com_position`` (n, 3) m, ``torso_z`` (n,) m, ``torque_fraction``
    (n, 20) actuation over effort limit, ``com_error`` and ``foot_error``
    (n,) of the IK, ``desired_com`` (n, 2) m of the IP observer, and the
    landings' sole positions against their targets.
    """

    measured_zmp: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    com_position: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    torso_z: np.ndarray = field(default_factory=lambda: np.zeros(0))
    torso_height_m: np.ndarray | None = None
    """The torso's height above the ground plane under it (n,) m: ``torso_z`` on level ground, above the
    slope on a slope (what the fall test measures); None: ``torso_z``."""
    torque_fraction: np.ndarray = field(default_factory=lambda: np.zeros((0, 20)))
    desired_com: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    ik_com_error: np.ndarray = field(default_factory=lambda: np.zeros(0))
    ik_foot_error: np.ndarray = field(default_factory=lambda: np.zeros(0))
    landing_errors_m: list = field(default_factory=list)
    standing_torso_height_m: float = 0.0
    min_body_height_m: float = math.nan
    """Lowest height (m) of mighty's body origins but the soles' over the run (sampled every 10 ms)."""

    def extra_trajectory_columns(self) -> tuple:
        """``trajectory.csv`` adds the measured ZMP (m, NaN with no foot loaded), the COM height and the
        height of the floating base (mighty's torso/pelvis link origin), m."""
        return ("zmp_meas_x", "zmp_meas_y", "com_z", "pelvis_z")

    def extra_trajectory_values(self, i: int) -> list:
        return [float(self.measured_zmp[i, 0]), float(self.measured_zmp[i, 1]), float(self.com_position[i, 2]),
                float(self.torso_z[i])]

    def _torso_height(self) -> np.ndarray:
        return self.torso_z if self.torso_height_m is None else self.torso_height_m

    def zmp_error_stats(self):
        """(RMS, max) of |measured - desired ZMP| (m) over the samples with a load."""
        ok = np.all(np.isfinite(self.measured_zmp), axis=1)
        if not np.any(ok):
            return math.nan, math.nan
        e = np.linalg.norm(self.measured_zmp[ok] - self.desired_zmp[ok], axis=1)
        return float(np.sqrt(np.mean(e ** 2))), float(np.max(e))

    def summary(self) -> dict:
        s = super().summary()
        rms, worst = self.zmp_error_stats()
        com_err = np.linalg.norm(self.com_position[:, 0:2] - self.desired_com, axis=1)
        s.update({
            "model": "mighty-dynamic",
            "zmp_error_rms_m": rms,
            "zmp_error_max_m": worst,
            "com_tracking_error_rms_m": float(np.sqrt(np.mean(com_err ** 2))) if len(com_err) else math.nan,
            "com_tracking_error_max_m": float(np.max(com_err)) if len(com_err) else math.nan,
            "max_torque_fraction": float(np.max(np.abs(self.torque_fraction))) if self.torque_fraction.size else 0.0,
            "min_torso_height_fraction": float(np.min(self._torso_height()) / self.standing_torso_height_m)
            if len(self.torso_z) else math.nan,
            "max_landing_error_m": float(max(self.landing_errors_m)) if self.landing_errors_m else 0.0,
            "min_body_height_m": self.min_body_height_m,
            "com_drift_m": float(np.linalg.norm(self.com_position[-1, 0:2] - self.com_position[0, 0:2]))
            if len(self.com_position) else math.nan,
            "ik_max_com_error_m": float(np.max(self.ik_com_error)) if len(self.ik_com_error) else 0.0,
            "ik_max_foot_error_m": float(np.max(self.ik_foot_error)) if len(self.ik_foot_error) else 0.0,
            "real_time_factor": float(self.sim_time / self.wall_time) if self.wall_time > 0 else math.nan,
        })
        return s
