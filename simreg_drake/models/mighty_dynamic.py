"""mighty in Drake's full dynamics: the simulated regulator closing its loop on a MultibodyPlant.

The paper replays its walk kinematically ("the fullbody dynamics is not
considered"); here mighty's MultibodyPlant, with ground contact and
PD-servoed joints within their stall torques, is the plant, and the
controller reads back what the plant measures.

Status: it stands, and walks the 20 steps of :func:`mighty_dynamic_walk_config`
with their stop at every stride up to the flat-foot limit of 0.116 m, and six
steps up to 0.14 m with a toe-off (docs/full_body.md).
``simreg-drake walk --model mighty-dynamic`` runs it.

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
  ``feedforward`` (:class:`~simreg_drake.extensions.feedforward.InverseDynamicsFeedForward`) adds the inverse
  dynamics of the desired motion through the actuation input;
* ``contact_zmp`` measures the ZMP (centre of pressure of the contact
  forces) and which feet touch the ground; the gait transition lands the
  swinging foot on contact (``full_body.contact_touchdown_theta``);
* beyond the paper, ``foot_force_control`` (with
  ``full_body.force_difference_gain_m_per_ns``) moves the soles' height
  targets so the weight splits in double support as the desired ZMP asks,
  and ``stance_feedback`` (with ``full_body.stance_feedback``) corrects
  the swinging sole's target by the stance sole's measured offset, both
  between the controller's foot positions and the IK; with
  ``full_body.foot_damping_nms_per_rad``, ``foot_damping``
  (:class:`~simreg_drake.extensions.foot_damping.FootDampingControl`, on
  the feet's wrenches: ``foot_wrench_sensor``'s exact ones, or the
  sensors' measured ones) turns the IK's sole pitch and roll.

The plant: :func:`~simreg_drake.plants.full_body.add_mighty_dynamic_plant`.
"""

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer, Role
from pydrake.multibody.meshcat import ContactVisualizer, ContactVisualizerParams
from pydrake.multibody.tree import JointActuatorIndex
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import MatrixGain, StateInterpolatorWithDiscreteDerivative

from ..baseline.controller import ZMP_PREVIEW_LOGGED_PORTS, add_zmp_preview_controller
from ..config import WalkConfig
from ..errors import ConfigError
from ..extensions.com_filter import ComKalmanFilter
from ..extensions.feedforward import InverseDynamicsFeedForward
from ..extensions.foot_damping import FootDampingControl
from ..extensions.foot_force_control import FootForceDifferenceControl
from ..extensions.stance_feedback import StanceFootFeedback
from ..extensions.state_estimation import KinematicStateEstimator
from ..extensions.terrain import SlopeTargets
from ..plants import mighty
from ..plants.com_estimator import ComEstimator
from ..plants.contact_zmp import ContactZmpSensor
from ..plants.full_body import add_mighty_dynamic_plant
from ..plants.ground import Terrain
from ..plants.model_errors import apply_inertias, perturbed_inertias
from ..plants.push import PushSpatialForce
from ..plants.sensors import FootWrenchSensor, add_sensors
from ..sim.diagram import WalkingDiagram, add_port_loggers
from ..sim.results import FullBodyResult, WalkResult
from ..sim.run import simulate_walking
from ..viz.markers import PushArrow, WalkMarkers, connect_walk_markers
from ..viz.recording import recording, set_walk_camera, visualizer_params
from .controller import (add_goal_marker, add_live_panel, add_walking_controller, command_source,
                         commanded_config, connect_walk_command, controller_outputs, goal_of, initialize_feet,
                         logged_ports)
from .mighty_replay import (IK_RESIDUAL_LOGGED_PORTS, ik_observer_for, mighty_stride_limit_m, mighty_walk_config,
                            validate_mighty_config,
                            walk_length_m)

#: Extra ports logged by the full-body diagram: (log name, system name, port name).
FULL_BODY_LOGGED_PORTS = (
    ("measured_zmp", "contact_zmp", "measured_zmp"),
    ("foot_normal_forces", "contact_zmp", "foot_normal_forces"),
    ("com_position", "com_estimator", "com_position"),
)


