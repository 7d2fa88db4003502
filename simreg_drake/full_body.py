"""mighty in Drake's full dynamics: the simulated regulator closing its loop on a MultibodyPlant.

The paper replays its walk kinematically ("the fullbody dynamics is not
considered"); here mighty's MultibodyPlant, with ground contact and
PD-servoed joints within their stall torques, is the plant, and the
controller reads back what the plant measures.

Status: standing works (tests/test_full_body_groundwork.py); walking takes
its first step and then falls within a few steps, so the command line does
not offer this model yet (see the README, "Full-body dynamics").

Loop (every control tick, 1 kHz):

* ``com_estimator`` gives the measured COM state of the plant; the simulated
  regulator, the transitions and the foot planner feed back on it (as they
  feed back on the pendulum's state in the paper's simulation);
* the IP observer integrates the pendulum driven by the desired ZMP and is
  pulled toward the measured COM (bandwidth 20 rad/s): its output, the
  desired COM, is what the IK follows, so the model and the measurement are
  reconciled there;
* ``ik_observer`` turns the desired COM and feet into joint angles;
  ``joint_targets`` picks the 20 joint angles, ``joint_state_targets``
  (Drake's ``StateInterpolatorWithDiscreteDerivative``) adds their rates,
  and the plant's PD-controlled actuators track them, each within its
  effort limit (the URDF's stall torque);
* ``contact_zmp`` measures the ZMP (centre of pressure of the contact
  forces) and which feet touch the ground.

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
from pydrake.multibody.tree import JointActuatorIndex, PdControllerGains
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import MatrixGain, StateInterpolatorWithDiscreteDerivative, VectorLogSink

from . import mighty
from .com_estimator import ComEstimator
from .config import WalkConfig
from .contact_zmp import ContactZmpSensor
from .diagram import LOGGED_PORTS, WalkingDiagram, add_walking_controller
from .ik_observer import IkObserver
from .markers import WalkMarkers, connect_walk_markers
from .mighty_diagram import IK_LOGGED_PORTS, set_replay_camera, simulate_walking_diagram, validate_mighty_config
from .walk import WalkResult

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


@dataclass
class FullBodyDiagram(WalkingDiagram):
    """A walking diagram whose plant is mighty's MultibodyPlant (``plant``)."""

    plant: object = None
    scene_graph: object = None
    model_instance: object = None
    meshcat: object = None
    visualizer: object = None
    com_source: str = "com_estimator"
    initial_positions: np.ndarray = field(default_factory=lambda: np.zeros(0))
    standing_torso_height_m: float = 0.0

    def initialize(self, context) -> None:
        """Feet filters at rest, the plant standing in the IK's initial pose, servo targets on it."""
        super().initialize(context)
        q0 = self.initial_positions
        self.plant.SetPositions(self.plant.GetMyMutableContextFromRoot(context), q0)
        interp = self.system("joint_state_targets")
        select = self.system("joint_targets")
        interp.set_initial_position(interp.GetMyMutableContextFromRoot(context), select.D() @ q0)


