"""mighty in Drake's full dynamics: the simulated regulator closing its loop on a MultibodyPlant.

The paper replays its walk kinematically ("the fullbody dynamics is not
considered"); here mighty's MultibodyPlant, with ground contact and
PD-servoed joints within their stall torques, is the plant, and the
controller reads back what the plant measures.

Status (issue 4): standing, and the 20 steps of
:func:`~simreg_drake.config.mighty_dynamic_walk_config` with their stop,
work (tests/test_full_body_groundwork.py; tests/test_full_body.py runs
four steps); strides of 0.08 m and more fall (the README, "Full-body
dynamics").  ``simreg-drake walk --model mighty-dynamic`` runs it.

Loop (every control tick, 1 kHz):

* ``com_estimator`` gives the measured COM state of the plant; the simulated
  regulator, the transitions and the foot planner feed back on it (as they
  feed back on the pendulum's state in the paper's simulation);
* the IP observer integrates the pendulum driven by the desired ZMP and is
  pulled toward the measured COM (``observer_bandwidth_radps``): its output,
  the desired COM, is what the IK follows, so the model and the measurement
  are reconciled there; with ``full_body.momentum_compensation`` the ZMP
  driving it is offset by the angular momentum of the desired motion;
* ``ik_observer`` turns the desired COM and feet into joint angles;
  ``joint_targets`` picks the 20 joint angles, ``joint_state_targets``
  (Drake's ``StateInterpolatorWithDiscreteDerivative``) adds their rates,
  and the plant's PD-controlled actuators track them, each within its
  effort limit (the URDF's stall torque); with ``full_body.feedforward``
  ``feedforward`` (:class:`InverseDynamicsFeedForward`) adds the inverse
  dynamics of the desired motion through the actuation input;
* ``contact_zmp`` measures the ZMP (centre of pressure of the contact
  forces) and which feet touch the ground; the gait transition lands the
  swinging foot on contact (``full_body.contact_touchdown_theta``);
* beyond the paper, ``foot_force_control`` (with
  ``full_body.force_difference_gain_m_per_ns``) moves the soles' height
  targets so the weight splits in double support as the desired ZMP asks,
  and ``stance_feedback`` (with ``full_body.stance_feedback``) corrects
  the swinging sole's target by the stance sole's measured offset, both
  between the controller's foot positions and the IK.

Contact: Drake's discrete SAP solver, point contact, a small sphere at each
sole corner (the sole boxes themselves are kept out of contact with the
ground, so the soles touch at their four corners, as flat soles on flat
ground do), Coulomb friction ``full_body.friction``.
"""

import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import (CollisionFilterDeclaration, GeometrySet, HalfSpace, Meshcat, Sphere)
from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams, Role
from pydrake.math import RigidTransform
from pydrake.multibody.meshcat import ContactVisualizer, ContactVisualizerParams
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.multibody.tree import JacobianWrtVariable, JointActuatorIndex, MultibodyForces, PdControllerGains
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import (MatrixGain, Multiplexer, StateInterpolatorWithDiscreteDerivative,
                                       VectorLogSink)

from . import mighty
from .com_estimator import ComEstimator
from .config import WalkConfig
from .contact_zmp import ContactZmpSensor
from .foot_force_control import FootForceDifferenceControl
from .stance_feedback import StanceFootFeedback
from .baseline_diagram import ZMP_PREVIEW_LOGGED_PORTS, controller_outputs
from .diagram import LOGGED_PORTS, WalkingDiagram, add_walking_controller
from .errors import ConfigError
from .ik_observer import IkObserver, make_mighty_plant
from .kernels import project_edges, sole_edges
from .markers import PushArrow, WalkMarkers, connect_walk_markers
from .mighty_diagram import IK_RESIDUAL_LOGGED_PORTS, set_replay_camera, validate_mighty_config
from .push import PushSpatialForce, validate_pushes
from .walk import WalkResult, add_push_events, simulate_walking