#: The stride (m) of :func:`mighty_dynamic_walk_config`'s default walk; mighty's flat-foot limit at the
#: 0.26 m COM height (:func:`mighty_stride_limit_m`), the longest stride walked with flat feet; and the
#: longest stride the gait schedule covers (with a toe-off).
DEFAULT_STRIDE_M = 0.07
FLAT_FOOT_STRIDE_M = 0.116
LONGEST_SCHEDULED_STRIDE_M = 0.14
#: The schedule's toe-off (deg) past the flat-foot limit: mighty then reaches 0.154 m (0.136 m at 10 deg).
SCHEDULED_TOE_OFF_DEG = 20.0
#: The preset's landing by descent (up to the flat-foot limit): the swing foot arrives this high (m)
#: over its landing point ...
TOUCHDOWN_CLEARANCE_M = 0.002
#: ... and comes down from there at this speed (m/s) until the plant reports it on the ground.
TOUCHDOWN_DESCENT_MPS = 0.1


def stride_schedule(stride_m: float) -> dict:
    """The gait fields :func:`mighty_dynamic_walk_config` sets for ``stride_m`` (m) beyond the default stride.

    Up to :data:`DEFAULT_STRIDE_M`: none (the default walk's).  Beyond it, up to
    :data:`LONGEST_SCHEDULED_STRIDE_M`: ``liftoff_tolerance_m`` 0.01, the first x pole -2.9 (against
    -3), and the goal offset ``r``, linear in the stride
    from the default walk's 0.9 at 0.07 m to 0.6 at the flat-foot limit :data:`FLAT_FOOT_STRIDE_M`
    (a slower walk, the rear foot lifting with the COM nearer to it).  Past the flat-foot limit a
    toe-off of :data:`SCHEDULED_TOE_OFF_DEG` (``toe_off_max_deg``: the rear heel lifts about the toe
    edge in double support, from the desired COM 0.06 m ahead of the rear footprint, fully from
    0.12 m), adaptive stepping's step bound ``max_step_length_m`` at the reach with that toe-off, and
    ``r`` on, linear to 0.35 at 0.14 m, and the preset's landing by descent off (it felled the 0.12 m
    walk at its fifth step; the toe-off's walks land on contact).  ConfigError above the longest
    stride.
    """
    if not (isinstance(stride_m, (int, float)) and not isinstance(stride_m, bool) and math.isfinite(stride_m)
            and 0.0 < stride_m <= LONGEST_SCHEDULED_STRIDE_M + 1e-12):
        raise ConfigError(f"stride_m: the full body's gait schedule covers strides in (0, "
                          f"{LONGEST_SCHEDULED_STRIDE_M}] m, got {stride_m!r}")
    if stride_m <= DEFAULT_STRIDE_M:
        return {}
    fields = {"liftoff_tolerance_m": 0.01, "poles_x": [-2.9, -6.0, -10.0]}
    if stride_m <= FLAT_FOOT_STRIDE_M + 1e-12:
        u = (stride_m - DEFAULT_STRIDE_M) / (FLAT_FOOT_STRIDE_M - DEFAULT_STRIDE_M)
        return {**fields, "r": 0.9 - 0.3 * u}
    u = (stride_m - FLAT_FOOT_STRIDE_M) / (LONGEST_SCHEDULED_STRIDE_M - FLAT_FOOT_STRIDE_M)
    return {**fields, "r": 0.6 - 0.25 * u, "toe_off_max_deg": SCHEDULED_TOE_OFF_DEG, "toe_off_start_m": 0.06,
            "toe_off_full_m": 0.12, "touchdown_clearance_m": 0.0}


