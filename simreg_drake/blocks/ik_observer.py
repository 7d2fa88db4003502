"""The paper's "motion rate resolver": desired COM and feet -> mighty's joint angles.

Fig. 8 of the paper joins the COM controller and the foot relocation in "the
inverse kinematics solver (the motion rate resolver)"; Fig. 13 replays the
pendulum walk on mighty through it.  :class:`IkObserver` is that solver as a
Drake system, resolved-rate IK on the Jacobians of a MultibodyPlant holding
only mighty (:mod:`simreg_drake.plants.mighty`).
"""

from __future__ import annotations

import logging
import math
import warnings

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from ..core.gait import SUPPORT_SIZE, Support
from ..core.rate_resolver import IkTasks, ik_solve, ik_tick, target_yaws, warm_start
from ..errors import ConfigError, IkUnreachableWarning
from ..plants import mighty
from ..plants.kinematic_model import kinematic_tree, tree_frame

_LOG = logging.getLogger(__name__)

__all__ = ["IkObserver", "IkUnreachableWarning"]


class IkObserver(LeafSystem):
    """Joint angles of mighty realising a desired COM and desired sole positions.

    Inputs (SI units, world frame: x forward, y left, z up, ground z = 0):

    * ``desired_com`` (3, m): mighty's whole-body center of mass; from
      :class:`~simreg_drake.blocks.ip_observer.IpObserver`, whose z is the pendulum
      height ``com_height_m``.
    * ``foot_positions`` (6, m): [left x, y, z, right x, y, z] of the sole
      frames ``left_sole`` / ``right_sole`` (the bottom of each sole, below
      the ankle-pitch axis), as :class:`~simreg_drake.blocks.swing_foot.SwingFootTrajectory`
      gives them.
    * ``support`` (6, optional): the :class:`~simreg_drake.core.gait.Support`
      vector of :class:`~simreg_drake.blocks.gait_transition.GaitTransition`; only
      its grounded flags are read.  When connected, a foot in the
      air weighs ``swing_weight`` in the least squares, so an unreachable
      swing foot falls short of its target instead of dragging the COM and
      the standing sole with it.  Unconnected: every task weighs the same.
    * ``foot_yaws`` (2, rad, optional): [left, right] yaw of the soles about
      world z (from +x toward +y), walk-anywhere's turned soles (as
      :class:`~simreg_drake.blocks.swing_foot.SwingFootTrajectory`'s
      ``foot_yaws`` gives them).  Each sole's orientation target is then
      Rz(its yaw) and the torso's Rz(the two yaws' circular mean, ``left +
      0.5 wrap(right - left)``; :func:`~simreg_drake.core.rate_resolver.target_yaws`).
      Unconnected: yaw 0 everywhere, the paper's walk along +x (the same
      arithmetic as before the port, bit for bit).
    * ``sole_pitch`` (2, rad, optional; beyond the paper): [left, right]
      pitch of the soles about their own y axis (positive: toe down, the
      heel lifted), for a sloped ground.  Each sole's target is then
      Rz(yaw) Ry(pitch).  Unconnected: both soles level.
    * ``sole_roll`` (2, rad, optional; beyond the paper): [left, right]
      roll of the soles about their own x axis (positive: the left edge
      up), for a sole on uneven ground.  Each sole's target is then
      Rz(yaw) Ry(pitch) Rx(roll).  Unconnected: no roll.

    Besides those targets every pose keeps the torso upright and both soles
    flat, all facing +x (orientation = identity) or, with ``foot_yaws``,
    turned about z as above (and pitched by ``sole_pitch``); the arms
    stay at their initial angles (:data:`~simreg_drake.plants.mighty.ARM_NEUTRAL_ANGLES`).
    That is 18 tasks for the 18 free velocities (6 of the floating torso,
    6 per leg).

    Outputs:

    * ``mighty_positions`` (27): the full generalized positions q of a plant
      holding only mighty (:func:`~simreg_drake.plants.mighty.make_mighty_plant`): torso quaternion
      (w, x, y, z), torso position (m), then the 20 joint angles (rad) in
      the plant's order.
    * ``com_error`` (1, m): |desired COM - COM(q)| of that q.
    * ``foot_error`` (1, m): the larger |desired - actual| of the two sole
      positions of that q.
    * ``residuals`` (2, m): [``com_error``, ``foot_error``] in one port (one
      call into Python where a Diagram reads both).

    **Algorithm.**  The discrete state q is the IK solution of the last
    control tick; a periodic discrete update every ``period_s``
    stores the solution for the current inputs.  ``mighty_positions`` is that
    solution (cached): from q, at most ``max_iterations`` Newton steps of
    damped, weighted least squares on the plant's Jacobians (of the COM,
    and the spatial velocity Jacobians of the sole and torso frames, with
    respect to v, as Drake's ``CalcJacobianCenterOfMassTranslationalVelocity``
    and ``CalcJacobianSpatialVelocity`` give them; computed by
    :mod:`~simreg_drake.core.kinematic_tree` from the plant's constants,
    the whole solve one compiled call :func:`~simreg_drake.core.rate_resolver.ik_solve`), stopping once every position error is below
    ``tolerance_m`` and every orientation error below ``tolerance_m /
    orientation_length_m``.  Orientation errors are angle-axis vectors
    (rad, of R_target R^T: the rotation from the actual orientation R to
    the target) scaled by ``orientation_length_m`` (m/rad) so all rows are in
    metres.  The velocity step is mapped to a position step as
    ``MultibodyPlant.MapVelocityToQDot`` does and the quaternion renormalised.
    Joint limits are kept by an active set: a leg joint whose step would
    cross its limit is put on the limit and held there while the others are
    re-solved (so q never leaves the limits); a step is scaled down to at
    most ``max_step_rad`` per joint.  The output therefore has no lag on its
    inputs; the stored q and the one before it are only the warm start
    (:meth:`warm_start`, their linear extrapolation).

    **Unreachable targets.**  When the solution is still more than
    ``unreachable_m`` (COM or sole position) or ``unreachable_m /
    orientation_length_m`` rad (orientation) away after the iterations, the
    IK keeps that nearest pose (least squares, within the limits) and warns
    once per episode (an :class:`IkUnreachableWarning` stating the residual
    in mm); the episode's worst residual is logged (``logging``, INFO) when
    the targets become reachable again.  Non-finite inputs hold q, report
    an infinite error and warn the same way.  No output is ever NaN.

    **Initial state**: :func:`~simreg_drake.plants.mighty.standing_pose` at
    ``com_height_m`` and ``foot_y_m`` (one full InverseKinematics solve, in
    the constructor).

    **No scratch storage.**  The kernel is a pure function of its
    arguments (the plant's constants, read once in the constructor, and the
    Context's values), so two Contexts of this system do not interact.
    Everything that evolves (q, the unreachable flag) is in the Context's
    discrete state.  The constructor's standing pose and
    :meth:`forward_kinematics` use one plant Context of the system's own.

    .. pydrake_system::

        name: IkObserver
        input_ports:
        - desired_com
        - foot_positions
        - support (optional)
        - foot_yaws (optional)
        - sole_pitch (optional)
        - sole_roll (optional)
        output_ports:
        - mighty_positions
        - com_error
        - foot_error
        - residuals
    """

    def __init__(self, plant: MultibodyPlant, *, com_height_m: float, foot_y_m: float, period_s: float = 0.001,
                 tolerance_m: float = 1e-6, unreachable_m: float = 1e-3, max_iterations: int = 4,
                 damping_m: float = 1e-3, swing_weight: float = 0.05, orientation_length_m: float = 0.05,
                 max_step_rad: float = 0.3):
        super().__init__()
        for name, value in (("tolerance_m", tolerance_m), ("unreachable_m", unreachable_m),
                            ("damping_m", damping_m), ("swing_weight", swing_weight),
                            ("orientation_length_m", orientation_length_m), ("max_step_rad", max_step_rad)):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ConfigError(f"IkObserver {name}: must be a positive number, got {value!r}")
        if isinstance(max_iterations, bool) or not isinstance(max_iterations, int) or max_iterations < 1:
            raise ConfigError(f"IkObserver max_iterations: must be an integer >= 1, got {max_iterations!r}")
        self._tol = float(tolerance_m)
        self._unreachable = float(unreachable_m)
        self._ori_len = float(orientation_length_m)

        if not plant.is_finalized():
            raise ConfigError("IkObserver needs a finalized MultibodyPlant")
        if not plant.HasModelInstanceNamed(mighty.MODEL_NAME):
            raise ConfigError(f"IkObserver: the plant has no model instance named {mighty.MODEL_NAME!r}")
        self._plant = plant
        self._instance = plant.GetModelInstanceByName(mighty.MODEL_NAME)
        if plant.num_positions() != plant.num_positions(self._instance):
            raise ConfigError("IkObserver needs a plant holding only mighty")
        # For the standing pose and forward_kinematics only (the solve reads the tree).
        self._scratch = plant.CreateDefaultContext()
        self._left = plant.GetFrameByName(mighty.LEFT_SOLE_FRAME, self._instance)
        self._right = plant.GetFrameByName(mighty.RIGHT_SOLE_FRAME, self._instance)
        torso = plant.GetBodyByName(mighty.TORSO_BODY, self._instance)
        self._nq, self._nv = plant.num_positions(), plant.num_velocities()
        q_base = torso.floating_positions_start()
        v_base = torso.floating_velocities_start_in_v()
        self._quat = slice(q_base, q_base + 4)
        legs = [plant.GetJointByName(n, self._instance) for n in mighty.LEFT_LEG_JOINTS + mighty.RIGHT_LEG_JOINTS]
        joints = [plant.GetJointByName(n, self._instance) for n in mighty.JOINT_NAMES]
        self._joint_q = np.array([j.position_start() for j in joints])
        self._joint_lower = np.array([j.position_lower_limits()[0] for j in joints])
        self._joint_upper = np.array([j.position_upper_limits()[0] for j in joints])
        self._tree, index = kinematic_tree(plant)
        frames = [tree_frame(plant, index, f) for f in (self._left, self._right, torso.body_frame())]
        self._tasks = IkTasks(
            frame_body=np.array([f[0] for f in frames], dtype=np.int64),
            frame_R=np.array([f[1] for f in frames]), frame_p=np.array([f[2] for f in frames]),
            cols=np.array(list(range(v_base, v_base + 6)) + [j.velocity_start() for j in legs], dtype=np.int64),
            quat_start=int(q_base), leg_q=np.array([j.position_start() for j in legs], dtype=np.int64),
            leg_lower=np.array([j.position_lower_limits()[0] for j in legs]),
            leg_upper=np.array([j.position_upper_limits()[0] for j in legs]),
            joint_q=self._joint_q.astype(np.int64), joint_lower=self._joint_lower, joint_upper=self._joint_upper,
            tolerance_m=self._tol, max_iterations=int(max_iterations), damping2=float(damping_m) ** 2,
            swing_weight=float(swing_weight), orientation_length_m=self._ori_len, max_step_rad=float(max_step_rad))
        self._tree_fields, self._tasks_fields = tuple(self._tree), tuple(self._tasks)

        q0 = mighty.standing_pose(plant, self._scratch, com_height_m, foot_y_m, model_instance=self._instance)
        q0[self._joint_q] = np.clip(q0[self._joint_q], self._joint_lower, self._joint_upper)
        self._q0 = q0
        # Compile (or load from numba's cache) the tick's kernel now rather than in the first tick, for the
        # argument types of the tick: the Context's state as read-only arrays, the inputs as arrays.
        com0, left0, right0 = self.forward_kinematics(q0)
        state = np.concatenate([q0, q0])
        state.flags.writeable = False
        # foot_yaws / sole_pitch unconnected: the identity targets (Rz(0) = Ry(0) = I exactly).  Writeable
        # (never written) like the input ports' arrays, so connected or not the tick runs the one compiled
        # specialization.
        self._no_yaws = np.zeros(2)
        self._level = np.zeros(2)  # the soles' pitch or roll while that input is unconnected
        ik_tick(self._tree_fields, self._tasks_fields, state, com0, np.concatenate([left0, right0]), True, True,
                self._no_yaws, self._level, self._level)

        self.desired_com_input = self.DeclareVectorInputPort("desired_com", 3)
        self.foot_positions_input = self.DeclareVectorInputPort("foot_positions", 6)
        self.support_input = self.DeclareVectorInputPort("support", SUPPORT_SIZE)
        self.foot_yaws_input = self.DeclareVectorInputPort("foot_yaws", 2)
        self.sole_pitch_input = self.DeclareVectorInputPort("sole_pitch", 2)
        self.sole_roll_input = self.DeclareVectorInputPort("sole_roll", 2)
        # [q, q_prev]: the solution of the last tick and the one before it (with q it extrapolates the warm start).
        self._q_index = self.DeclareDiscreteState(BasicVector(np.concatenate([q0, q0])))
        # [unreachable now (0/1), worst residual of the episode (m), episode start (s)]
        self._status_index = self.DeclareDiscreteState(BasicVector([0.0, 0.0, 0.0]))
        self._solution_size = self._nq + 3
        self._solution_cache = self.DeclareCacheEntry(
            "ik_solution",
            ValueProducer(allocate=lambda: AbstractValue.Make(np.zeros(self._solution_size)),
                          calc=self._calc_solution),
            # Every input (foot_yaws and sole_pitch too) and q: each output is the solve of the current inputs.
            prerequisites_of_calc={self.xd_ticket(), self.all_input_ports_ticket()})
        deps = {self._solution_cache.ticket()}
        self.mighty_positions_output = self.DeclareVectorOutputPort(
            "mighty_positions", self._nq, self._calc_positions, prerequisites_of_calc=deps)
        self.com_error_output = self.DeclareVectorOutputPort(
            "com_error", 1, self._calc_com_error, prerequisites_of_calc=deps)
        self.foot_error_output = self.DeclareVectorOutputPort(
            "foot_error", 1, self._calc_foot_error, prerequisites_of_calc=deps)
        self.residuals_output = self.DeclareVectorOutputPort(
            "residuals", 2, self._calc_residuals, prerequisites_of_calc=deps)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    # ----------------------------------------------------------------- public
    @property
    def plant(self) -> MultibodyPlant:
        """The plant whose positions ``mighty_positions`` holds (read-only use)."""
        return self._plant

    def initial_positions(self) -> np.ndarray:
        """The standing pose the state starts from (a copy)."""
        return self._q0.copy()

    def joint_limits(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(position indices in q, lower, upper) of mighty's 20 revolute joints (rad)."""
        return self._joint_q.copy(), self._joint_lower.copy(), self._joint_upper.copy()

    def set_positions(self, context, q) -> None:
        """Overwrites the stored q (warm start) in this system's ``context``."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self._nq,) or not np.all(np.isfinite(q)):
            raise ConfigError(f"IkObserver.set_positions: needs {self._nq} finite values")
        q = q.copy()
        q[self._quat] /= np.linalg.norm(q[self._quat])
        q[self._joint_q] = np.clip(q[self._joint_q], self._joint_lower, self._joint_upper)
        context.get_mutable_discrete_state(self._q_index).SetFromVector(np.concatenate([q, q]))

    def forward_kinematics(self, q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(COM (3), left sole position (3), right sole position (3)) of q, m, world."""
        plant, ctx = self._plant, self._scratch
        plant.SetPositions(ctx, np.asarray(q, dtype=float))
        com = plant.CalcCenterOfMassPositionInWorld(ctx, [self._instance])
        return (com, self._left.CalcPoseInWorld(ctx).translation(),
                self._right.CalcPoseInWorld(ctx).translation())

    # --------------------------------------------------------------- the solve
    def solve(self, q_start, desired_com, foot_positions, grounded=(True, True), foot_yaws=(0.0, 0.0),
              sole_pitch=(0.0, 0.0), sole_roll=(0.0, 0.0)):
        """IK from q_start: (q, com error (m), foot error (m), orientation error (rad)).

        Pure (:func:`~simreg_drake.core.rate_resolver.ik_solve`).  ``grounded``: which
        soles are on the ground (the other weighs ``swing_weight``); ``foot_yaws``
        and ``sole_pitch`` (rad, left, right): the soles' yaws and pitches, as
        the inputs of those names.
        """
        yaws = target_yaws(np.asarray(foot_yaws, dtype=float).reshape(2))
        pitches = np.zeros(3)
        pitches[0:2] = np.asarray(sole_pitch, dtype=float).reshape(2)
        rolls = np.zeros(3)
        rolls[0:2] = np.asarray(sole_roll, dtype=float).reshape(2)
        out = ik_solve(self._tree, self._tasks, np.array(q_start, dtype=float),
                       np.asarray(desired_com, dtype=float), np.asarray(foot_positions, dtype=float),
                       bool(grounded[0]), bool(grounded[1]), yaws, pitches, rolls)
        nq = self._nq
        return out[:nq], float(out[nq]), float(out[nq + 1]), float(out[nq + 2])

    # ------------------------------------------------------------- callbacks
    def _grounded(self, context):
        if not self.support_input.HasValue(context):
            return (True, True)
        return Support(*self.support_input.Eval(context).tolist()).grounded()

    def _foot_yaws(self, context):
        if not self.foot_yaws_input.HasValue(context):
            return self._no_yaws
        return self.foot_yaws_input.Eval(context)

    def _sole_pitch(self, context):
        if not self.sole_pitch_input.HasValue(context):
            return self._level
        return self.sole_pitch_input.Eval(context)

    def _sole_roll(self, context):
        if not self.sole_roll_input.HasValue(context):
            return self._level
        return self.sole_roll_input.Eval(context)

    def _calc_solution(self, context, value):
        left, right = self._grounded(context)
        value.set_value(ik_tick(
            self._tree_fields, self._tasks_fields, context.get_discrete_state(self._q_index).get_value(),
            self.desired_com_input.Eval(context), self.foot_positions_input.Eval(context), left, right,
            self._foot_yaws(context), self._sole_pitch(context), self._sole_roll(context)))

    def warm_start(self, context) -> np.ndarray:
        """The tick's first guess: q + (q - q_prev), the last two solutions extrapolated (within the limits).

        Targets that move smoothly then need about one Newton step a tick
        instead of two; the solution is the same to the tolerance.
        """
        x = context.get_discrete_state(self._q_index).get_value()
        return warm_start(self._tasks, x[:self._nq], x[self._nq:])

    def _solution(self, context) -> np.ndarray:
        return self._solution_cache.Eval(context)

    def _calc_positions(self, context, output):
        output.SetFromVector(self._solution(context)[:self._nq])

    def _calc_com_error(self, context, output):
        output.SetAtIndex(0, self._solution(context)[self._nq])

    def _calc_foot_error(self, context, output):
        output.SetAtIndex(0, self._solution(context)[self._nq + 1])

    def _calc_residuals(self, context, output):
        output.SetFromVector(self._solution(context)[self._nq:self._nq + 2])

    def _update(self, context, discrete_state):
        sol = self._solution(context)
        nq = self._nq
        com_err, foot_err, ori_err = sol[nq:].tolist()
        x = np.empty(2 * nq)
        x[:nq] = sol[:nq]
        x[nq:] = context.get_discrete_state(self._q_index).get_value()[:nq]
        discrete_state.get_mutable_vector(self._q_index).SetFromVector(x)
        residual = max(com_err, foot_err, ori_err * self._ori_len)
        status = context.get_discrete_state(self._status_index).get_value().tolist()
        if residual <= self._unreachable and status[0] < 0.5:
            return  # reachable, as the tick before (the status stays (0, 0, 0)): nothing more to write
        t = context.get_time()
        if residual > self._unreachable:
            if status[0] < 0.5:
                what = ("the targets are not finite" if not math.isfinite(residual) else
                        f"residual COM {1e3 * com_err:.1f} mm, soles {1e3 * foot_err:.1f} mm, "
                        f"orientation {math.degrees(ori_err):.2f} deg")
                warnings.warn(IkUnreachableWarning(
                    f"IkObserver '{self.get_name()}': desired COM/feet out of mighty's reach at "
                    f"t = {t:.3f} s ({what}; tolerance {1e3 * self._unreachable:g} mm); "
                    f"holding the nearest pose within the joint limits"), stacklevel=2)
                status = (1.0, residual, t)
            else:
                status = (1.0, max(status[1], residual), status[2])
        else:
            _LOG.info("IkObserver '%s': targets reachable again at t = %.3f s after %.3f s; "
                      "worst residual %.1f mm", self.get_name(), t, t - status[2], 1e3 * status[1])
            status = (0.0, 0.0, 0.0)
        discrete_state.get_mutable_vector(self._status_index).SetFromVector(status)