#: Extra ports logged by the full-body diagram: (log name, system name, port name).
FULL_BODY_LOGGED_PORTS = (
    ("measured_zmp", "contact_zmp", "measured_zmp"),
    ("foot_normal_forces", "contact_zmp", "foot_normal_forces"),
    ("com_position", "com_estimator", "com_position"),
)


def add_ground_and_sole_contacts(plant, config: WalkConfig):
    """Ground half space at z = 0 and four corner spheres under each sole; returns the sole box ids.

    Call before ``plant.Finalize()``; pass the returned sole bodies to
    :func:`exclude_sole_boxes_from_contact` afterwards.
    """
    fb = config.full_body
    friction = CoulombFriction(fb.friction, fb.friction)
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(), HalfSpace(), "ground", friction)
    r = fb.contact_sphere_radius_m
    bodies = []
    for side in ("left", "right"):
        frame = plant.GetFrameByName(mighty.SOLE_FRAMES[side])
        body = frame.body()
        bodies.append(body)
        X_BF = frame.GetFixedPoseInBodyFrame()
        for dx in (mighty.SOLE_TOE_M - r, -mighty.SOLE_HEEL_M + r):
            for dy in (mighty.SOLE_HALF_WIDTH_M - r, -(mighty.SOLE_HALF_WIDTH_M - r)):
                plant.RegisterCollisionGeometry(
                    body, X_BF.multiply(RigidTransform([dx, dy, r])), Sphere(r),
                    f"{side}_sole_corner_{dx:+.4f}_{dy:+.4f}", friction)
    return bodies


def exclude_sole_boxes_from_contact(scene_graph, plant, sole_bodies) -> None:
    """Keeps the sole boxes out of contact with the ground (the corner spheres carry the soles).

    Call after ``plant.Finalize()``.
    """
    inspector = scene_graph.model_inspector()
    boxes = [g for body in sole_bodies for g in plant.GetCollisionGeometriesForBody(body)
             if not isinstance(inspector.GetShape(g), Sphere)]
    ground = plant.GetCollisionGeometriesForBody(plant.world_body())
    scene_graph.collision_filter_manager().Apply(
        CollisionFilterDeclaration().ExcludeBetween(GeometrySet(boxes), GeometrySet(ground)))


def add_mighty_dynamic_plant(builder: DiagramBuilder, config: WalkConfig):
    """mighty's finalized discrete MultibodyPlant of the full-body model: (plant, scene_graph, instance).

    ``full_body.time_step_s``, SAP, point contact on the sole corner spheres
    (:func:`add_ground_and_sole_contacts`), PD-controlled actuators
    (``full_body.kp_nm_per_rad`` / ``kd_nms_per_rad``).

    Output ports not sampled (``use_sampled_output_ports=False``): the
    plant steps in the same discrete update as the controller, so every
    block of a tick reads the same measured state x_k.  Sampled, the plant
    stepped first (an unrestricted update) and the controller's update
    then read x_k+1, so the IK solved twice a tick (once for the servos
    from x_k, once for its own state from x_k+1); the contact results are
    now those of the step being taken (computed once, shared with it).
    """
    fb = config.full_body
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=fb.time_step_s, discrete_contact_approximation="sap",
                             contact_model="point", use_sampled_output_ports=False), builder)
    instance = mighty.add_mighty(plant, urdf_path=config.mighty_urdf)
    sole_bodies = add_ground_and_sole_contacts(plant, config)
    for i in range(plant.num_actuators()):
        plant.get_mutable_joint_actuator(JointActuatorIndex(i)).set_controller_gains(
            PdControllerGains(p=fb.kp_nm_per_rad, d=fb.kd_nms_per_rad))
    plant.Finalize()
    exclude_sole_boxes_from_contact(scene_graph, plant, sole_bodies)
    return plant, scene_graph, instance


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
    the servo targets).  A scratch plant context of mighty alone is fully
    overwritten before use.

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

    def __init__(self, config: WalkConfig, *, cop_margin_m: float = 0.006, moment_length_m: float = 0.05,
                 momentum_filter_s: float = 0.005, ankle_torque_use: float = 0.85, ik_tolerance_m: float = 1e-3):
        super().__init__()
        self._plant = plant = make_mighty_plant(config.mighty_urdf)
        self._ctx = plant.CreateDefaultContext()
        self._period = config.control_period_s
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
        self._mg = plant.CalcTotalMass(self._ctx) * config.gravity_mps2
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
        self.support_input = self.DeclareVectorInputPort("support", 6)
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
        plant, W, kV = self._plant, self._world, JacobianWrtVariable.kV
        J_com = plant.CalcJacobianCenterOfMassTranslationalVelocity(ctx, kV, W, W)
        J_l = plant.CalcJacobianSpatialVelocity(ctx, kV, self._soles[0], np.zeros(3), W, W)
        J_r = plant.CalcJacobianSpatialVelocity(ctx, kV, self._soles[1], np.zeros(3), W, W)
        J_b = plant.CalcJacobianSpatialVelocity(ctx, kV, self._torso, np.zeros(3), W, W)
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
        support = self.support_input.Eval(context)
        grounded = [support[4] > 0.5, support[5] > 0.5]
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


