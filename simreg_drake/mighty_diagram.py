"""Fig. 13: the pendulum walk replayed on mighty through inverse kinematics.

The COM dynamics stay the inverted pendulum's (section IV: "the fullbody
dynamics is not considered"); :class:`~simreg_drake.ik_observer.IkObserver`
turns the desired COM and the desired feet into mighty's joint angles, and
Drake's ``MultibodyPositionToGeometryPose`` poses mighty's geometry in a
``SceneGraph`` for ``MeshcatVisualizer``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams, SceneGraph
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.rendering import MultibodyPositionToGeometryPose

from . import mighty
from .config import WalkConfig
from .diagram import LOGGED_PORTS, WalkingDiagram, add_port_loggers, add_walking_controller
from .errors import ConfigError
from .ik_observer import IkObserver
from .markers import WalkMarkers, connect_walk_markers
from .pendulum_plant import InvertedPendulumPlant
from .walk import WalkResult, simulate_walking

IK_RESIDUAL_LOGGED_PORTS = (
    ("com_error", "ik_observer", "com_error"),
    ("foot_error", "ik_observer", "foot_error"),
)
"""The IK's residuals (m), logged by the replay and by the full body (whose pose the plant state gives)."""
IK_LOGGED_PORTS = (("mighty_positions", "ik_observer", "mighty_positions"),) + IK_RESIDUAL_LOGGED_PORTS
"""The IK ports the replay logs every control tick besides :data:`~simreg_drake.diagram.LOGGED_PORTS`."""

REACH_TOLERANCE_M = 1e-4
"""Residual under which :func:`mighty_stride_limit_m` counts a pose as reached."""


# ----------------------------------------------------------------------------
# What mighty's legs reach


_STRIDE_LIMITS: dict = {}
"""mighty_stride_limit_m's results by (COM height, foot y)."""


def _stride_limit(config: WalkConfig) -> float:
    ik = IkObserver(config, max_iterations=60, tolerance_m=1e-7)
    h, y = config.com_height_m, config.foot_y_m
    q = ik.initial_positions()

    def reach(q, s):
        # The walk brings the COM over the front sole before the rear foot
        # leaves the ground, so the rear leg must reach a full stride behind it.
        feet = [-s, y, 0.0, 0.0, -y, 0.0]
        q, com_err, foot_err, ori_err = ik.solve(q, [0.0, 0.0, h], feet)
        return q, max(com_err, foot_err, ori_err * 0.05) < REACH_TOLERANCE_M

    # Continuation: spread the feet 5 mm at a time from the standing pose,
    # then bisect the last interval to 0.1 mm.
    good, step = 0.0, 0.005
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


