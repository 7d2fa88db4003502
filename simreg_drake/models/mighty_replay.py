"""Fig. 13: the pendulum walk replayed on mighty through inverse kinematics.

The COM dynamics stay the inverted pendulum's (section IV: "the fullbody
dynamics is not considered"); :class:`~simreg_drake.blocks.ik_observer.IkObserver`
turns the desired COM and the desired feet into mighty's joint angles, and
Drake's ``MultibodyPositionToGeometryPose`` poses mighty's geometry in a
``SceneGraph`` for ``MeshcatVisualizer``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer, SceneGraph
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.rendering import MultibodyPositionToGeometryPose

from ..blocks.ik_observer import IkObserver
from ..config import WalkConfig
from ..core.toe_off import pitched_offset
from ..errors import ConfigError, StandingPoseError
from ..plants import mighty
from ..plants.pendulum import InvertedPendulumPlant
from ..sim.diagram import WalkingDiagram, add_port_loggers
from ..sim.results import ReplayResult
from ..sim.run import simulate_walking
from ..viz.markers import WalkMarkers, connect_walk_markers
from ..viz.recording import recording, set_walk_camera, visualizer_params
from .controller import (add_goal_marker, add_live_panel, add_panel_pushes, add_walking_controller, command_source,
                         commanded_config, connect_walk_command, goal_of, initialize_feet, logged_ports)

IK_RESIDUAL_LOGGED_PORTS = (("ik_residuals", "ik_observer", "residuals"),)
"""The IK's residuals [COM, soles] (m, one port), logged by the replay and by the full body (whose pose the plant
state gives)."""
IK_LOGGED_PORTS = (("mighty_positions", "ik_observer", "mighty_positions"),) + IK_RESIDUAL_LOGGED_PORTS
"""The IK ports the replay logs every control tick besides :data:`~simreg_drake.models.controller.LOGGED_PORTS`."""


def mighty_walk_config() -> WalkConfig:
    """Section IV's controller on mighty's own feet (the authors' model data of mighty).

    mighty's sole reaches 0.0564 m to the toe, 0.0426 m to the heel and
    0.036 m to each side of the ankle (:data:`~simreg_drake.plants.mighty.SOLE_TOE_M`
    and the rest); the ankles stand 0.042 m either side of the midline.
    The hip extension limit (-30 deg) is what bounds the stride: the rear
    sole must stay reachable while the COM passes over the front foot.  The
    COM is lowered to 0.26 m (the paper's pendulum: 0.27 m)
    so that a 0.1 m stride keeps 0.1 rad of joint-limit margin, and the
    lifted foot is drawn along once it trails the COM by 0.08 m
    (``max_foot_lag_m``).  The step bounds (``max_step_length_m``,
    ``max_step_width_m``) are mighty's reach as the IK finds it
    (:func:`mighty_stride_limit_m`, :func:`mighty_step_width_limit_m`).
    """
    config = WalkConfig(sole_toe_m=mighty.SOLE_TOE_M, sole_heel_m=mighty.SOLE_HEEL_M,
                        sole_side_m=mighty.SOLE_HALF_WIDTH_M, foot_y_m=mighty.ANKLE_Y_M,
                        inner_boundary_offset_m=2.0 * mighty.SOLE_HALF_WIDTH_M, stride_m=0.1, com_height_m=0.26,
                        max_foot_lag_m=0.08).validate()
    # The step bounds of adaptive stepping (and of the capture bound): mighty's reach as the IK finds it.
    # Walk-anywhere: the body's move may change by 5 cm a step (a third of the 0.1 m stride ramps a 0.2 m/s
    # command up over three steps and the segment's mean trails it by 18 %).
    return dataclasses.replace(config, max_step_length_m=round(mighty_stride_limit_m(config), 4),
                               max_step_width_m=round(mighty_step_width_limit_m(config), 4),
                               walk_anywhere=dataclasses.replace(config.walk_anywhere, max_stride_change_m=0.05)
                               ).validate()


def ik_observer_for(config: WalkConfig, plant: MultibodyPlant | None = None, **tuning) -> IkObserver:
    """The :class:`~simreg_drake.blocks.ik_observer.IkObserver` of a validated config.

    Standing at ``com_height_m`` with the feet at +-``foot_y_m``, updated
    every ``control_period_s``, on ``plant`` (default: a new plant of
    ``mighty_urdf``, or of the bundled mighty); ``tuning`` goes to the IK
    (tolerances, iterations).
    """
    if plant is None:
        plant = mighty.make_mighty_plant(config.mighty_urdf)
    return IkObserver(plant, com_height_m=config.com_height_m, foot_y_m=config.foot_y_m,
                      period_s=config.control_period_s, **tuning)


REACH_TOLERANCE_M = 1e-4
"""Residual under which :func:`mighty_stride_limit_m` counts a pose as reached."""


# ----------------------------------------------------------------------------
# What mighty's legs reach


_STRIDE_LIMITS: dict = {}
"""mighty_stride_limit_m's results by (COM height, foot y)."""


def _largest_reached(reach, q, start: float) -> float:
    """The largest distance ``reach(q, d) -> (q, reached)`` reaches from ``start`` (reached or not): a
    continuation 5 mm at a time from the last pose reached, then bisection of the last interval to 0.1 mm."""
    good, step = start, 0.005
    while good < 1.0:
        q_try, ok = reach(q, good + step)
        if not ok:
            break
        q, good = q_try, good + step
    bad = good + step
    while bad - good > 1e-4:
        mid = 0.5 * (good + bad)
        q_try, ok = reach(q, mid)
        if ok:
            q, good = q_try, mid
        else:
            bad = mid
    return good


def _stride_limit(config: WalkConfig) -> float:
    ik = ik_observer_for(config, max_iterations=60, tolerance_m=1e-7)
    h, y = config.com_height_m, config.foot_y_m
    # With a toe-off the rear sole is pitched about its toe edge by up to toe_off_max_deg when it lifts.
    phi = math.radians(config.toe_off_max_deg)
    dx, dz = pitched_offset(phi, config.toe_off_edge_m)  # (0, 0) with flat feet

    def reach(q, s):
        # The walk brings the COM over the front sole before the rear foot
        # leaves the ground, so the rear leg must reach a full stride behind it.
        feet = [-s + dx, y, dz, 0.0, -y, 0.0]
        q, com_err, foot_err, ori_err = ik.solve(q, [0.0, 0.0, h], feet, sole_pitch=(phi, 0.0))
        return q, max(com_err, foot_err, ori_err * 0.05) < REACH_TOLERANCE_M

    return _largest_reached(reach, ik.initial_positions(), 0.0)


def _width_limit(config: WalkConfig) -> float:
    ik = ik_observer_for(config, max_iterations=60, tolerance_m=1e-7)
    h, y = config.com_height_m, config.foot_y_m

    def reach(q, w):
        # A sideways step: the feet w apart in y, the COM between them over the feet's x.
        feet = [0.0, y, 0.0, 0.0, y - w, 0.0]
        q, com_err, foot_err, ori_err = ik.solve(q, [0.0, y - 0.5 * w, h], feet)
        return q, max(com_err, foot_err, ori_err * 0.05) < REACH_TOLERANCE_M

    q, ok = reach(ik.initial_positions(), 2.0 * y)
    return _largest_reached(reach, q, 2.0 * y) if ok else 2.0 * y


_WIDTH_LIMITS: dict = {}


def mighty_step_width_limit_m(config: WalkConfig) -> float:
    """The widest step (m, the feet's lateral distance) mighty's legs reach at the config's COM height.

    Found with the IK as :func:`mighty_stride_limit_m` is: in double support
    with the feet side by side and the COM between them at ``com_height_m``,
    the torso upright and the soles flat, the largest lateral distance of the
    soles that is reachable within the joint limits (0.1 mm).  Cached per
    (COM height, foot y, URDF).
    """
    config.validate()
    key = (float(config.com_height_m), float(config.foot_y_m), config.mighty_urdf)
    if key not in _WIDTH_LIMITS:
        _WIDTH_LIMITS[key] = _width_limit(config)
    return _WIDTH_LIMITS[key]


def mighty_stride_limit_m(config: WalkConfig) -> float:
    """The longest stride (m) mighty's legs reach at the config's COM height.

    Found with the IK itself: in double support with the COM at (0, 0,
    ``com_height_m``) over the front sole, the torso upright and the soles
    flat at y = +-``foot_y_m``, the largest distance behind it at which the
    rear sole is reachable within the joint limits (0.1 mm): the walk
    carries the COM onto the front foot before the rear foot lifts, and
    ``max_foot_lag_m`` keeps the lifted foot from trailing farther.  With a
    toe-off (``toe_off_max_deg``) the rear sole is pitched that much about its
    toe edge.  Cached per (COM height, foot y, URDF, toe-off).
    """
    config.validate()
    key = (float(config.com_height_m), float(config.foot_y_m), config.mighty_urdf, float(config.toe_off_max_deg),
           float(config.toe_off_edge_m))
    if key not in _STRIDE_LIMITS:
        _STRIDE_LIMITS[key] = _stride_limit(config)
    return _STRIDE_LIMITS[key]


def validate_mighty_config(config: WalkConfig) -> WalkConfig:
    """Raises ConfigError when mighty cannot take the config's stride or stand at its COM height.

    The stride limit of a new ``mighty_urdf`` parses it (ConfigError naming
    it if it does not parse or is not mighty).
    """
    config.validate()
    try:
        limit = mighty_stride_limit_m(config)
    except StandingPoseError as e:
        raise ConfigError(f"com_height_m: mighty cannot stand with the COM at {config.com_height_m} m "
                          f"and the feet at +-{config.foot_y_m} m ({e})") from None
    if config.stride_m > limit:
        raise ConfigError(
            f"stride_m: mighty's legs reach a stride of at most {limit:.3f} m with the COM at "
            f"{config.com_height_m} m (mighty_stride_limit_m), got {config.stride_m}")
    return config


# ----------------------------------------------------------------------------
# The diagram


@dataclass
class MightyReplayDiagram(WalkingDiagram):
    """A :class:`~simreg_drake.sim.diagram.WalkingDiagram` whose walk is replayed on mighty.

    ``plant`` is mighty's MultibodyPlant, registered with ``scene_graph``
    (a subsystem); it is used for kinematics only and is not a subsystem,
    since a plant block would carry 53 integrated states nobody reads
    (``MultibodyPositionToGeometryPose`` poses its geometry from the IK).
    ``visualizer`` and ``markers`` are None without a Meshcat.
    """

    plant: MultibodyPlant | None = None
    scene_graph: SceneGraph | None = None
    meshcat: Meshcat | None = None
    visualizer: MeshcatVisualizer | None = None
    markers: WalkMarkers | None = None

    def initialize(self, context) -> None:
        """Puts the foot-target hold and filters at rest on the initial feet."""
        initialize_feet(self, context)

    def mighty_context(self, q):
        """A fresh plant context of mighty at positions q (e.g. a logged ``mighty_positions`` row)."""
        ctx = self.plant.CreateDefaultContext()
        self.plant.SetPositions(ctx, np.asarray(q, dtype=float))
        return ctx


def walk_length_m(config: WalkConfig, walk_command=None) -> float:
    """How far (m) the walk of ``config`` goes along +x: its steps at its stride, plus a sole; with a goal
    ``walk_command``, the goal's distance plus a sole."""
    goal = goal_of(walk_command)
    if goal is not None:
        return max(abs(goal[0]), abs(goal[1])) + 0.1
    return config.steps * config.stride_m + 0.1


def build_mighty_replay_diagram(config: WalkConfig, meshcat: Meshcat | None = None, *,
                                log_period_s: float | None = None, set_camera: bool = True,
                                validate: bool = True, with_loggers: bool = True,
                                walk_command=None, interactive: bool = False) -> MightyReplayDiagram:
    """The pendulum walk of Fig. 8 with mighty following it by IK (Fig. 13).

    Systems: the pendulum walk of :func:`~simreg_drake.models.pendulum.build_walking_diagram`
    (``plant`` is the InvertedPendulumPlant, the controller blocks keep their
    names), ``ik_observer`` (desired COM from ``ip_observer``, feet from
    ``swing_foot``, support from ``gait_transition``), ``mighty_to_pose``
    (MultibodyPositionToGeometryPose) and ``scene_graph``; with a Meshcat
    also ``meshcat_visualizer`` and ``markers`` (:class:`~simreg_drake.viz.markers.WalkMarkers`,
    Fig. 12's markers), and the camera is put on the walk
    (:func:`~simreg_drake.viz.recording.set_walk_camera`) unless ``set_camera`` is False.  Logs
    (``loggers[name]``, one shared sink ``log``) of :data:`~simreg_drake.models.controller.LOGGED_PORTS` and
    :data:`IK_LOGGED_PORTS`, every ``log_period_s`` (default the control
    period).  ``validate``: refuse a stride mighty cannot reach
    (:func:`validate_mighty_config`).  ``walk_command``: walk-anywhere's command or source, as for
    :func:`~simreg_drake.models.pendulum.build_walking_diagram`; the IK then turns the soles by the swing
    foot's ``foot_yaws``.  ``interactive`` (needs ``meshcat``): the live panel is the source, its push
    buttons push the pendulum the replay follows.
    """
    if validate:
        validate_mighty_config(config)
    else:
        config.validate()
    config = c = commanded_config(config, walk_command, interactive)
    builder = DiagramBuilder()
    pendulum = builder.AddNamedSystem("plant", InvertedPendulumPlant(
        gravity_mps2=c.gravity_mps2, com_height_m=c.com_height_m, mass_kg=c.mass_kg,
        initial_com_m=c.initial_com_m, optional_external_force=not interactive))
    systems = add_walking_controller(builder, config, pendulum.com_state_output, pendulum.zmp_input)
    systems["plant"] = pendulum

    scene_graph = builder.AddNamedSystem("scene_graph", SceneGraph())
    plant = MultibodyPlant(0.0)
    plant.set_name("mighty")
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    mighty.add_mighty(plant, urdf_path=config.mighty_urdf)
    plant.Finalize()
    ik = builder.AddNamedSystem("ik_observer", ik_observer_for(config, plant))
    systems["ik_observer"] = ik
    obs, swing, gait = systems["ip_observer"], systems["swing_foot"], systems["gait_transition"]
    builder.Connect(obs.desired_com_output, ik.desired_com_input)
    builder.Connect(swing.foot_positions_output, ik.foot_positions_input)
    builder.Connect(gait.support_output, ik.support_input)
    if c.walk_anywhere.enabled:
        builder.Connect(swing.foot_yaws_output, ik.foot_yaws_input)
    if interactive:
        from ..plants.push import PushForce
        push = systems["push_force"] = builder.AddNamedSystem("push_force", PushForce(period_s=c.control_period_s))
        builder.Connect(push.external_force_output, pendulum.external_force_input)
        add_live_panel(builder, systems, meshcat, push)
    else:
        connect_walk_command(builder, systems, command_source(walk_command))
    to_pose = builder.AddNamedSystem("mighty_to_pose", MultibodyPositionToGeometryPose(plant))
    builder.Connect(ik.mighty_positions_output, to_pose.get_input_port())
    builder.Connect(to_pose.get_output_port(), scene_graph.get_source_pose_port(plant.get_source_id()))

    visualizer = markers = None
    if meshcat is not None:
        visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, visualizer_params())
        visualizer.set_name("meshcat_visualizer")
        markers = builder.AddNamedSystem("markers", WalkMarkers(meshcat, c.sole, c.com_height_m))
        connect_walk_markers(builder, markers, systems)
        add_goal_marker(builder, markers, walk_command)
        if set_camera:
            set_walk_camera(meshcat, walk_length_m(config, walk_command), c.com_height_m)

    period = config.control_period_s if log_period_s is None else log_period_s
    loggers = add_port_loggers(builder, systems, logged_ports(config) + IK_LOGGED_PORTS if with_loggers else (),
                               period)
    diagram = builder.Build()
    diagram.set_name("simreg_walk_mighty")
    return MightyReplayDiagram(diagram=diagram, config=config, loggers=loggers, plant=plant,
                               scene_graph=scene_graph, meshcat=meshcat, visualizer=visualizer,
                               markers=markers)


def run_mighty_walk(config: WalkConfig, duration_s: float, meshcat: Meshcat | None = None, progress=None, *,
                    record: bool = True, realtime_rate: float | None = None, pushes=(),
                    controller: str = "simreg", walk_command=None, interactive: bool = False) -> ReplayResult:
    """Simulates the pendulum walk for ``duration_s`` s and replays it on mighty.

    The same run as :func:`~simreg_drake.models.pendulum.run_walk` (same
    results and fall test) plus the IK's logs and statistics
    (:class:`~simreg_drake.sim.results.ReplayResult`).  With a ``meshcat``
    the robot and the markers are drawn live; with ``record`` the run is
    also recorded into the Meshcat's animation and published at the end
    (save it with :func:`~simreg_drake.viz.recording.save_recording`).
    ``realtime_rate`` (e.g. 1.0) slows the simulation down for live
    viewing.  A kinematic replay takes no pushes and only the simreg
    controller (ConfigError otherwise).  Raises ConfigError for a stride
    mighty cannot reach.
    """
    if pushes:
        raise ConfigError("--push: not with --model mighty (a kinematic replay); push --model pendulum or "
                          "mighty-dynamic")
    if controller != "simreg":
        raise ConfigError(f"--controller: {controller} is not available for --model mighty (only simreg)")
    walking = build_mighty_replay_diagram(config, meshcat, walk_command=walk_command, interactive=interactive)
    with recording(walking.visualizer, record):
        base, context, data = simulate_walking(walking, duration_s, progress, realtime_rate)
    if interactive:
        add_panel_pushes(walking, context, base)
    ik = walking.system("ik_observer")
    q_idx, lower, upper = ik.joint_limits()
    q = data["mighty_positions"]
    angles = q[:, q_idx]
    if len(angles):
        fraction = (angles.max(axis=0) - angles.min(axis=0)) / (upper - lower)
        margin = np.minimum(angles - lower, upper - angles).min(axis=0)
    else:
        fraction = margin = np.zeros(len(q_idx))
    base.goal = goal_of(walk_command)
    return ReplayResult.extending(
        base, mighty_positions=q, com_error=data["ik_residuals"][:, 0],
        foot_error=data["ik_residuals"][:, 1],
        joint_names=tuple(mighty.JOINT_NAMES) if len(q_idx) == len(mighty.JOINT_NAMES) else (),
        joint_range_fraction=fraction, joint_limit_margin_rad=margin)