@dataclass
class FullBodyDiagram(WalkingDiagram):
    """A walking diagram whose plant is mighty's MultibodyPlant (``plant``)."""

    plant: object = None
    scene_graph: object = None
    model_instance: object = None
    meshcat: object = None
    visualizer: object = None
    com_source: str = "com_estimator"
    controller: str = "simreg"
    initial_positions: np.ndarray = field(default_factory=lambda: np.zeros(0))
    standing_torso_height_m: float = 0.0

    def initialize(self, context) -> None:
        """Feet filters at rest, the plant standing in the IK's initial pose, servo targets on it."""
        if self.controller == "simreg":  # the baseline's scheduled feet start at rest by default
            super().initialize(context)
        q0 = self.initial_positions
        self.plant.SetPositions(self.plant.GetMyMutableContextFromRoot(context), q0)
        interp = self.system("joint_state_targets")
        select = self.system("joint_targets")
        interp.set_initial_position(interp.GetMyMutableContextFromRoot(context), select.D() @ q0)


def build_mighty_dynamic_diagram(config: WalkConfig, meshcat: Meshcat | None = None, *,
                                 log_period_s: float | None = None, with_loggers: bool = True,
                                 pushes=(), controller: str = "simreg", schedule=None,
                                 horizon_s: float | None = None) -> FullBodyDiagram:
    """The controller of Fig. 8 walking mighty's MultibodyPlant (see the module docstring).

    Systems: ``plant`` (MultibodyPlant, discrete ``full_body.time_step_s``),
    ``scene_graph``, ``com_estimator``, ``contact_zmp``, the controller
    blocks of :func:`~simreg_drake.diagram.add_walking_controller`,
    ``ik_observer``, ``joint_targets``, ``joint_state_targets``, and as
    configured ``feedforward``, ``stance_feedback``, ``foot_force_control``;
    with a Meshcat also ``meshcat_visualizer``, ``contact_visualizer`` (contact
    forces as arrows), ``markers`` and ``push_arrow`` (the push force, an
    arrow at the pushed point).  Loggers as in the pendulum diagram
    plus the IK's, the measured ZMP, the feet's normal forces, the COM
    position, the plant state and the net actuation (``log_<name>``).
    ``controller`` ``zmp-preview`` replaces the simulated regulator's blocks
    by the time-slaved baseline of
    :func:`~simreg_drake.baseline_diagram.add_zmp_preview_controller` on
    ``schedule`` (planned over ``horizon_s`` s), wired to the same IK,
    feed-forward and servos (no markers).
    ``push_force`` (:class:`~simreg_drake.push.PushSpatialForce`) pushes
    the torso at its centre of mass through the plant's applied spatial
    force input: ``pushes`` (:class:`~simreg_drake.push.Push` es, N in the
    world x/y), changeable per context.
    """
    validate_mighty_config(config)
    fb = config.full_body
    builder = DiagramBuilder()
    plant, scene_graph, instance = add_mighty_dynamic_plant(builder, config)

    torso = plant.GetBodyByName(mighty.TORSO_BODY)
    push = builder.AddNamedSystem("push_force", PushSpatialForce(torso.index(), torso.default_com(), pushes))
    builder.Connect(push.spatial_forces_output, plant.get_applied_spatial_force_input_port())
    # The soles' positions cost two poses a tick: measured only for the stance correction that reads them.
    sole_frames = ([plant.GetFrameByName(mighty.SOLE_FRAMES[side], instance) for side in ("left", "right")]
                   if fb.stance_feedback else None)
    estimator = builder.AddNamedSystem("com_estimator", ComEstimator(plant, [instance], sole_frames))
    builder.Connect(plant.get_state_output_port(instance), estimator.plant_state_input)
    feet_bodies = {side: [plant.GetFrameByName(mighty.SOLE_FRAMES[side]).body(),
                          plant.GetBodyByName(mighty.FOOT_BODIES[side])] for side in ("left", "right")}
    sensor = builder.AddNamedSystem("contact_zmp", ContactZmpSensor(
        plant, feet_bodies["left"], feet_bodies["right"], fb.contact_threshold_n))
    builder.Connect(plant.get_contact_results_output_port(), sensor.contact_results_input)

    feedforward = None
    if fb.feedforward:  # beyond the paper (config full_body.feedforward)
        feedforward = builder.AddNamedSystem("feedforward", InverseDynamicsFeedForward(
            config, cop_margin_m=fb.feedforward_cop_margin_m))
    offset = feedforward.zmp_offset_output if fb.momentum_compensation else None
    if controller == "simreg":
        systems = add_walking_controller(builder, config, estimator.com_state_output, None,
                                         observer_zmp_offset_port=offset)
        # The transitions read the grounded feet from contact (full_body.contact_touchdown_theta).
        builder.Connect(sensor.foot_contact_output, systems["gait_transition"].foot_contact_input)
    elif controller == "zmp-preview":
        from .baseline_diagram import add_zmp_preview_controller
        if schedule is None or horizon_s is None:
            raise ConfigError("controller zmp-preview: needs a footstep schedule and its horizon_s")
        systems = add_zmp_preview_controller(builder, config, schedule, horizon_s, estimator.com_state_output,
                                             None, observer_zmp_offset_port=offset)
    else:
        raise ConfigError(f"controller: must be simreg or zmp-preview, got {controller!r}")
    roles = controller_outputs(systems)
    systems.update(plant=plant, com_estimator=estimator, contact_zmp=sensor, push_force=push)
    ik = builder.AddNamedSystem("ik_observer", IkObserver(config))
    systems["ik_observer"] = ik
    builder.Connect(roles["desired_com"], ik.desired_com_input)
    feet_port = roles["foot_positions"]
    # Beyond the paper, between the controller's feet and the IK: the stance correction, then the
    # force difference (each only if configured).
    ik_feet_port = feet_port
    if fb.stance_feedback:
        stance = systems["stance_feedback"] = builder.AddNamedSystem("stance_feedback", StanceFootFeedback())
        builder.Connect(ik_feet_port, stance.foot_positions_input)
        builder.Connect(estimator.sole_positions_output, stance.sole_positions_input)
        builder.Connect(roles["support"], stance.support_input)
        ik_feet_port = stance.foot_positions_output
    if fb.force_difference_gain_m_per_ns > 0.0:
        ffd = systems["foot_force_control"] = builder.AddNamedSystem("foot_force_control", FootForceDifferenceControl(
            config.control_period_s, fb.force_difference_gain_m_per_ns, fb.force_difference_leak_s,
            force_filter_s=fb.force_difference_filter_s))
        builder.Connect(ik_feet_port, ffd.foot_positions_input)
        builder.Connect(roles["support"], ffd.support_input)
        builder.Connect(systems["zmp_saturator"].desired_zmp_output, ffd.desired_zmp_input)
        builder.Connect(sensor.foot_normal_forces_output, ffd.foot_normal_forces_input)
        ik_feet_port = ffd.foot_positions_output
    builder.Connect(ik_feet_port, ik.foot_positions_input)
    builder.Connect(roles["support"], ik.support_input)
    if feedforward is not None:
        systems["feedforward"] = feedforward
        builder.Connect(ik.mighty_positions_output, feedforward.mighty_positions_input)
        builder.Connect(roles["desired_com"], feedforward.desired_com_input)
        builder.Connect(feet_port, feedforward.foot_positions_input)
        builder.Connect(roles["support"], feedforward.support_input)
        builder.Connect(systems["zmp_saturator"].desired_zmp_output, feedforward.desired_zmp_input)
        ik_error = builder.AddNamedSystem("ik_error", Multiplexer([1, 1]))
        builder.Connect(ik.com_error_output, ik_error.get_input_port(0))
        builder.Connect(ik.foot_error_output, ik_error.get_input_port(1))
        builder.Connect(ik_error.get_output_port(), feedforward.ik_error_input)
        builder.Connect(feedforward.actuation_output, plant.get_actuation_input_port(instance))

    # The IK's plant holds only mighty, as this plant does: same q layout.
    nq = plant.num_positions()
    actuated = [plant.get_joint_actuator(JointActuatorIndex(i)).joint().position_start()
                for i in range(plant.num_actuators())]
    S = np.zeros((len(actuated), nq))
    S[np.arange(len(actuated)), actuated] = 1.0
    select = builder.AddNamedSystem("joint_targets", MatrixGain(S))
    interp = builder.AddNamedSystem("joint_state_targets", StateInterpolatorWithDiscreteDerivative(
        len(actuated), config.control_period_s, suppress_initial_transient=True))
    builder.Connect(ik.mighty_positions_output, select.get_input_port())
    builder.Connect(select.get_output_port(), interp.get_input_port())
    builder.Connect(interp.get_output_port(), plant.get_desired_state_input_port(instance))

    visualizer = None
    if meshcat is not None:
        visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, MeshcatVisualizerParams(
            role=Role.kIllustration))
        visualizer.set_name("meshcat_visualizer")
        contact_vis = ContactVisualizer.AddToBuilder(builder, plant, meshcat, ContactVisualizerParams(
            newtons_per_meter=200.0, radius=0.002))
        contact_vis.set_name("contact_visualizer")
        if controller == "simreg":
            markers = builder.AddNamedSystem("markers", WalkMarkers(meshcat, config))
            connect_walk_markers(builder, markers, systems)
        arrow = builder.AddNamedSystem("push_arrow", PushArrow(meshcat, torso.index(), torso.default_com()))
        builder.Connect(push.external_force_output, arrow.push_force_input)
        builder.Connect(plant.get_body_poses_output_port(), arrow.body_poses_input)
        set_replay_camera(meshcat, config)

    period = config.control_period_s if log_period_s is None else log_period_s
    loggers = {}
    # The measured COM state comes from the estimator here, not from a pendulum.
    ports = [(n, systems["com_estimator" if s == "plant" else s], p)
             for n, s, p in (LOGGED_PORTS if controller == "simreg" else ZMP_PREVIEW_LOGGED_PORTS)
             + FULL_BODY_LOGGED_PORTS + IK_RESIDUAL_LOGGED_PORTS]  # the IK's pose: the plant state
    ports.append(("plant_state", plant, plant.get_state_output_port(instance)))
    ports.append(("net_actuation", plant, plant.get_net_actuation_output_port(instance)))
    for log_name, sys, port in (ports if with_loggers else ()):
        if isinstance(port, str) or port is None:
            port = sys.get_output_port() if port is None else sys.GetOutputPort(port)
        sink = builder.AddNamedSystem(f"log_{log_name}", VectorLogSink(port.size(), period))
        builder.Connect(port, sink.get_input_port())
        loggers[log_name] = sink
    diagram = builder.Build()
    diagram.set_name("simreg_walk_mighty_dynamic")
    q0 = ik.initial_positions()
    return FullBodyDiagram(diagram=diagram, config=config, loggers=loggers, plant=plant,
                           scene_graph=scene_graph, model_instance=instance, meshcat=meshcat,
                           visualizer=visualizer, initial_positions=q0,
                           standing_torso_height_m=float(q0[6]), controller=controller)