def mighty_stride_limit_m(config: WalkConfig) -> float:
    """The longest stride (m) mighty's legs reach at the config's COM height.

    Found with the IK itself: in double support with the COM at (0, 0,
    ``com_height_m``) over the front sole, the torso upright and the soles
    flat at y = +-``foot_y_m``, the largest distance behind it at which the
    rear sole is reachable within the joint limits (0.1 mm): the walk
    carries the COM onto the front foot before the rear foot lifts, and
    ``max_foot_lag_m`` keeps the lifted foot from trailing farther.  Cached
    per (COM height, foot y, URDF).
    """
    config.validate()
    key = (float(config.com_height_m), float(config.foot_y_m), config.mighty_urdf)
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
    except mighty.StandingPoseError as e:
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
    """A :class:`~simreg_drake.diagram.WalkingDiagram` whose walk is replayed on mighty.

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

    def mighty_context(self, q):
        """A fresh plant context of mighty at positions q (e.g. a logged ``mighty_positions`` row)."""
        ctx = self.plant.CreateDefaultContext()
        self.plant.SetPositions(ctx, np.asarray(q, dtype=float))
        return ctx


def set_replay_camera(meshcat: Meshcat, config: WalkConfig) -> None:
    """Looks at the whole walk from the robot's right, a little ahead and above the hips.

    The robot walks from left to right across the view (world +x).
    """
    length = max(0.3, config.steps * config.stride_m + 0.1)
    target = np.array([0.45 * length, 0.0, 0.15])
    meshcat.SetCameraPose(target + np.array([0.15, -(0.4 + 0.6 * length), 0.3]), target)


def build_mighty_replay_diagram(config: WalkConfig, meshcat: Meshcat | None = None, *,
                                log_period_s: float | None = None, set_camera: bool = True,
                                validate: bool = True, with_loggers: bool = True) -> MightyReplayDiagram:
    """The pendulum walk of Fig. 8 with mighty following it by IK (Fig. 13).

    Systems: the pendulum walk of :func:`~simreg_drake.diagram.build_walking_diagram`
    (``plant`` is the InvertedPendulumPlant, the controller blocks keep their
    names), ``ik_observer`` (desired COM from ``ip_observer``, feet from
    ``swing_foot``, support from ``gait_transition``), ``mighty_to_pose``
    (MultibodyPositionToGeometryPose) and ``scene_graph``; with a Meshcat
    also ``meshcat_visualizer`` and ``markers`` (:class:`~simreg_drake.markers.WalkMarkers`,
    Fig. 12's markers), and the camera is put on the walk
    (:func:`set_replay_camera`) unless ``set_camera`` is False.  Loggers
    ``log_<name>`` for :data:`~simreg_drake.diagram.LOGGED_PORTS` and
    :data:`IK_LOGGED_PORTS`, every ``log_period_s`` (default the control
    period).  ``validate``: refuse a stride mighty cannot reach
    (:func:`validate_mighty_config`).
    """
    if validate:
        validate_mighty_config(config)
    else:
        config.validate()
    builder = DiagramBuilder()
    pendulum = builder.AddNamedSystem("plant", InvertedPendulumPlant(config))
    systems = add_walking_controller(builder, config, pendulum.com_state_output, pendulum.zmp_input)
    systems["plant"] = pendulum

    scene_graph = builder.AddNamedSystem("scene_graph", SceneGraph())
    plant = MultibodyPlant(0.0)
    plant.set_name("mighty")
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    mighty.add_mighty(plant, urdf_path=config.mighty_urdf)
    plant.Finalize()
    ik = builder.AddNamedSystem("ik_observer", IkObserver(config, plant=plant))
    systems["ik_observer"] = ik
    obs, swing, gait = systems["ip_observer"], systems["swing_foot"], systems["gait_transition"]
    builder.Connect(obs.desired_com_output, ik.desired_com_input)
    builder.Connect(swing.foot_positions_output, ik.foot_positions_input)
    builder.Connect(gait.support_output, ik.support_input)
    to_pose = builder.AddNamedSystem("mighty_to_pose", MultibodyPositionToGeometryPose(plant))
    builder.Connect(ik.mighty_positions_output, to_pose.get_input_port())
    builder.Connect(to_pose.get_output_port(), scene_graph.get_source_pose_port(plant.get_source_id()))

    visualizer = markers = None
    if meshcat is not None:
        visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, MeshcatVisualizerParams())
        visualizer.set_name("meshcat_visualizer")
        markers = builder.AddNamedSystem("markers", WalkMarkers(meshcat, config))
        connect_walk_markers(builder, markers, systems)
        if set_camera:
            set_replay_camera(meshcat, config)

    period = config.control_period_s if log_period_s is None else log_period_s
    loggers = add_port_loggers(builder, systems, LOGGED_PORTS + IK_LOGGED_PORTS if with_loggers else (), period)
    diagram = builder.Build()
    diagram.set_name("simreg_walk_mighty")
    return MightyReplayDiagram(diagram=diagram, config=config, loggers=loggers, plant=plant,
                               scene_graph=scene_graph, meshcat=meshcat, visualizer=visualizer,
                               markers=markers)


# ----------------------------------------------------------------------------
# Running it


@dataclass
class MightyWalkResult(WalkResult):
    """A :class:`~simreg_drake.walk.WalkResult` plus the IK's logs and statistics.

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


def simulate_walking_diagram(walking: WalkingDiagram, duration_s: float, progress=None,
                             realtime_rate: float | None = None, fall_check=None):
    """:func:`simreg_drake.walk.simulate_walking` (kept under this name for callers of this module)."""
    return simulate_walking(walking, duration_s, progress, realtime_rate, fall_check)


def run_mighty_walk(config: WalkConfig, duration_s: float, meshcat: Meshcat | None = None, progress=None, *,
                    record: bool = True, realtime_rate: float | None = None) -> MightyWalkResult:
    """Simulates the pendulum walk for ``duration_s`` s and replays it on mighty.

    The same run as :func:`~simreg_drake.walk.run_walk` (same results and
    fall test) plus the IK's logs and statistics (:class:`MightyWalkResult`).
    With a ``meshcat`` the robot and the markers are drawn live; with
    ``record`` the run is also recorded into the Meshcat's animation and
    published at the end (save it with :func:`save_recording`).
    ``realtime_rate`` (e.g. 1.0) slows the simulation down for live viewing.
    Raises ConfigError for a stride mighty cannot reach.
    """
    walking = build_mighty_replay_diagram(config, meshcat)
    if meshcat is not None and record:
        walking.visualizer.StartRecording(set_transforms_while_recording=True)
    base, context, data = simulate_walking_diagram(walking, duration_s, progress, realtime_rate)
    if meshcat is not None and record:
        walking.visualizer.StopRecording()
        walking.visualizer.PublishRecording()
    ik = walking.system("ik_observer")
    q_idx, lower, upper = ik.joint_limits()
    q = data["mighty_positions"]
    angles = q[:, q_idx]
    if len(angles):
        fraction = (angles.max(axis=0) - angles.min(axis=0)) / (upper - lower)
        margin = np.minimum(angles - lower, upper - angles).min(axis=0)
    else:
        fraction = margin = np.zeros(len(q_idx))
    fields = {f: getattr(base, f) for f in WalkResult.__dataclass_fields__}
    return MightyWalkResult(
        **fields, mighty_positions=q, com_error=data["com_error"][:, 0], foot_error=data["foot_error"][:, 0],
        joint_names=tuple(mighty.JOINT_NAMES) if len(q_idx) == len(mighty.JOINT_NAMES) else (),
        joint_range_fraction=fraction, joint_limit_margin_rad=margin)


def save_recording(meshcat: Meshcat, path: str | Path) -> Path:
    """Writes the Meshcat scene and its published recording as one offline HTML file.

    The file (``Meshcat.StaticHtml``) embeds meshcat's JavaScript and every
    mesh, so it opens from disk with no server and no network.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(meshcat.StaticHtml())
    return path
