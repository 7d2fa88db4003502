"""Beyond the paper: the controller's measurements from mighty's sensors (``full_body.sensors``).

The paper's simulation feeds the controller the pendulum's exact state;
the full body without sensors feeds it the plant's exact COM state.  A
real mighty measures its joint angles, its torso's attitude and its feet's
forces (:mod:`~simreg_drake.plants.sensors`); :class:`KinematicStateEstimator`
turns them into what the controller reads:

* **Where the robot is: leg odometry.**  The pivot sole (the gait state's
  pivot foot: the stance foot, and the landed foot from touchdown on) is
  taken to stand still where it was estimated to be when it became the
  pivot; the torso's pose follows from the measured attitude (orientation)
  and the nominal kinematics of the measured joint angles from that sole
  (position).  When the pivot changes, the new pivot's position is the
  current estimate's, so the estimate is continuous and a foot's landing
  error is measured through the legs' kinematics.
* **The COM position and the soles' positions**: the nominal model's
  kinematics at that pose (the controller does not know the plant's
  model errors).
* **The feet's forces**: each foot's measured normal force, its contact
  (normal force above the contact threshold, or five standard deviations
  of the force noise when that is more, so noise alone never lands a
  foot), and the measured ZMP: each loaded foot's centre of pressure from
  its measured moments, placed by the estimated sole pose, weighted by its
  normal force.

The COM velocity comes from :class:`~simreg_drake.extensions.com_filter.ComKalmanFilter`
on this COM position and this ZMP.
"""

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from ..core.gait import GAIT_STATE_SIZE, GaitState
from ..errors import ConfigError
from ..plants import mighty
from ..plants.sensors import JOINTS, KINEMATIC_SIZE, QUATERNION, WRENCH_SIZE