def mighty_dynamic_walk_config(stride_m: float = DEFAULT_STRIDE_M) -> WalkConfig:
    """:func:`~simreg_drake.models.mighty_replay.mighty_walk_config` for mighty in Drake's full dynamics
    (``full_body``); 20 steps.

    Beyond the paper, each for a reason the kinematic replay does not see:

    * the soles the controller knows (``sole_*``: 0.04 m to the toe,
      0.035 m to the heel, 0.03 m to each side) lie inside mighty's real
      sole (0.0564 / 0.0426 / 0.036 m, which carries the contact): the
      paper's walk rides the desired ZMP on the sole's edge, where a real
      foot starts to roll, and 4 cm ahead of the ankle is what mighty's
      left ankle-pitch motor (2.8 N m stall in the model data) can still
      hold under the robot's weight (2.2 N m);
    * stride 0.07 m: at 0.1 m the COM runs more than 0.116 m ahead of
      the rear foot before it can lift, out of the rear leg's reach;
    * the swing foot follows a speed- and acceleration-bounded trajectory
      (0.6 m/s, 3 m/s^2: the swinging leg, 22 % of the mass, then shifts
      the ZMP of the whole-body motion by about 1.5 cm, against 7 cm with
      the paper's filter), with the ``box`` height profile (1.5 cm), and is
      drawn along once it trails the COM by 1 cm.  From lift-off it goes
      straight to its landing point (``swing_to_landing_point``: the
      crossing of eq. (10)'s circle at eq. (6)'s lateral target) and lands
      by descent (``touchdown_clearance_m``: it arrives 2 mm above the
      point and comes straight down at 0.1 m/s until it touches).  Against
      the foot trailing eq. (6)'s target across the circle, as the paper's
      does, the 20 steps land within 2.0 mm instead of 3.9 mm, and it
      recovers from larger pushes in most cells of the push sweep
      (docs/push_recovery.md);
    * the servos get inverse-dynamics feed-forward (which keeps the soles'
      centres of pressure within what mighty's feet and ankle motors can
      take) and the IP observer compensates the swinging leg's angular
      momentum;
    * the loop closes on the plant's contact and forces as well as on its
      COM: the swinging foot lands when it touches the ground once theta
      >= 0.8 (without the descent it met the ground some 12 ms before
      theta = 1, still moving; with it, after its arrival), foot force difference control shares the weight between
      the soles in double support as the desired ZMP asks (the real ZMP
      lagged the desired one there by 3 - 16 mm on average, speeding the
      COM up), and the swinging
      sole's target is corrected by the stance sole's measured offset
      (the feet landed 0.7 mm short each step, and the offsets added up);
    * the IP observer's pull toward the measured COM is 1.5 rad/s (with
      the first two of these pieces, at 3 rad/s the 20 steps fell at the
      16th, at 2 rad/s in the stop).

    * adaptive stepping's landing circle grows only once the capture point
      runs 2 cm beyond the nominal landing point (``capture_margin_m``
      -0.02): this walk lands its feet up to 9 mm behind the capture point.
    * walk-anywhere (``walk_anywhere``): a swing lasts at least 0.2 s and
      the lateral reference moves toward the landing foot over every swing
      (a short side step landing 0.1 s after it lifted, with the reference
      jumping at touchdown, left the COM behind and the sideways walk fell
      at its fifth step); the body's move changes by a third of the stride
      a step; the swinging sole turns at most 4 rad/s, 40 rad/s^2 (at the
      feet's bounds, 16 rad/s and 80 rad/s^2, the stance leg's rotation
      motor, 2.8 N m, saturated after every lift-off and the turning walk
      fell).

    The paper's gait parameters (r, poles) are kept at the default stride
    of 0.07 m.  It stands, walks its 20 steps and stops, every landing
    within 5 mm of its footprint (docs/full_body.md).  At a longer
    ``stride_m``, up to 0.14 m (past the legs' flat-foot limit of 0.116 m
    with a toe-off), the gait fields of :func:`stride_schedule` (``walk
    --model mighty-dynamic --stride S`` starts from this preset at S).
    """
    base = mighty_walk_config()
    config = dataclasses.replace(
        base, steps=20, sole_toe_m=0.04, sole_heel_m=0.035, sole_side_m=0.03,
        max_foot_lag_m=0.01, swing_height_m=0.015, swing_profile="box", foot_max_speed_mps=0.6,
        foot_max_accel_mps2=3.0, land_on_circle=False, observer_bandwidth_radps=1.5, capture_margin_m=-0.02,
        swing_to_landing_point=True, touchdown_clearance_m=TOUCHDOWN_CLEARANCE_M,
        touchdown_descent_mps=TOUCHDOWN_DESCENT_MPS,
        full_body=dataclasses.replace(base.full_body, feedforward=True, momentum_compensation=True,
                                      contact_touchdown_theta=0.8, force_difference_gain_m_per_ns=3e-4,
                                      stance_feedback=True),
        walk_anywhere=dataclasses.replace(base.walk_anywhere, min_swing_s=0.2, blend_short_steps=True,
                                          max_stride_change_m=0.0, max_yaw_rate_radps=4.0,
                                          max_yaw_accel_radps2=40.0)).with_overrides(
        stride_m=stride_m, **stride_schedule(stride_m)).validate()
    # Adaptive stepping's step bound: mighty's reach for this config, with the rear heel lifted when the
    # schedule's toe-off is on (mighty_stride_limit_m; flat-footed, the replay's bound).
    return config.with_overrides(max_step_length_m=round(mighty_stride_limit_m(config), 4))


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
    plant_inertias: dict = field(default_factory=dict)
    """The plant's links' spatial inertias with the model errors (set in each fresh Context)."""
    terrain: Terrain = field(default_factory=Terrain)

    def initialize(self, context) -> None:
        """Feet filters at rest, the plant standing in the IK's initial pose, servo targets on it; the
        plant's model errors and the sensors' delay lines filled with the first measurement."""
        if self.controller == "simreg":  # the baseline's scheduled feet start at rest by default
            initialize_feet(self, context)
        q0 = self.initial_positions
        plant_context = self.plant.GetMyMutableContextFromRoot(context)
        self.plant.SetPositions(plant_context, q0)
        apply_inertias(self.plant, plant_context, self.plant_inertias)
        interp = self.system("joint_state_targets")
        select = self.system("joint_targets")
        interp.set_initial_position(interp.GetMyMutableContextFromRoot(context), select.D() @ q0)
        if self.terrain.slope_deg != 0.0:  # the IK starts in the standing pose pitched to the slope
            ik = self.system("ik_observer")
            ik.set_positions(ik.GetMyMutableContextFromRoot(context), q0)
        if self.has_system("kinematic_latency"):
            # The delay lines start full of the first measurement: the kinematic one first (the wrenches'
            # contact results need the servo targets, hence the IK, hence the kinematic measurement).
            sensors = self.system("robot_sensors")
            sensors_context = sensors.GetMyContextFromRoot(context)
            for name, port in (("kinematic_latency", sensors.kinematic_measurement_output),
                               ("wrench_latency", sensors.wrench_measurement_output)):
                m0 = port.Eval(sensors_context)
                delay_context = self.system(name).GetMyMutableContextFromRoot(context)
                n = delay_context.get_discrete_state_vector().size() // len(m0)
                delay_context.SetDiscreteState(np.tile(m0, n))


