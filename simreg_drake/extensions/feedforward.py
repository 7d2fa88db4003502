"""Beyond the paper: inverse-dynamics feed-forward torques for mighty's servos (``full_body.feedforward``)."""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from ..core.feedforward_torques import MEMORY_SIZE, FeedForwardModel, feedforward_update
from ..core.gait import SUPPORT_SIZE
from ..errors import ConfigError
from ..plants import mighty
from ..plants.kinematic_model import kinematic_tree, tree_frame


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
    layout): its constants are read once into the compiled kernel
    :func:`~simreg_drake.core.feedforward_torques.feedforward_update`, which computes
    the whole update (its Jacobians, bias terms, inverse dynamics and
    momentum are those of Drake's ``MultibodyPlant`` calls, see
    :mod:`~simreg_drake.core.kinematic_tree`) in one call a tick.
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
        self._period = period_s
        torso = plant.GetBodyByName(mighty.TORSO_BODY)
        vb = torso.floating_velocities_start_in_v()
        legs = [plant.GetJointByName(n) for n in mighty.LEFT_LEG_JOINTS + mighty.RIGHT_LEG_JOINTS]
        self._nq, self._nv, self._nu = plant.num_positions(), plant.num_velocities(), plant.num_actuators()
        B = plant.MakeActuationMatrix()  # nv x nu, one 1 per column: u_i acts on velocity actuated[i]
        actuated = np.argmax(B, axis=0)
        if not np.array_equal(B[actuated, np.arange(self._nu)], np.ones(self._nu)) or abs(B.sum() - self._nu) > 0:
            raise ConfigError("InverseDynamicsFeedForward plant: its actuation matrix must select one velocity "
                              "per actuator")
        ctx = plant.CreateDefaultContext()
        # The ankle motors' stall torques bound each foot's centre of pressure too (mighty's left
        # ankle pitch, 2.8 N m, holds it at most 5 cm ahead of the ankle under the robot's weight).
        ankle = [[ankle_torque_use * plant.GetJointActuatorByName(f"{side}_ankle_{j}_motor").effort_limit()
                  for j in ("flexion", "abduction")] for side in ("left", "right")]
        scale = np.array([1.0 / moment_length_m] * 3 + [1.0] * 3)
        self._tree, index = kinematic_tree(plant)
        frames = [tree_frame(plant, index, f) for f in
                  [plant.GetFrameByName(mighty.SOLE_FRAMES[side]) for side in ("left", "right")] + [torso.body_frame()]]
        m = cop_margin_m
        self._model = FeedForwardModel(
            frame_body=np.array([f[0] for f in frames], dtype=np.int64),
            frame_R=np.array([f[1] for f in frames]), frame_p=np.array([f[2] for f in frames]),
            cols=np.array(list(range(vb, vb + 6)) + [j.velocity_start() for j in legs], dtype=np.int64),
            base=np.arange(vb, vb + 6, dtype=np.int64), actuated=actuated.astype(np.int64),
            effort_limits=np.array([plant.get_joint_actuator(i).effort_limit()
                                    for i in plant.GetJointActuatorIndices()]),
            sole=np.array([mighty.SOLE_TOE_M, mighty.SOLE_HEEL_M, mighty.SOLE_HALF_WIDTH_M]),
            cop_box=np.array([mighty.SOLE_TOE_M - m, mighty.SOLE_HEEL_M - m, mighty.SOLE_HALF_WIDTH_M - m]),
            ankle_limits=np.array(ankle), wrench_weights=np.concatenate([scale, scale]) ** -2,
            period_s=float(period_s), momentum_filter=min(1.0, period_s / momentum_filter_s),
            ik_tolerance_m=float(ik_tolerance_m), weight_n=float(plant.CalcTotalMass(ctx) * gravity_mps2))
        self._fields = (tuple(self._tree), tuple(self._model))
        # Compile (or load from numba's cache) the tick's kernel now rather than in the first tick, for the
        # argument types of the tick: the Context's state a read-only array, the inputs arrays.
        state = np.zeros(MEMORY_SIZE)
        state.flags.writeable = False
        support = np.zeros(SUPPORT_SIZE)
        feedforward_update(*self._fields, state, np.zeros(3), np.zeros(6), plant.GetPositions(ctx), support,
                           np.zeros(2), np.zeros(2))
        self.mighty_positions_input = self.DeclareVectorInputPort("mighty_positions", self._nq)
        self.desired_com_input = self.DeclareVectorInputPort("desired_com", 3)
        self.foot_positions_input = self.DeclareVectorInputPort("foot_positions", 6)
        self.support_input = self.DeclareVectorInputPort("support", SUPPORT_SIZE)
        self.desired_zmp_input = self.DeclareVectorInputPort("desired_zmp", 2)
        self.ik_error_input = self.DeclareVectorInputPort("ik_error", 2)
        # The update's memory [task (9), task rate (9), L (3), dL/dt (3), ticks seen (1)], and the outputs as
        # state of their own (state output ports: no Python call to read them).
        self._memory_index = self.DeclareDiscreteState(BasicVector(np.zeros(MEMORY_SIZE)))
        self._actuation_index = self.DeclareDiscreteState(BasicVector(np.zeros(self._nu)))
        self._offset_index = self.DeclareDiscreteState(BasicVector(np.zeros(2)))
        self.actuation_output = self.DeclareStateOutputPort("actuation", self._actuation_index)
        self.zmp_offset_output = self.DeclareStateOutputPort("zmp_offset", self._offset_index)
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._update)

    def _update(self, context, discrete_state):
        x = feedforward_update(*self._fields, context.get_discrete_state(self._memory_index).get_value(),
                               self.desired_com_input.Eval(context), self.foot_positions_input.Eval(context),
                               self.mighty_positions_input.Eval(context), self.support_input.Eval(context),
                               self.desired_zmp_input.Eval(context), self.ik_error_input.Eval(context))
        m, n = MEMORY_SIZE, MEMORY_SIZE + self._nu
        discrete_state.get_mutable_vector(self._memory_index).SetFromVector(x[:m])
        discrete_state.get_mutable_vector(self._actuation_index).SetFromVector(x[m:n])
        discrete_state.get_mutable_vector(self._offset_index).SetFromVector(x[n:])