class KinematicStateEstimator(LeafSystem):
    """COM position, soles' positions, feet's forces, contact and ZMP from mighty's sensors (module docstring).

    ``plant``: a finalized plant of mighty alone, the nominal model
    (:func:`~simreg_drake.plants.mighty.make_mighty_plant`); its scratch
    context is fully overwritten before each use.  Inputs
    ``kinematic_measurement`` (joint angles and attitude, as
    :class:`~simreg_drake.plants.sensors.RobotSensors` gives them),
    ``wrench_measurement`` (the feet's [F_z, M_x, M_y] in their sole frames)
    and ``gait_state`` (the pivot foot).  Discrete state [pivot foot, its sole
    origin's world position (3)], updated every ``period_s``; it starts on
    ``initial_pivot`` (0 left, 1 right) at ``initial_pivot_position`` (m).
    Outputs (world, m, N), pure functions of the state and the
    measurements: ``com_position`` (3), ``sole_positions`` (6) (of the
    kinematic measurement only),
    ``measured_zmp`` (2, NaN with no foot loaded), ``foot_normal_forces``
    (2), ``foot_contact`` (2, 1/0).

    .. pydrake_system::

        name: KinematicStateEstimator
        input_ports:
        - kinematic_measurement
        - wrench_measurement
        - gait_state
        output_ports:
        - com_position
        - sole_positions
        - measured_zmp
        - foot_normal_forces
        - foot_contact
    """

    def __init__(self, plant, *, period_s: float, initial_pivot: int, initial_pivot_position,
                 contact_threshold_n: float, force_noise_n: float = 0.0):
        super().__init__()
        if initial_pivot not in (0, 1):
            raise ConfigError(f"KinematicStateEstimator initial_pivot: must be 0 (left) or 1 (right), got {initial_pivot}")
        p0 = np.asarray(initial_pivot_position, dtype=float)
        if p0.shape != (3,) or not np.all(np.isfinite(p0)):
            raise ConfigError(f"KinematicStateEstimator initial_pivot_position: needs 3 finite values (m), got {p0}")
        if not (math.isfinite(contact_threshold_n) and contact_threshold_n > 0):
            raise ConfigError(f"KinematicStateEstimator contact_threshold_n: must be > 0 N, got {contact_threshold_n}")
        self._plant = plant
        self._ctx = plant.CreateDefaultContext()
        instance = plant.GetModelInstanceByName(mighty.MODEL_NAME)
        self._instance = instance
        torso = plant.GetBodyByName(mighty.TORSO_BODY, instance)
        qb = torso.floating_positions_start()
        self._quat = slice(qb, qb + 4)
        self._pos = slice(qb + 4, qb + 7)
        self._joint_q = np.array([plant.GetJointByName(n, instance).position_start() for n in mighty.JOINT_NAMES])
        self._soles = [plant.GetFrameByName(mighty.SOLE_FRAMES[s], instance) for s in ("left", "right")]
        self._q = plant.GetPositions(self._ctx)
        self._threshold = max(float(contact_threshold_n), 5.0 * float(force_noise_n))
        self.kinematic_measurement_input = self.DeclareVectorInputPort("kinematic_measurement", KINEMATIC_SIZE)
        self.wrench_measurement_input = self.DeclareVectorInputPort("wrench_measurement", WRENCH_SIZE)
        self.gait_state_input = self.DeclareVectorInputPort("gait_state", GAIT_STATE_SIZE)
        self._state_index = self.DeclareDiscreteState(BasicVector([float(initial_pivot), *p0]))
        # One pass of kinematics a tick: [com (3), soles (6), the soles' poses (2 RigidTransforms), shift (3)].
        self.pose_cache = self.DeclareCacheEntry(
            "pose", ValueProducer(allocate=lambda: AbstractValue.Make((np.zeros(9), None, np.zeros(3))),
                                  calc=self._calc_pose),
            prerequisites_of_calc={self.xd_ticket(), self.kinematic_measurement_input.ticket()})
        # [zmp (2), forces (2), contact (2)].
        self.force_cache = self.DeclareCacheEntry(
            "forces", ValueProducer(allocate=lambda: AbstractValue.Make(np.zeros(6)), calc=self._calc_forces),
            prerequisites_of_calc={self.pose_cache.ticket(), self.wrench_measurement_input.ticket()})
        pose = {self.pose_cache.ticket()}
        deps = {self.force_cache.ticket()}
        self.com_position_output = self.DeclareVectorOutputPort(
            "com_position", 3, lambda c, o: o.SetFromVector(self.pose_cache.Eval(c)[0][0:3]),
            prerequisites_of_calc=pose)
        self.sole_positions_output = self.DeclareVectorOutputPort(
            "sole_positions", 6, lambda c, o: o.SetFromVector(self.pose_cache.Eval(c)[0][3:9]),
            prerequisites_of_calc=pose)
        self.measured_zmp_output = self.DeclareVectorOutputPort(
            "measured_zmp", 2, lambda c, o: o.SetFromVector(self.force_cache.Eval(c)[0:2]),
            prerequisites_of_calc=deps)
        self.foot_normal_forces_output = self.DeclareVectorOutputPort(
            "foot_normal_forces", 2, lambda c, o: o.SetFromVector(self.force_cache.Eval(c)[2:4]),
            prerequisites_of_calc=deps)
        self.foot_contact_output = self.DeclareVectorOutputPort(
            "foot_contact", 2, lambda c, o: o.SetFromVector(self.force_cache.Eval(c)[4:6]),
            prerequisites_of_calc=deps)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    @property
    def contact_threshold_n(self) -> float:
        """The normal force (N) above which a foot counts as on the ground."""
        return self._threshold

    def _kinematics(self, m):
        """(com (3), sole poses (2 RigidTransforms)) of the kinematic measurement m with the torso at the origin."""
        q = self._q
        quat = np.asarray(m[QUATERNION], dtype=float)
        norm = float(np.linalg.norm(quat))
        q[self._quat] = quat / norm if norm > 0.0 else (1.0, 0.0, 0.0, 0.0)
        q[self._pos] = 0.0
        q[self._joint_q] = m[JOINTS]
        self._plant.SetPositions(self._ctx, q)
        com = self._plant.CalcCenterOfMassPositionInWorld(self._ctx, [self._instance])
        return com, [f.CalcPoseInWorld(self._ctx) for f in self._soles]

    def _calc_pose(self, context, value):
        pivot, *p = context.get_discrete_state(self._state_index).get_value().tolist()
        com, soles = self._kinematics(self.kinematic_measurement_input.Eval(context))
        # The kinematics shifted so the pivot sole stands on its position.
        shift = np.asarray(p) - soles[int(pivot)].translation()
        out = np.empty(9)
        out[0:3] = com + shift
        for k in (0, 1):
            out[3 + 3 * k:6 + 3 * k] = soles[k].translation() + shift
        value.set_value((out, soles, shift))

    def _calc_forces(self, context, value):
        _, soles, shift = self.pose_cache.Eval(context)
        w = self.wrench_measurement_input.Eval(context)
        out = np.empty(6)
        total, zx, zy = 0.0, 0.0, 0.0
        for k in (0, 1):
            fz, mx, my = w[3 * k:3 * k + 3]
            out[2 + k] = fz
            loaded = fz > self._threshold
            out[4 + k] = 1.0 if loaded else 0.0
            if loaded:
                cop = soles[k].multiply(np.array([-my / fz, mx / fz, 0.0])) + shift
                total += fz
                zx += fz * cop[0]
                zy += fz * cop[1]
        out[0:2] = (zx / total, zy / total) if total > 0.0 else (math.nan, math.nan)
        value.set_value(out)

    def _update(self, context, discrete_state):
        pivot = int(round(context.get_discrete_state(self._state_index).GetAtIndex(0)))
        g = GaitState(*self.gait_state_input.Eval(context).tolist())
        new = g.pivot_foot
        if new == pivot:
            return
        est = self.pose_cache.Eval(context)[0]
        discrete_state.get_mutable_vector(self._state_index).SetFromVector(
            [float(new), *est[3 + 3 * new:6 + 3 * new]])