def build_mighty_dynamic_diagram(config: WalkConfig, meshcat: Meshcat | None = None, *,
                                 log_period_s: float | None = None, with_loggers: bool = True,
                                 controller: str = "simreg", schedule=None,
                                 horizon_s: float | None = None, walk_command=None,
                                 interactive: bool = False) -> FullBodyDiagram:
    """The controller of Fig. 8 walking mighty's MultibodyPlant (see the module docstring).

    Systems: ``plant`` (MultibodyPlant, discrete ``full_body.time_step_s``),
    ``scene_graph``, ``com_estimator``, ``contact_zmp``, the controller
    blocks of :func:`~simreg_drake.models.controller.add_walking_controller`,
    ``ik_observer``, ``joint_targets``, ``joint_state_targets``, and as
    configured ``feedforward``, ``stance_feedback``, ``foot_force_control``, ``foot_damping``
    (and ``foot_wrench_sensor`` for it without the sensors);
    with a Meshcat also ``meshcat_visualizer``, ``contact_visualizer`` (contact
    forces as arrows), ``markers`` and ``push_arrow`` (the push force, an
    arrow at the pushed point).  Loggers as in the pendulum diagram
    plus the IK's, the measured ZMP, the feet's normal forces, the COM
    position, the plant state and the net actuation (``loggers[name]``, one shared sink ``log``).
    ``controller`` ``zmp-preview`` replaces the simulated regulator's blocks
    by the time-slaved baseline of
    :func:`~simreg_drake.baseline.controller.add_zmp_preview_controller` on
    ``schedule`` (planned over ``horizon_s`` s), wired to the same IK,
    feed-forward and servos (no markers).
    ``push_force`` (:class:`~simreg_drake.plants.push.PushSpatialForce`)
    pushes the torso at its centre of mass through the plant's applied
    spatial force input; set the pushes per context
    (``simulate_walking(..., pushes=...)``).  ``walk_command``: walk-anywhere's command or source (simreg
    only), as for :func:`~simreg_drake.models.pendulum.build_walking_diagram`; the IK turns the soles by the
    swing foot's ``foot_yaws``.  ``interactive`` (needs ``meshcat``): the live panel is the source, its push
    buttons push the torso.
    """
    validate_mighty_config(config)
    if (walk_command is not None or interactive) and controller != "simreg":
        raise ConfigError(f"walk_command: only the simreg controller walks on command, not {controller!r}")
    config = commanded_config(config, walk_command, interactive)
    fb = config.full_body
    builder = DiagramBuilder()
    plant, scene_graph, instance = add_mighty_dynamic_plant(builder, fb, config.mighty_urdf)

    torso = plant.GetBodyByName(mighty.TORSO_BODY)
    push = builder.AddNamedSystem("push_force", PushSpatialForce(torso.index(), torso.default_com()))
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
    # What the controller measures: the plant's exact state (com_estimator, contact_zmp), or with
    # full_body.sensors mighty's sensors through the state estimator (both kept as the truth for the logs).
    measured = {"com_state": estimator.com_state_output, "sole_positions": estimator.sole_positions_output,
                "foot_normal_forces": sensor.foot_normal_forces_output, "foot_contact": sensor.foot_contact_output}
    sensing = {}
    if fb.sensors:
        sensing, wrench_port = _add_sensing(builder, config, plant, instance, feet_bodies)
        kin, com_filter = sensing["state_estimator"], sensing["com_filter"]
        measured = {"com_state": com_filter.com_state_output, "sole_positions": kin.sole_positions_output,
                    "foot_normal_forces": kin.foot_normal_forces_output, "foot_contact": kin.foot_contact_output,
                    "foot_wrenches": wrench_port}

    feedforward = None
    if fb.feedforward:  # beyond the paper (config full_body.feedforward)
        feedforward = builder.AddNamedSystem("feedforward", InverseDynamicsFeedForward(
            mighty.make_mighty_plant(config.mighty_urdf), gravity_mps2=config.gravity_mps2,
            period_s=config.control_period_s, cop_margin_m=fb.feedforward_cop_margin_m))
    offset = feedforward.zmp_offset_output if fb.momentum_compensation else None
    if controller == "simreg":
        systems = add_walking_controller(builder, config, measured["com_state"], None,
                                         observer_zmp_offset_port=offset,
                                         contact_touchdown_theta=fb.contact_touchdown_theta)
        # The transitions read the grounded feet from contact (full_body.contact_touchdown_theta).
        builder.Connect(measured["foot_contact"], systems["gait_transition"].foot_contact_input)
        if interactive:
            add_live_panel(builder, systems, meshcat, push)
        else:
            connect_walk_command(builder, systems, command_source(walk_command))
    elif controller == "zmp-preview":
        if schedule is None or horizon_s is None:
            raise ConfigError("controller zmp-preview: needs a footstep schedule and its horizon_s")
        systems = add_zmp_preview_controller(builder, config, schedule, horizon_s, measured["com_state"],
                                             None, observer_zmp_offset_port=offset)
    else:
        raise ConfigError(f"controller: must be simreg or zmp-preview, got {controller!r}")
    roles = controller_outputs(systems)
    systems.update(plant=plant, com_estimator=estimator, contact_zmp=sensor, push_force=push, **sensing)
    if sensing:
        builder.Connect(roles["gait_state"], sensing["state_estimator"].gait_state_input)
    ik = builder.AddNamedSystem("ik_observer", ik_observer_for(config))
    systems["ik_observer"] = ik
    com_port, feet_port = roles["desired_com"], roles["foot_positions"]
    terrain = Terrain.from_config(fb)
    pitch_port = roles["sole_pitch"]  # the IK's sole pitch (the toe-off's, the slope's), if any
    if terrain.slope_deg != 0.0:  # beyond the paper: the targets on the sloped plane (extensions/terrain.py)
        slope = systems["slope_targets"] = builder.AddNamedSystem("slope_targets", SlopeTargets(terrain.slope_rad))
        builder.Connect(com_port, slope.desired_com_input)
        builder.Connect(feet_port, slope.foot_positions_input)
        if roles["sole_pitch"] is not None:
            builder.Connect(roles["sole_pitch"], slope.sole_pitch_input)
        com_port, feet_port = slope.desired_com_output, slope.foot_positions_output
        pitch_port = slope.sole_pitch_output
    if fb.foot_damping_nms_per_rad > 0.0:  # beyond the paper (config full_body.foot_damping_nms_per_rad)
        damping = systems["foot_damping"] = builder.AddNamedSystem("foot_damping", FootDampingControl(
            config.control_period_s, fb.foot_damping_nms_per_rad, fb.foot_damping_leak_s,
            math.radians(fb.foot_damping_limit_deg), toe_m=config.sole_toe_m, heel_m=config.sole_heel_m,
            side_m=config.sole_side_m))
        wrenches = measured.get("foot_wrenches")
        if wrenches is None:  # without the sensors: the feet's exact wrenches, from a sensor of its own
            exact = systems["foot_wrench_sensor"] = builder.AddNamedSystem("foot_wrench_sensor", FootWrenchSensor(
                plant, instance, feet_bodies["left"], feet_bodies["right"],
                [plant.GetFrameByName(mighty.SOLE_FRAMES[side], instance) for side in ("left", "right")]))
            builder.Connect(plant.get_contact_results_output_port(), exact.contact_results_input)
            builder.Connect(plant.get_state_output_port(instance), exact.plant_state_input)
            wrenches = exact.foot_wrenches_output
        builder.Connect(wrenches, damping.foot_wrenches_input)
        builder.Connect(systems["zmp_saturator"].desired_zmp_output, damping.desired_zmp_input)
        builder.Connect(roles["support"], damping.support_input)
        if pitch_port is not None:
            builder.Connect(pitch_port, damping.sole_pitch_input)
        builder.Connect(damping.sole_pitch_output, ik.sole_pitch_input)
        builder.Connect(damping.sole_roll_output, ik.sole_roll_input)
    elif pitch_port is not None:  # the slope's soles, or the toe-off's pitched rear sole
        builder.Connect(pitch_port, ik.sole_pitch_input)
    builder.Connect(com_port, ik.desired_com_input)
    # Beyond the paper, between the controller's feet and the IK: the stance correction, then the
    # force difference (each only if configured).
    ik_feet_port = feet_port
    if fb.stance_feedback:
        stance = systems["stance_feedback"] = builder.AddNamedSystem("stance_feedback", StanceFootFeedback())
        builder.Connect(ik_feet_port, stance.foot_positions_input)
        builder.Connect(measured["sole_positions"], stance.sole_positions_input)
        builder.Connect(roles["support"], stance.support_input)
        ik_feet_port = stance.foot_positions_output
    if fb.force_difference_gain_m_per_ns > 0.0:
        ffd = systems["foot_force_control"] = builder.AddNamedSystem("foot_force_control", FootForceDifferenceControl(
            config.control_period_s, fb.force_difference_gain_m_per_ns, fb.force_difference_leak_s,
            force_filter_s=fb.force_difference_filter_s))
        builder.Connect(ik_feet_port, ffd.foot_positions_input)
        builder.Connect(roles["support"], ffd.support_input)
        builder.Connect(systems["zmp_saturator"].desired_zmp_output, ffd.desired_zmp_input)
        builder.Connect(measured["foot_normal_forces"], ffd.foot_normal_forces_input)
        ik_feet_port = ffd.foot_positions_output
    builder.Connect(ik_feet_port, ik.foot_positions_input)
    builder.Connect(roles["support"], ik.support_input)
    if config.walk_anywhere.enabled:
        builder.Connect(systems["swing_foot"].foot_yaws_output, ik.foot_yaws_input)
    if feedforward is not None:
        systems["feedforward"] = feedforward
        builder.Connect(ik.mighty_positions_output, feedforward.mighty_positions_input)
        builder.Connect(com_port, feedforward.desired_com_input)
        builder.Connect(feet_port, feedforward.foot_positions_input)
        builder.Connect(roles["support"], feedforward.support_input)
        builder.Connect(systems["zmp_saturator"].desired_zmp_output, feedforward.desired_zmp_input)
        builder.Connect(ik.residuals_output, feedforward.ik_error_input)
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
        visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat,
                                                    visualizer_params(role=Role.kIllustration))
        visualizer.set_name("meshcat_visualizer")
        contact_vis = ContactVisualizer.AddToBuilder(builder, plant, meshcat, ContactVisualizerParams(
            newtons_per_meter=200.0, radius=0.002))
        contact_vis.set_name("contact_visualizer")
        if controller == "simreg":
            markers = builder.AddNamedSystem("markers", WalkMarkers(meshcat, config.sole, config.com_height_m))
            connect_walk_markers(builder, markers, systems)
            add_goal_marker(builder, markers, walk_command)
        arrow = builder.AddNamedSystem("push_arrow", PushArrow(meshcat, torso.index(), torso.default_com()))
        builder.Connect(push.external_force_output, arrow.push_force_input)
        builder.Connect(plant.get_body_poses_output_port(), arrow.body_poses_input)
        set_walk_camera(meshcat, walk_length_m(config, walk_command), config.com_height_m)

    period = config.control_period_s if log_period_s is None else log_period_s
    # The measured COM state comes from the estimator here, not from a pendulum.
    ports = [(n, "com_estimator" if s == "plant" else s, p)
             for n, s, p in (logged_ports(config) if controller == "simreg" else ZMP_PREVIEW_LOGGED_PORTS)
             + FULL_BODY_LOGGED_PORTS + IK_RESIDUAL_LOGGED_PORTS]  # the IK's pose: the plant state
    ports.append(("plant_state", plant, plant.get_state_output_port(instance)))
    ports.append(("net_actuation", plant, plant.get_net_actuation_output_port(instance)))
    if sensing:
        ports.append(("estimated_com_state", "com_filter", "com_state"))
    loggers = add_port_loggers(builder, systems, ports if with_loggers else (), period)
    diagram = builder.Build()
    diagram.set_name("simreg_walk_mighty_dynamic")
    q0 = ik.initial_positions()
    if terrain.slope_deg != 0.0:
        q0 = pitched_standing_pose(ik, config, -terrain.slope_rad)
    return FullBodyDiagram(diagram=diagram, config=config, loggers=loggers, plant=plant,
                           scene_graph=scene_graph, model_instance=instance, meshcat=meshcat,
                           visualizer=visualizer, initial_positions=q0,
                           standing_torso_height_m=float(q0[mighty.torso_z_index(plant)]), controller=controller,
                           plant_inertias=perturbed_inertias(plant, instance, fb.mass_scale, fb.link_com_shift_m,
                                                             fb.model_error_seed),
                           terrain=terrain)