@dataclass
class FullBodyWalkResult(WalkResult):
    """A :class:`~simreg_drake.walk.WalkResult` of the full-body run plus what the plant measured.

    Arrays sampled every control tick: ``measured_zmp`` (n, 2) m (NaN with
    no load), ``com_position`` (n, 3) m, ``torso_z`` (n,) m, ``torque_fraction``
    (n, 20) actuation over effort limit, ``com_error`` and ``foot_error``
    (n,) of the IK, ``desired_com`` (n, 2) m of the IP observer, and the
    landings' sole positions against their targets.
    """

    measured_zmp: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    com_position: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    torso_z: np.ndarray = field(default_factory=lambda: np.zeros(0))
    torque_fraction: np.ndarray = field(default_factory=lambda: np.zeros((0, 20)))
    desired_com: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    ik_com_error: np.ndarray = field(default_factory=lambda: np.zeros(0))
    ik_foot_error: np.ndarray = field(default_factory=lambda: np.zeros(0))
    landing_errors_m: list = field(default_factory=list)
    standing_torso_height_m: float = 0.0
    fall_reason: str = ""
    min_body_height_m: float = math.nan
    """Lowest height (m) of mighty's body origins but the soles' over the run (sampled every 10 ms)."""

    def extra_trajectory_columns(self) -> tuple:
        """``trajectory.csv`` adds the measured ZMP (m, NaN with no foot loaded), the COM height and the
        height of the floating base (mighty's torso/pelvis link origin), m."""
        return ("zmp_meas_x", "zmp_meas_y", "com_z", "pelvis_z")

    def extra_trajectory_values(self, i: int) -> list:
        return [float(self.measured_zmp[i, 0]), float(self.measured_zmp[i, 1]), float(self.com_position[i, 2]),
                float(self.torso_z[i])]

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
            "min_torso_height_fraction": float(np.min(self.torso_z) / self.standing_torso_height_m)
            if len(self.torso_z) else math.nan,
            "max_landing_error_m": float(max(self.landing_errors_m)) if self.landing_errors_m else 0.0,
            "min_body_height_m": self.min_body_height_m,
            "com_drift_m": float(np.linalg.norm(self.com_position[-1, 0:2] - self.com_position[0, 0:2]))
            if len(self.com_position) else math.nan,
            "ik_max_com_error_m": float(np.max(self.ik_com_error)) if len(self.ik_com_error) else 0.0,
            "ik_max_foot_error_m": float(np.max(self.ik_foot_error)) if len(self.ik_foot_error) else 0.0,
            "real_time_factor": float(self.sim_time / self.wall_time) if self.wall_time > 0 else math.nan,
            "fall_reason": self.fall_reason,
        })
        return s


