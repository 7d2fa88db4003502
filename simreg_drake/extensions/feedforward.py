"""Beyond the paper: inverse-dynamics feed-forward torques for mighty's servos (``full_body.feedforward``)."""

import math

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable, MultibodyForces
from pydrake.systems.framework import BasicVector, LeafSystem

from ..core.gait import SUPPORT_SIZE, Support
from ..core.polygon import project_edges, sole_edges
from ..plants import mighty


def _cross(a, b):
    """a x b for 3-vectors (numpy's cross costs more than the arithmetic)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


class InverseDynamicsFeedForward(LeafSystem):
    """Feed-forward joint torques of the desired motion; optionally the ZMP offset of its angular momentum.

    Beyond the paper (``full_body.feedforward``).  Every control tick, at the
    IK's pose q (``mighty_positions``):

    * the generalized velocity and acceleration of the desired motion are
      resolved from the IK's task signals, not differentiated from q (the
      IK's iterations add noise there): with J the IK's 18 x 18 task
      Jacobian (COM, soles, torso orientation; the arms are fixed),
      v = J^-1 xdot and vdot = J^-1 (xddot - Jdot v), xdot and xddot the
      backward differences of the desired COM and sole positions (the
      orientation tasks are constant);
    * the inverse dynamics M vdot + C v - tau_g of that motion must be
      balanced on the floating base by the ground: the wrench of the one
      grounded sole, or in double support the pair of sole wrenches
      nearest (least squares, moments over ``moment_length_m``) to a split
      after the desired ZMP (the share of each foot falls with the desired
      ZMP's distance from its sole; each foot's centre of pressure follows
      the ZMP's offset from the feet's weighted midpoint).  Every centre of
      pressure asked of a foot stays ``cop_margin_m`` inside the real sole
      and within what its ankle motors hold (``ankle_torque_use`` of their
      stall torques: mighty's left ankle pitch, 2.8 N m, holds the robot's
      weight at most 5 cm ahead of the ankle);
    * where the IK misses its targets by more than ``ik_tolerance_m``
      (``ik_error`` = [COM error, sole error], e.g. a leg at its reach) its
      pose does not follow the task signals: gravity only that tick;
    * ``actuation`` = the joint rows of the inverse dynamics minus the
      joint torques of the ground wrenches, within the effort limits;
    * ``zmp_offset`` = (dL_y/dt, -dL_x/dt) / (m g), L the angular momentum
      about the COM of the desired motion: the ZMP shift that L causes
      with the sign that, added to the desired ZMP driving the IP observer,
      makes the desired COM compensate it (``full_body.momentum_compensation``).

    Outputs come from the discrete state (one tick behind the inputs, like
    the servo targets).  ``plant`` is a finalized plant of mighty alone
    (:func:`~simreg_drake.plants.mighty.make_mighty_plant`, the IK's q
    layout); a scratch context of it is fully overwritten before use.
    ``gravity_mps2`` g; updated every ``period_s``.

    .. pydrake_system::

        name: InverseDynamicsFeedForward
        input_ports:
        - mighty_positions
        - desired_com
        - foot_positions
        - support
        - desired_zmp
        - ik_error
        output_ports:
        - actuation
        - zmp_offset
    """

    def __init__(self, plant, *, gravity_mps2: float, period_s: float, cop_margin_m: float = 0.006,
                 moment_length_m: float = 0.05, momentum_filter_s: float = 0.005, ankle_torque_use: float = 0.85,
                 ik_tolerance_m: float = 1e-3):
        super().__init__()
        self._plant = plant
        self._ctx = plant.CreateDefaultContext()
        self._period = period_s
        self._world = plant.world_frame()
        self._soles = [plant.GetFrameByName(mighty.SOLE_FRAMES[side]) for side in ("left", "right")]
        torso = plant.GetBodyByName(mighty.TORSO_BODY)
        self._torso = torso.body_frame()
        vb = torso.floating_velocities_start_in_v()
        self._base = np.arange(vb, vb + 6)
        legs = [plant.GetJointByName(n) for n in mighty.LEFT_LEG_JOINTS + mighty.RIGHT_LEG_JOINTS]
        self._cols = np.array(list(self._base) + [j.velocity_start() for j in legs])
        self._B = plant.MakeActuationMatrix()
        self._nq, self._nv, self._nu = plant.num_positions(), plant.num_velocities(), plant.num_actuators()
        self._limits = np.array([plant.get_joint_actuator(i).effort_limit()
                                 for i in plant.GetJointActuatorIndices()])
        self._mg = plant.CalcTotalMass(self._ctx) * gravity_mps2
        self._sole = (mighty.SOLE_TOE_M, mighty.SOLE_HEEL_M, mighty.SOLE_HALF_WIDTH_M)
        m = cop_margin_m
        self._cop_box = (mighty.SOLE_TOE_M - m, mighty.SOLE_HEEL_M - m, mighty.SOLE_HALF_WIDTH_M - m)
        # The ankle motors' stall torques bound each foot's centre of pressure too (mighty's left
        # ankle pitch, 2.8 N m, holds it at most 5 cm ahead of the ankle under the robot's weight).
        self._ankle_limits = []
        for side in ("left", "right"):
            pitch, roll = (plant.GetJointActuatorByName(f"{side}_ankle_{j}_motor").effort_limit()
                           for j in ("flexion", "abduction"))
            self._ankle_limits.append((ankle_torque_use * pitch, ankle_torque_use * roll))
        self._ik_tolerance = ik_tolerance_m
        scale = np.array([1.0 / moment_length_m] * 3 + [1.0] * 3)
        self._weights = np.concatenate([scale, scale]) ** -2
        self._filter = min(1.0, self._period / momentum_filter_s)
        self.mighty_positions_input = self.DeclareVectorInputPort("mighty_positions", self._nq)
        self.desired_com_input = self.DeclareVectorInputPort("desired_com", 3)
        self.foot_positions_input = self.DeclareVectorInputPort("foot_positions", 6)
        self.support_input = self.DeclareVectorInputPort("support", SUPPORT_SIZE)
        self.desired_zmp_input = self.DeclareVectorInputPort("desired_zmp", 2)
        self.ik_error_input = self.DeclareVectorInputPort("ik_error", 2)
        # [task (9), task rate (9), L (3), dL/dt (3), actuation (nu), zmp offset (2), ticks seen (1)]
        self._u0 = 24
        self._state_index = self.DeclareDiscreteState(BasicVector(np.zeros(24 + self._nu + 3)))
        deps = {self.xd_ticket()}
        self.actuation_output = self.DeclareVectorOutputPort(
            "actuation", self._nu, self._calc_actuation, prerequisites_of_calc=deps)
        self.zmp_offset_output = self.DeclareVectorOutputPort(
            "zmp_offset", 2, self._calc_offset, prerequisites_of_calc=deps)
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._update)

    def _calc_actuation(self, context, output):
        x = context.get_discrete_state(self._state_index).get_value()
        output.SetFromVector(x[self._u0:self._u0 + self._nu])

    def _calc_offset(self, context, output):
        x = context.get_discrete_state(self._state_index).get_value()
        output.SetFromVector(x[self._u0 + self._nu:self._u0 + self._nu + 2])

    def _task_jacobian(self, ctx):
        J_com, J_l, J_r, J_b = mighty.task_jacobians(self._plant, ctx, self._soles, self._torso)
        return np.vstack([J_com, J_l, J_r, J_b[0:3]])[:, self._cols], (J_l, J_r)

    def _task_bias(self, ctx):
        plant, W, kV = self._plant, self._world, JacobianWrtVariable.kV
        b_l = plant.CalcBiasSpatialAcceleration(ctx, kV, self._soles[0], np.zeros(3), W, W)
        b_r = plant.CalcBiasSpatialAcceleration(ctx, kV, self._soles[1], np.zeros(3), W, W)
        b_b = plant.CalcBiasSpatialAcceleration(ctx, kV, self._torso, np.zeros(3), W, W)
        return np.concatenate([plant.CalcBiasCenterOfMassTranslationalAcceleration(ctx, kV, W, W),
                               b_l.rotational(), b_l.translational(), b_r.rotational(), b_r.translational(),
                               b_b.rotational()])

    @staticmethod
    def _task_vector(x9):
        z = np.zeros(3)
        return np.concatenate([x9[0:3], z, x9[3:6], z, x9[6:9], z])

    def _update(self, context, discrete_state):
        x = context.get_discrete_state(self._state_index).get_value().copy()
        plant, ctx, T = self._plant, self._ctx, self._period
        task = np.concatenate([self.desired_com_input.Eval(context), self.foot_positions_input.Eval(context)])
        seen = x[-1]
        rate = (task - x[0:9]) / T if seen >= 1 else np.zeros(9)
        accel = (rate - x[9:18]) / T if seen >= 2 else np.zeros(9)
        plant.SetPositions(ctx, self.mighty_positions_input.Eval(context))
        plant.SetVelocities(ctx, np.zeros(self._nv))
        J, (J_l, J_r) = self._task_jacobian(ctx)
        v = np.zeros(self._nv)
        a = np.zeros(self._nv)
        try:
            J_inv = np.linalg.inv(J)
            v[self._cols] = J_inv @ self._task_vector(rate)
            plant.SetVelocities(ctx, v)
            a[self._cols] = J_inv @ (self._task_vector(accel) - self._task_bias(ctx))
        except np.linalg.LinAlgError:
            v[:] = 0.0
            a[:] = 0.0
        # Where the IK falls short of its targets (a leg at its reach), its pose does not follow the
        # task signals and their derivatives do not apply: gravity only.
        if (not (np.all(np.isfinite(v)) and np.all(np.isfinite(a)))
                or max(self.ik_error_input.Eval(context)) > self._ik_tolerance):
            v[:] = 0.0
            a[:] = 0.0
        plant.SetVelocities(ctx, v)
        forces = MultibodyForces(plant)
        plant.CalcForceElementsContribution(ctx, forces)  # gravity
        tau = plant.CalcInverseDynamics(ctx, a, forces)
        grounded = Support(*self.support_input.Eval(context).tolist()).grounded()
        base = tau[self._base]
        if grounded[0] and grounded[1]:
            J_c = np.vstack([J_l, J_r])
            wrench = self._double_support_wrench(ctx, (J_l, J_r), base, self.desired_zmp_input.Eval(context))
        else:
            k = 0 if grounded[0] else 1
            J_c = (J_l, J_r)[k]
            wrench = self._clip_cop(ctx, k, np.linalg.solve(J_c[:, self._base].T, base))
        u = self._B.T @ (tau - J_c.T @ wrench)
        u = np.clip(u, -self._limits, self._limits) if np.all(np.isfinite(u)) else np.zeros(self._nu)
        com = plant.CalcCenterOfMassPositionInWorld(ctx)
        L = plant.CalcSpatialMomentumInWorldAboutPoint(ctx, com).rotational()
        Ldot = x[21:24] + self._filter * ((L - x[18:21]) / T - x[21:24]) if seen >= 2 else np.zeros(3)
        offset = np.array([Ldot[1], -Ldot[0]]) / self._mg
        if not np.all(np.isfinite(offset)):
            offset[:] = 0.0
        x[0:9], x[9:18], x[18:21], x[21:24] = task, rate, L, Ldot
        x[self._u0:self._u0 + self._nu] = u
        x[self._u0 + self._nu:self._u0 + self._nu + 2] = offset
        x[-1] = min(seen + 1.0, 3.0)
        discrete_state.get_mutable_vector(self._state_index).SetFromVector(x)

    def _cop_limits(self, k, normal_force):
        """(toe, heel, side) reach (m) of foot k's centre of pressure: the sole's margin box, the ankle's torque."""
        toe, heel, side = self._cop_box
        if normal_force > 1e-6:
            pitch, roll = self._ankle_limits[k]
            toe, heel, side = (min(toe, pitch / normal_force), min(heel, pitch / normal_force),
                               min(side, roll / normal_force))
        return toe, heel, side

    def _clip_cop(self, ctx, k, wrench):
        """The single-support wrench with its centre of pressure kept within :meth:`_cop_limits`."""
        p = self._soles[k].CalcPoseInWorld(ctx).translation()
        M, F = wrench[0:3], wrench[3:6]
        if F[2] <= 1e-6:
            return wrench
        cx = p[0] + (-M[1] - p[2] * F[0]) / F[2]
        cy = p[1] + (M[0] - p[2] * F[1]) / F[2]
        toe, heel, side = self._cop_limits(k, F[2])
        kx = min(max(cx, p[0] - heel), p[0] + toe)
        ky = min(max(cy, p[1] - side), p[1] + side)
        if kx == cx and ky == cy:
            return wrench
        m = _cross((kx - p[0], ky - p[1], -p[2]), F)
        m[2] = M[2]
        return np.concatenate([m, F])

    def _double_support_wrench(self, ctx, jacobians, base, zmp):
        """Both sole wrenches balancing the base, nearest to a split after the desired ZMP."""
        p = [f.CalcPoseInWorld(ctx).translation() for f in self._soles]
        A = np.hstack([jacobians[0][:, self._base].T, jacobians[1][:, self._base].T])  # 6 x 12
        F = np.linalg.solve(A[:, 0:6], base)[3:6]  # the total force (the same on either foot)
        distance = []
        for pk in p:
            nx, ny = project_edges(sole_edges(pk[0], pk[1], *self._sole), zmp[0], zmp[1])
            distance.append(math.hypot(zmp[0] - nx, zmp[1] - ny))
        total = distance[0] + distance[1]
        share = (0.5, 0.5) if total <= 1e-12 else (distance[1] / total, distance[0] / total)
        offset = np.asarray(zmp[0:2]) - (share[0] * p[0][0:2] + share[1] * p[1][0:2])
        preferred = np.zeros(12)
        for k in (0, 1):
            Fk = share[k] * F
            cx, cy = project_edges(sole_edges(p[k][0], p[k][1], *self._cop_limits(k, Fk[2])),
                                   p[k][0] + offset[0], p[k][1] + offset[1])
            preferred[6 * k:6 * k + 3] = _cross((cx - p[k][0], cy - p[k][1], -p[k][2]), Fk)
            preferred[6 * k + 3:6 * k + 6] = Fk
        W = self._weights
        correction = np.linalg.solve((A * W) @ A.T, base - A @ preferred)
        return preferred + W * (A.T @ correction)