#: Standard deviation (m/s^2) of the linear inverted pendulum's acceleration error that the COM filter
#: of full_body.sensors assumes (the full body is not a point mass).
COM_FILTER_ACCELERATION_NOISE_MPS2 = 2.0


def _add_sensing(builder, config: WalkConfig, plant, instance, feet_bodies) -> tuple:
    """mighty's sensors (plants/sensors.py), the state estimator and the COM filter (full_body.sensors):
    (the systems by name, the feet's measured wrench port)."""
    fb = config.full_body
    soles = [plant.GetFrameByName(mighty.SOLE_FRAMES[side], instance) for side in ("left", "right")]
    weight = config.mass_kg * config.gravity_mps2
    attitude = math.radians(fb.attitude_noise_deg)
    systems, kinematic, wrench = add_sensors(
        builder, plant, instance, feet_bodies, soles, period_s=config.control_period_s,
        latency_s=fb.sensor_latency_s, encoder_noise_rad=fb.encoder_noise_rad, attitude_noise_rad=attitude,
        force_noise_n=fb.foot_force_noise_fraction * weight,
        moment_noise_nm=fb.foot_force_noise_fraction * weight * 0.05, seed=fb.sensor_seed)
    pivot = 0 if config.first_swing_foot == "right" else 1
    (lx, ly), (rx, ry) = config.initial_feet
    kin = systems["state_estimator"] = builder.AddNamedSystem("state_estimator", KinematicStateEstimator(
        mighty.make_mighty_plant(config.mighty_urdf), period_s=config.control_period_s, initial_pivot=pivot,
        initial_pivot_position=(lx, ly, 0.0) if pivot == 0 else (rx, ry, 0.0),
        contact_threshold_n=fb.contact_threshold_n, force_noise_n=fb.foot_force_noise_fraction * weight))
    builder.Connect(kinematic, kin.kinematic_measurement_input)
    builder.Connect(wrench, kin.wrench_measurement_input)
    # The COM's position noise: the attitude's about the pivot sole (the COM height as lever) and the
    # encoders' through the leg (about 0.35 m of levers in all), at least 0.1 mm.
    position_noise = math.sqrt((config.com_height_m * attitude) ** 2 + (0.35 * fb.encoder_noise_rad) ** 2
                               + 1e-8)
    com_filter = systems["com_filter"] = builder.AddNamedSystem("com_filter", ComKalmanFilter(
        omega=config.omega, period_s=config.control_period_s, position_noise_m=position_noise,
        acceleration_noise_mps2=COM_FILTER_ACCELERATION_NOISE_MPS2, latency_s=fb.sensor_latency_s,
        initial_com_m=config.initial_com_m))
    builder.Connect(kin.com_position_output, com_filter.com_position_input)
    builder.Connect(kin.measured_zmp_output, com_filter.measured_zmp_input)
    return systems, wrench