def run_mighty_dynamic_walk(config: WalkConfig, duration_s: float, meshcat: Meshcat | None = None,
                            progress=None, *, record: bool = True,
                            realtime_rate: float | None = None, pushes=()) -> FullBodyWalkResult:
    """Simulates mighty walking in full dynamics for ``duration_s`` s (see the module docstring).

    Fallen when the COM leaves the desired ZMP by 0.3 m, a state is not
    finite, or the torso drops below ``full_body.fall_height_fraction`` of
    its standing height; the run then stops early with ``fell`` true.
    ``pushes`` push the torso (listed in ``events``, event ``push``).
    """
    pushes = validate_pushes(pushes)
    walking = build_mighty_dynamic_diagram(config, meshcat, pushes=pushes)
    if meshcat is not None and record:
        walking.visualizer.StartRecording(set_transforms_while_recording=True)
    result = simulate_mighty_dynamic(walking, duration_s, progress, realtime_rate)
    if meshcat is not None and record:
        walking.visualizer.StopRecording()
        walking.visualizer.PublishRecording()
    return result


def simulate_mighty_dynamic(walking: FullBodyDiagram, duration_s: float, progress=None,
                            realtime_rate: float | None = None, setup=None) -> FullBodyWalkResult:
    """Runs a built full-body diagram (a fresh context each call) into a :class:`FullBodyWalkResult`.

    ``setup(context)`` (e.g. a sweep trial setting its pushes on
    ``push_force``) runs after the diagram's own initialization; the pushes
    of the ``push_force`` context are listed in the events.
    """
    config = walking.config
    plant = walking.plant
    limit_z = config.full_body.fall_height_fraction * walking.standing_torso_height_m
    plant_ctx = {}
    reason = {"text": ""}

    def fall_check(context):
        ctx = plant_ctx.setdefault("c", plant.GetMyContextFromRoot(context))
        z = plant.GetPositions(ctx)[6]
        if not math.isfinite(z) or z < limit_z:
            reason["text"] = f"torso at {z:.3f} m, below {limit_z:.3f} m"
            return reason["text"]
        return None

    base, context, data = simulate_walking(walking, duration_s, progress, realtime_rate, fall_check,
                                           setup=setup)
    push = walking.system("push_force")
    limits = np.array([plant.get_joint_actuator(JointActuatorIndex(i)).effort_limit()
                       for i in range(plant.num_actuators())])
    landing = _landing_errors(plant, base, data)
    fields = {f: getattr(base, f) for f in WalkResult.__dataclass_fields__}
    if reason["text"]:
        fields["fell"] = True
    result = FullBodyWalkResult(
        **fields, measured_zmp=data["measured_zmp"], com_position=data["com_position"],
        torso_z=data["plant_state"][:, 6], torque_fraction=data["net_actuation"] / limits,
        desired_com=data["desired_com_state"][:, 0:2], ik_com_error=data["com_error"][:, 0],
        ik_foot_error=data["foot_error"][:, 0], landing_errors_m=landing,
        standing_torso_height_m=walking.standing_torso_height_m, fall_reason=reason["text"],
        min_body_height_m=_min_body_height(plant, walking.model_instance, data["plant_state"], base.t))
    add_push_events(result, push.pushes(push.GetMyContextFromRoot(context)))
    return result