def build_mighty_dynamic_diagram(config: WalkConfig, meshcat: Meshcat | None = None, *,
                                 log_period_s: float | None = None, with_loggers: bool = True) -> FullBodyDiagram:
    """The controller of Fig. 8 walking mighty's MultibodyPlant (see the module docstring).

    Systems: ``plant`` (MultibodyPlant, discrete ``full_body.time_step_s``),
    ``scene_graph``, ``com_estimator``, ``contact_zmp``, the controller
    blocks of :func:`~simreg_drake.diagram.add_walking_controller`,
    ``ik_observer``, ``joint_targets``, ``joint_state_targets``; with a
    Meshcat also ``meshcat_visualizer``, ``contact_visualizer`` (contact
    forces as arrows) and ``markers``.  Loggers as in the pendulum diagram
    plus the IK's, the measured ZMP, the feet's normal forces, the COM
    position, the plant state and the net actuation (``log_<name>``).
    """
    validate_mighty_config(config)
    fb = config.full_body
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=fb.time_step_s, discrete_contact_approximation="sap",
                             contact_model="point"), builder)
    instance = mighty.add_mighty(plant)
    sole_bodies = add_ground_and_sole_contacts(plant, config)
    for i in range(plant.num_actuators()):
        plant.get_mutable_joint_actuator(JointActuatorIndex(i)).set_controller_gains(
            PdControllerGains(p=fb.kp_nm_per_rad, d=fb.kd_nms_per_rad))
    plant.Finalize()
    exclude_sole_boxes_from_contact(scene_graph, plant, sole_bodies)

    estimator = builder.AddNamedSystem("com_estimator", ComEstimator(plant, [instance]))
    builder.Connect(plant.get_state_output_port(instance), estimator.plant_state_input)
    feet_bodies = {side: [plant.GetFrameByName(mighty.SOLE_FRAMES[side]).body(),
                          plant.GetBodyByName(mighty.FOOT_BODIES[side])] for side in ("left", "right")}
    sensor = builder.AddNamedSystem("contact_zmp", ContactZmpSensor(
        plant, feet_bodies["left"], feet_bodies["right"], fb.contact_threshold_n))
    builder.Connect(plant.get_contact_results_output_port(), sensor.contact_results_input)

    systems = add_walking_controller(builder, config, estimator.com_state_output, None)
    systems.update(plant=plant, com_estimator=estimator, contact_zmp=sensor)
    ik = builder.AddNamedSystem("ik_observer", IkObserver(config))
    systems["ik_observer"] = ik
    obs, swing, gait = systems["ip_observer"], systems["swing_foot"], systems["gait_transition"]
    builder.Connect(obs.desired_com_output, ik.desired_com_input)
    builder.Connect(swing.foot_positions_output, ik.foot_positions_input)
    builder.Connect(gait.support_output, ik.support_input)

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
        markers = builder.AddNamedSystem("markers", WalkMarkers(meshcat, config))
        connect_walk_markers(builder, markers, systems)
        set_replay_camera(meshcat, config)

    period = config.control_period_s if log_period_s is None else log_period_s
    loggers = {}
    # The measured COM state comes from the estimator here, not from a pendulum.
    ports = [(n, systems["com_estimator" if s == "plant" else s], p)
             for n, s, p in LOGGED_PORTS + IK_LOGGED_PORTS + FULL_BODY_LOGGED_PORTS]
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
                           standing_torso_height_m=float(q0[6]))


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
            "ik_max_com_error_m": float(np.max(self.ik_com_error)) if len(self.ik_com_error) else 0.0,
            "ik_max_foot_error_m": float(np.max(self.ik_foot_error)) if len(self.ik_foot_error) else 0.0,
            "real_time_factor": float(self.sim_time / self.wall_time) if self.wall_time > 0 else math.nan,
            "fall_reason": self.fall_reason,
        })
        return s


def run_mighty_dynamic_walk(config: WalkConfig, duration_s: float, meshcat: Meshcat | None = None,
                            progress=None, *, record: bool = True,
                            realtime_rate: float | None = None) -> FullBodyWalkResult:
    """Simulates mighty walking in full dynamics for ``duration_s`` s (see the module docstring).

    Fallen when the COM leaves the desired ZMP by 0.3 m, a state is not
    finite, or the torso drops below ``full_body.fall_height_fraction`` of
    its standing height; the run then stops early with ``fell`` true.
    """
    walking = build_mighty_dynamic_diagram(config, meshcat)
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

    if meshcat is not None and record:
        walking.visualizer.StartRecording(set_transforms_while_recording=True)
    base, context, data = simulate_walking_diagram(walking, duration_s, progress, realtime_rate, fall_check)
    if meshcat is not None and record:
        walking.visualizer.StopRecording()
        walking.visualizer.PublishRecording()
    limits = np.array([plant.get_joint_actuator(JointActuatorIndex(i)).effort_limit()
                       for i in range(plant.num_actuators())])
    landing = _landing_errors(plant, base, data)
    fields = {f: getattr(base, f) for f in WalkResult.__dataclass_fields__}
    if reason["text"]:
        fields["fell"] = True
    return FullBodyWalkResult(
        **fields, measured_zmp=data["measured_zmp"], com_position=data["com_position"],
        torso_z=data["plant_state"][:, 6], torque_fraction=data["net_actuation"] / limits,
        desired_com=data["desired_com_state"][:, 0:2], ik_com_error=data["com_error"][:, 0],
        ik_foot_error=data["foot_error"][:, 0], landing_errors_m=landing,
        standing_torso_height_m=walking.standing_torso_height_m, fall_reason=reason["text"])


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