def pitched_standing_pose(ik, config: WalkConfig, pitch_rad: float, iterations: int = 200) -> np.ndarray:
    """The IK's standing pose with both soles pitched by ``pitch_rad`` about y (a slope), from its flat one."""
    (lx, ly), (rx, ry) = config.initial_feet
    com = [*config.initial_com_m, config.com_height_m]
    feet = [lx, ly, 0.0, rx, ry, 0.0]
    q = ik.initial_positions()
    for _ in range(iterations):
        q, com_err, foot_err, ori_err = ik.solve(q, com, feet, (True, True), sole_pitch=(pitch_rad, pitch_rad))
        if max(com_err, foot_err) < 1e-7 and ori_err < 1e-6:
            break
    return q


def nominal_schedule(config: WalkConfig, duration_s: float):
    """The footsteps and step times of the undisturbed full-body simreg walk of ``config``."""
    from ..baseline.schedule import FootstepSchedule
    nominal = simulate_mighty_dynamic(build_mighty_dynamic_diagram(config), duration_s)
    return FootstepSchedule.from_events(nominal.events, config.initial_feet, config.first_swing_foot)


def run_mighty_dynamic_walk(config: WalkConfig, duration_s: float, meshcat: Meshcat | None = None,
                            progress=None, *, record: bool = True, realtime_rate: float | None = None,
                            pushes=(), controller: str = "simreg", walk_command=None,
                            interactive: bool = False) -> FullBodyResult:
    """Simulates mighty walking in full dynamics for ``duration_s`` s (see the module docstring).

    Fallen when the COM leaves the desired ZMP by 0.3 m, a state is not
    finite, or the torso drops below ``full_body.fall_height_fraction`` of
    its standing height; the run then stops early with ``fell`` true.
    ``pushes`` push the torso (listed in ``events``, event ``push``).
    ``controller`` ``zmp-preview``: the time-slaved baseline on the
    footsteps and step times of the undisturbed simreg walk (run first).
    """
    if controller == "zmp-preview":
        walking = build_mighty_dynamic_diagram(config, meshcat, controller=controller,
                                               schedule=nominal_schedule(config, duration_s), horizon_s=duration_s)
    else:
        walking = build_mighty_dynamic_diagram(config, meshcat, controller=controller, walk_command=walk_command,
                                               interactive=interactive)
    with recording(walking.visualizer, record):
        result = simulate_mighty_dynamic(walking, duration_s, progress, realtime_rate, pushes=pushes)
    result.controller = controller
    result.goal = goal_of(walk_command)
    return result