def _min_body_height(plant, instance, states, t, every_s: float = 0.01) -> float:
    """Lowest z (m) of the instance's body origins (the soles' bodies left out) over the logged states."""
    if len(states) == 0:
        return math.nan
    ctx = plant.CreateDefaultContext()
    nq = plant.num_positions()
    soles = {plant.GetFrameByName(f).body().index() for f in mighty.SOLE_FRAMES.values()}
    bodies = [plant.get_body(i) for i in plant.GetBodyIndices(instance) if i not in soles]
    step = max(1, int(round(every_s / np.median(np.diff(t))))) if len(t) > 1 else 1
    lowest = math.inf
    for x in states[::step]:
        plant.SetPositions(ctx, x[:nq])
        lowest = min(lowest, min(b.EvalPoseInWorld(ctx).translation()[2] for b in bodies))
    return float(lowest)


def _landing_errors(plant, result: WalkResult, data) -> list:
    """Horizontal distance (m) between each landed sole (plant) and where the controller landed it."""
    ctx = plant.CreateDefaultContext()
    errors = []
    nq = plant.num_positions()
    for e in result.events:
        if e["event"] != "touchdown":
            continue
        i = int(np.searchsorted(result.t, e["t"]))
        # 50 ms after touchdown the sole has settled on the ground.
        j = min(len(result.t) - 1, int(np.searchsorted(result.t, e["t"] + 0.05)))
        if i >= len(result.t):
            continue
        plant.SetPositions(ctx, data["plant_state"][j, :nq])
        p = plant.GetFrameByName(mighty.SOLE_FRAMES[e["foot"]]).CalcPoseInWorld(ctx).translation()
        errors.append(float(math.hypot(p[0] - e["x"], p[1] - e["y"])))
    return errors