def simulate_mighty_dynamic(walking: FullBodyDiagram, duration_s: float, progress=None,
                            realtime_rate: float | None = None, setup=None, pushes=None) -> FullBodyResult:
    """Runs a built full-body diagram (a fresh context each call) into a
    :class:`~simreg_drake.sim.results.FullBodyResult`.

    ``pushes`` and ``setup(context)`` as in :func:`~simreg_drake.sim.run.simulate_walking`.
    """
    config = walking.config
    plant = walking.plant
    limit_z = config.full_body.fall_height_fraction * walking.standing_torso_height_m
    z_index = mighty.torso_z_index(plant)
    plant_ctx = {}

    slope = walking.terrain.slope_deg != 0.0

    def fall_check(context):
        ctx = plant_ctx.setdefault("c", plant.GetMyContextFromRoot(context))
        q = plant.GetPositions(ctx)
        z = q[z_index]
        if slope:  # the torso's height above the sloped plane below it
            z -= walking.terrain.plane_height(q[z_index - 2])
        if not math.isfinite(z) or z < limit_z:
            return f"torso at {z:.3f} m, below {limit_z:.3f} m"
        return None

    base, context, data = simulate_walking(walking, duration_s, progress, realtime_rate, fall_check,
                                           setup=setup, pushes=pushes)
    limits = np.array([plant.get_joint_actuator(JointActuatorIndex(i)).effort_limit()
                       for i in range(plant.num_actuators())])
    torso_z = data["plant_state"][:, z_index]
    # Above the ground plane under the torso, as the fall test measures it (on a slope, not above z = 0).
    torso_height = torso_z - walking.terrain.plane_height(data["plant_state"][:, z_index - 2])
    return FullBodyResult.extending(
        base, measured_zmp=data["measured_zmp"], com_position=data["com_position"],
        torso_z=torso_z, torso_height_m=torso_height, torque_fraction=data["net_actuation"] / limits,
        desired_com=data["desired_com_state"][:, 0:2], ik_com_error=data["ik_residuals"][:, 0],
        ik_foot_error=data["ik_residuals"][:, 1], landing_errors_m=_landing_errors(plant, base, data),
        standing_torso_height_m=walking.standing_torso_height_m,
        min_body_height_m=_min_body_height(plant, walking.model_instance, data["plant_state"], base.t))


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
