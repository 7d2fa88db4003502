"""Typed configuration of the walking diagram.

Every parameter of the controller and of the pendulum plant lives in
:class:`WalkConfig`, a dataclass that Drake's ``yaml_load_typed`` reads and
``yaml_dump_typed`` writes.  The defaults are the values of section IV of the
paper (Sugihara, ICRA 2008).  Units are in the field names: ``_m`` metres,
``_s`` seconds, ``_kg`` kilograms, ``_mps`` metres per second, poles in 1/s.

World frame: x forward, y to the left, z up, ground at z = 0.
"""


import copy
import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from .core.foot_location import FootLocationParams
from .core.polygon import Sole
from .core.stepping import AdaptiveStepping, StepBounds
from .core.swing import SWING_PROFILES, descent_duration_s
from .errors import ConfigError

#: ``reading`` values.  ``literal`` is the paper as printed (lateral reference on
#: the pivot foot, jumping at touchdown; after the last step the reference goes
#: straight to the feet midpoint).  ``modified`` is the smallest change that
#: walks at every stride from 0.1 to 0.3 m (docs/paper.md, "Readings").
READINGS = ("modified", "literal")
FEET = ("left", "right")


@dataclass
class FullBodyConfig:
    """Physics and joint servos of mighty in Drake's full dynamics (``--model mighty-dynamic``)."""

    time_step_s: float = 0.001
    """Discrete MultibodyPlant step (SAP contact solver)."""
    kp_nm_per_rad: float = 200.0
    """Joint PD stiffness of every actuator (Drake's PD-controlled actuators)."""
    kd_nms_per_rad: float = 2.0
    """Joint PD damping."""
    friction: float = 1.0
    """Coulomb friction coefficient (static = dynamic) between soles and ground."""
    contact_sphere_radius_m: float = 0.002
    """Point contact: a sphere of this radius at each sole corner, bottom flush with the sole."""
    contact_threshold_n: float = 2.0
    """A foot is on the ground when its normal force exceeds this."""
    fall_height_fraction: float = 0.7
    """Fallen when the torso is lower than this fraction of its standing height."""
    feedforward: bool = False
    """Beyond the paper: add to the PD servos the joint torques of the
    inverse dynamics of the desired motion (the IK's pose, its velocities
    and accelerations resolved from the desired COM and feet), the ground
    reaction shared between the grounded feet after the desired ZMP.
    Without it the servos sag under load (the COM 1 mm, the stance ankle
    tilting the whole robot) and the swing leg lags its target by
    centimetres."""
    feedforward_cop_margin_m: float = 0.006
    """With ``feedforward``: the centre of pressure the feed-forward asks of
    a foot stays this far (m) inside the real sole, so the feed-forward
    never tips a foot over its edge."""
    momentum_compensation: bool = False
    """Beyond the paper (needs ``feedforward``): the ZMP offset that the
    angular momentum of the desired motion (mostly the swinging leg's)
    causes, -dL/dt / (m g), is taken out of the ZMP driving the IP observer,
    so the desired COM moves to compensate it and the real ZMP is the
    desired one (the pendulum has no swinging leg; mighty's legs are 44 %
    of its mass)."""

    stance_feedback: bool = False
    """Beyond the paper: in single support the swinging sole's target (x,
    y) is moved by minus the stance sole's measured offset from its
    footprint (``stance_feedback``), so the offsets of the real soles from
    their footprints do not carry into the next landings and add up."""
    contact_touchdown_theta: float = 1.0
    """The swing foot also lands (touchdown of the gait transition) when the
    plant reports it on the ground (``foot_contact``) once its swing
    progress theta of eq. (10) reaches this, in (0, 1]; 1: only theta = 1
    (the paper's kinematic touchdown).  A real foot, a millimetre or two
    low, meets the ground some 10 ms before theta = 1, still moving."""

    force_difference_gain_m_per_ns: float = 0.0
    """Beyond the paper: in double support the soles' height targets move
    apart at this rate (m/(N s)) per newton of error between the measured
    and the desired split of the weight (the desired ZMP's, lever rule), so
    the real ZMP follows the desired one between the feet (foot force
    difference control, ``foot_force_control``); 0 disables."""
    force_difference_leak_s: float = 0.2
    """Time constant (s) with which that height difference returns to 0."""
    force_difference_filter_s: float = 0.02
    """Time constant (s) of the low-pass on the measured normal forces it
    feeds back (unfiltered, standing rang at 50 Hz)."""

    foot_damping_nms_per_rad: float = 0.0
    """Beyond the paper: foot damping control (``foot_damping``): each
    grounded sole's pitch and roll targets turn at its ankle-torque error
    (the measured centre of pressure against the desired ZMP's nearest
    point of the sole, times its normal force) over this damping (N m
    s/rad), so a sole on uneven ground presses where the desired ZMP asks
    (pitch in single support only); 0 disables.  For uneven ground: 10
    (docs/full_body.md)."""
    foot_damping_leak_s: float = 1.0
    """Time constant (s) with which the damping's angles return to level."""
    foot_damping_limit_deg: float = 8.0
    """The damping's angles stay within this (deg) of level."""

    # --- the realistic plant (docs/full_body.md, "The realistic plant"): each off by default; its
    # documented "realistic" value is what :func:`realistic` sets ---
    joint_damping_nms_per_rad: float = 0.0
    """Viscous joint friction (N m s/rad) of every joint of the plant, Drake's
    joint damping (``RevoluteJoint.set_default_damping``, implicit in SAP).
    Realistic: 0.05 (the gearheads' viscous loss, about 2 % of the servos'
    own damping).  The controller does not know it."""
    joint_coulomb_friction_fraction: float = 0.0
    """Coulomb joint friction of the plant: each joint feels
    -tau_c tanh(v / ``joint_coulomb_speed_radps``) with tau_c this fraction
    of its motor's stall torque (the URDF's effort limit),
    :class:`~simreg_drake.plants.joint_friction.JointFriction` through the
    plant's applied generalized force.  Realistic: 0.03 (0.2 N m at the
    6.6 N m hip and knee motors, 0.08 N m at the 2.8 N m ones).  The
    controller does not know it."""
    joint_coulomb_speed_radps: float = 0.05
    """The joint speed (rad/s) over which the Coulomb friction's tanh rises
    (the regularisation of the sign; explicit in the time step, stable while
    tau_c / this is below the servos' damping plus 2 (reflected inertia) /
    time step)."""
    rotor_inertia: bool = True
    """The plant's motors have their rotor and gear inertia, reflected
    through the gear ratio (G^2 (J_rotor + J_gear), mighty.ztk's motors:
    0.0047 - 0.0133 kg m^2, Drake's ``JointActuator`` rotor inertia and gear
    ratio from the URDF).  On by default (the bundled URDF has always carried
    it, and the controller's models too); false takes it out of the plant
    only, for comparison."""
    sensors: bool = False
    """The controller measures through mighty's sensors instead of the
    plant's exact state: joint encoders, the torso's attitude (IMU) and a
    force sensor in each foot (:mod:`~simreg_drake.plants.sensors`, with the
    noise and latency below), and a state estimator turns them into the COM
    state, the soles' positions, the feet's forces and contact
    (:mod:`~simreg_drake.extensions.state_estimation`: kinematics of the
    measured joint angles and attitude from the pivot sole, a Kalman filter
    on the linear inverted pendulum driven by the measured ZMP).  Realistic:
    true."""
    sensor_latency_s: float = 0.0
    """With ``sensors``: every measurement reaches the controller this late
    (s, a whole number of control periods; a discrete delay line).
    Realistic: 0.002."""
    encoder_noise_rad: float = 0.0
    """With ``sensors``: standard deviation (rad) of the white noise on each
    measured joint angle.  Realistic: 0.001."""
    attitude_noise_deg: float = 0.0
    """With ``sensors``: standard deviation (deg) of the white noise on the
    measured torso attitude (a rotation about each axis).  Realistic: 0.5."""
    foot_force_noise_fraction: float = 0.0
    """With ``sensors``: standard deviation of the white noise on each foot's
    measured normal force, as a fraction of the robot's weight m g (the
    sensor's full scale), and on its two moments, as that fraction of m g
    times 0.05 m.  Realistic: 0.02."""
    sensor_seed: int = 0
    """Seed of the sensors' noise (:class:`~simreg_drake.plants.sensors.SensorNoise`: the same seed, the
    same noise tick by tick)."""
    mass_scale: float = 1.0
    """Model error the controller does not know: the plant's link masses (and
    inertias) scaled by this, so its total mass is this times mighty's.
    Realistic: 0.9 - 1.1 (the preset: 1.1)."""
    link_com_shift_m: float = 0.0
    """Model error the controller does not know: each link's COM of the plant
    moved by a seeded random vector (uniform direction, length uniform in
    [0, this], m).  Realistic: 0.005."""
    model_error_seed: int = 0
    """Seed of the links' COM shifts."""
    ground_slope_deg: float = 0.0
    """The ground rises by this angle (deg) along +x (negative: downhill), a
    plane through the origin.  The controller knows it (as a robot knows its
    terrain map): its COM and feet follow the plane and its soles are pitched
    to it.  Realistic: 3 (and -3)."""
    ground_bump_height_m: float = 0.0
    """Uneven ground the controller does not know: the ground is a field of
    square tiles (``ground_bump_size_m``) whose tops are moved up or down by
    a seeded uniform draw in [-this, this] (m); the tiles under the initial
    stance are level.  Realistic: 0.003."""
    ground_bump_size_m: float = 0.025
    """Side (m) of the uneven ground's tiles."""
    ground_seed: int = 0
    """Seed of the uneven ground's tile heights."""

    def validate(self) -> "FullBodyConfig":
        for name in ("time_step_s", "kp_nm_per_rad", "kd_nms_per_rad", "friction",
                     "contact_sphere_radius_m", "contact_threshold_n"):
            _positive(self, f"full_body.{name}", getattr(self, name))
        if not _finite(self.time_step_s) or self.time_step_s > 0.01:
            raise ConfigError(f"full_body.time_step_s: must be in (0, 0.01] s, got {self.time_step_s}")
        v = self.force_difference_gain_m_per_ns
        if not _finite(v) or v < 0:
            raise ConfigError(f"full_body.force_difference_gain_m_per_ns: must be >= 0 m/(N s) (0 disables), got {v}")
        _positive(self, "full_body.force_difference_leak_s", self.force_difference_leak_s)
        _positive(self, "full_body.force_difference_filter_s", self.force_difference_filter_s)
        v = self.foot_damping_nms_per_rad
        if not _finite(v) or v < 0:
            raise ConfigError(f"full_body.foot_damping_nms_per_rad: must be >= 0 N m s/rad (0 disables), got {v}")
        _positive(self, "full_body.foot_damping_leak_s", self.foot_damping_leak_s)
        v = self.foot_damping_limit_deg
        if not _finite(v) or not 0.0 < v <= 30.0:
            raise ConfigError(f"full_body.foot_damping_limit_deg: must be in (0, 30] deg, got {v}")
        v = self.contact_touchdown_theta
        if not _finite(v) or not 0.0 < v <= 1.0:
            raise ConfigError(f"full_body.contact_touchdown_theta: must be in (0, 1], got {v}")
        v = self.fall_height_fraction
        if not _finite(v) or not 0.0 < v < 1.0:
            raise ConfigError(f"full_body.fall_height_fraction: must be in (0, 1), got {v}")
        for name in ("feedforward", "momentum_compensation", "stance_feedback"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(f"full_body.{name}: must be true or false, got {getattr(self, name)!r}")
        v = self.feedforward_cop_margin_m
        if not _finite(v) or not 0.0 <= v < 0.03:
            raise ConfigError(f"full_body.feedforward_cop_margin_m: must be in [0, 0.03) m, got {v}")
        if self.momentum_compensation and not self.feedforward:
            raise ConfigError("full_body.momentum_compensation: needs full_body.feedforward")
        self._validate_realistic()
        return self

    def _validate_realistic(self) -> None:
        """The realistic plant's fields (ConfigError naming the first out of range)."""
        for name, hi in (("joint_damping_nms_per_rad", 10.0), ("encoder_noise_rad", 0.1),
                         ("attitude_noise_deg", 10.0), ("foot_force_noise_fraction", 0.5)):
            v = getattr(self, name)
            if not _finite(v) or not 0.0 <= v <= hi:
                raise ConfigError(f"full_body.{name}: must be in [0, {hi:g}] (0: off), got {v}")
        v = self.joint_coulomb_friction_fraction
        if not _finite(v) or not 0.0 <= v < 0.5:
            raise ConfigError(f"full_body.joint_coulomb_friction_fraction: must be in [0, 0.5) of the stall "
                              f"torque (0: off), got {v}")
        _positive(self, "full_body.joint_coulomb_speed_radps", self.joint_coulomb_speed_radps)
        for name in ("rotor_inertia", "sensors"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(f"full_body.{name}: must be true or false, got {getattr(self, name)!r}")
        v = self.sensor_latency_s
        if not _finite(v) or not 0.0 <= v <= 0.05:
            raise ConfigError(f"full_body.sensor_latency_s: must be in [0, 0.05] s, got {v}")
        if not self.sensors:
            for name in ("sensor_latency_s", "encoder_noise_rad", "attitude_noise_deg", "foot_force_noise_fraction"):
                if getattr(self, name) != 0.0:
                    raise ConfigError(f"full_body.{name}: needs full_body.sensors true (the sensor stage), "
                                      f"got {getattr(self, name)} with sensors false")
        for name in ("sensor_seed", "model_error_seed", "ground_seed"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v < 2 ** 31:
                raise ConfigError(f"full_body.{name}: must be an integer in [0, 2^31), got {v!r}")
        v = self.mass_scale
        if not _finite(v) or not 0.5 <= v <= 2.0:
            raise ConfigError(f"full_body.mass_scale: must be in [0.5, 2] (1: mighty's mass), got {v}")
        v = self.link_com_shift_m
        if not _finite(v) or not 0.0 <= v <= 0.02:
            raise ConfigError(f"full_body.link_com_shift_m: must be in [0, 0.02] m (0: off), got {v}")
        v = self.ground_slope_deg
        if not _finite(v) or not -15.0 <= v <= 15.0:
            raise ConfigError(f"full_body.ground_slope_deg: must be in [-15, 15] deg, got {v}")
        v = self.ground_bump_height_m
        if not _finite(v) or not 0.0 <= v <= 0.02:
            raise ConfigError(f"full_body.ground_bump_height_m: must be in [0, 0.02] m (0: flat), got {v}")
        v = self.ground_bump_size_m
        if not _finite(v) or not 0.005 <= v <= 1.0:
            raise ConfigError(f"full_body.ground_bump_size_m: must be in [0.005, 1] m, got {v}")


@dataclass
class WalkAnywhereConfig:
    """Walk-anywhere (docs/walk_anywhere.md): the walk goes where a ``walk_command`` tells it.

    Inactive unless ``enabled`` or a command source is given (``walk --goal``,
    ``--command``, ``--interactive``): the paper's straight walk is untouched.
    Step limits: :meth:`WalkConfig.step_limits`
    (:class:`~simreg_drake.core.command.StepLimits` for the walk's stride).
    """

    enabled: bool = False
    """Build the controller with the ``walk_command`` input port (exported by the Diagram when no source
    is given), so a joystick or a planner can drive the walk."""
    max_yaw_deg: float = 30.0
    """The most a sole turns in one swing, and stands turned from the other (deg, (0, 45])."""
    clearance_m: float = 0.002
    """Least gap (m) the step planner leaves between the two soles beyond touching."""
    max_sideways_m: float = 0.0
    """How much wider than the stance a side step may put the feet (m, [0, 0.3]); 0: a third of the stride."""
    max_stride_change_m: float = 0.0
    """Largest change of the body's move from one step to the next (m, [0, 0.3]); 0: a third of the stride."""
    target_beyond: float = 0.05
    """The kicking foot aims this fraction of its step beyond the planned landing, so the filtered foot
    crosses theta = 1 instead of creeping up to it ([0, 0.5])."""
    iota_deadband_m2: float = 1e-6
    """Eq. (7)'s iota within this below 0 counts as 0 (a COM at rest does not step; m^2, [0, 1e-3])."""
    replan_before_theta: float = 0.5
    """The landing of the swing under way follows the command until this swing progress ([0, 1])."""
    min_swing_s: float = 0.0
    """A swing lasts at least this long (s, [0, 1]): theta of eq. (10) is held to the elapsed fraction of it,
    so a short step lifts the foot for that long (the full body's COM needs it to move onto the pivot)."""
    catch_up: bool = True
    """Velocity mode: the steps catch up with the commanded body (the command integrated over time), up to
    what a step can make up, so a segment's mean speed follows the command instead of trailing it by the
    start-up ramp and the step a change comes late."""
    max_yaw_rate_radps: float = 0.0
    """With ``foot_max_speed_mps`` (the bounded swing): the swinging sole's largest yaw rate (rad/s, [0, 50]);
    0: the foot's speed bound over the sole's half length."""
    max_yaw_accel_radps2: float = 0.0
    """With ``foot_max_speed_mps``: the swinging sole's largest yaw acceleration (rad/s^2, [0, 500]); 0: the
    foot's acceleration bound over the sole's half length."""
    blend_short_steps: bool = False
    """The lateral reference of single support moves toward the landing foot over every swing (the modified
    reading's blend), not only over steps whose reference is outside the pivot sole."""
    liftoff_capture_margin_m: float = -1.0
    """>= 0: a foot lifts only once the COM's capture point is within this (m) of the pivot sole across the
    pivot's heading, besides the paper's rule (the desired ZMP in the pivot sole); negative: off ([-1, 0.1])."""

    def validate(self) -> "WalkAnywhereConfig":
        for name in ("enabled", "catch_up", "blend_short_steps"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(f"walk_anywhere.{name}: must be true or false, got {getattr(self, name)!r}")
        for name, lo, hi in (("max_yaw_deg", 0.0, 45.0), ("clearance_m", 0.0, 0.05),
                             ("target_beyond", 0.0, 0.5), ("iota_deadband_m2", 0.0, 1e-3),
                             ("replan_before_theta", 0.0, 1.0), ("min_swing_s", 0.0, 1.0),
                             ("max_sideways_m", 0.0, 0.3), ("max_stride_change_m", 0.0, 0.3),
                             ("liftoff_capture_margin_m", -1.0, 0.1), ("max_yaw_rate_radps", 0.0, 50.0),
                             ("max_yaw_accel_radps2", 0.0, 500.0)):
            v = getattr(self, name)
            if not _finite(v) or not lo <= v <= hi or (name == "max_yaw_deg" and v == 0.0):
                bracket = "(" if name == "max_yaw_deg" else "["
                raise ConfigError(f"walk_anywhere.{name}: must be in {bracket}{lo:g}, {hi:g}], got {v!r}")
        return self


@dataclass
class WalkConfig:
    """All parameters of the simulated-regulator walk (section IV defaults)."""

    # --- inverted pendulum (eq. 1-3 with constant height) ---
    gravity_mps2: float = 9.8
    com_height_m: float = 0.27
    """Pendulum length: COM height above the ground (eq. 3, z - z_Z)."""
    mass_kg: float = 5.53
    """Mass at the pendulum tip (mighty's).  Only external forces see it."""

    # --- simulated regulator (eq. 4-5), poles in 1/s ---
    poles_x: list[float] = field(default_factory=lambda: [-3.0, -6.0, -10.0])
    poles_y: list[float] = field(default_factory=lambda: [-2.5, -25.0, -30.0])

    # --- IP observer (ref. [18]) ---
    observer_bandwidth_radps: float = 3.0
    """How fast the IP observer's desired COM is pulled toward the measured
    COM (critically damped error dynamics, rad/s).  Without effect on the
    pendulum plant, where both agree; on the full body a slow pull keeps
    the servo's sag from feeding back into the desired COM."""

    # --- foot planner (eq. 6-8) ---
    lambda_x: float = 2.0
    lambda_y: float = 3.0
    a_m2: float = 0.001
    """Eq. (8) smoothing constant (m^2): sqrt(a) is the corner's rounding."""
    inner_boundary_offset_m: float = 0.07
    """Eq. (8) y-bar: inner boundary of the swing foot = pivot y +- this."""

    max_foot_lag_m: float = 0.0
    """Beyond the paper: the kicking foot's x target never trails the COM by
    more than this (m), so a real leg can reach it; 0 disables (the paper)."""

    # --- swing foot (eq. 9-10) and the foot-target filter ---
    swing_height_m: float = 0.01
    filter_tau_s: float = 0.02
    """Time constant of the 1/(tau s + 1)^2 filter on the foot targets."""
    swing_profile: str = "ellipse"
    """``ellipse``: eq. (9), z = 2 h sqrt(theta (1 - theta)) (the paper).
    ``box``, beyond the paper, for the full-body model: the foot rises to h
    over the first 20 % of theta and comes down over the last 30 %, both
    smoothsteps (zero slope at lift-off and touchdown), holding h between:
    the ellipse leaves the ground and lands with infinite vertical speed
    and skims the ground over its last tenth, where a real foot, a few mm
    low from servo compliance, catches the ground short of its target."""
    foot_max_speed_mps: float = 0.0
    """Beyond the paper: with this and ``foot_max_accel_mps2`` > 0 the foot
    targets are followed by a speed- and acceleration-bounded trajectory
    (:mod:`~simreg_drake.extensions.bounded_swing`) instead of the 1/(tau s + 1)^2
    filter, whose response to a stride-long jump of the target starts at
    stride / tau^2 (250 m/s^2) -- more than a real leg can do, and a
    swinging leg that fast moves the real ZMP by decimetres.  0 disables
    (the paper's filter)."""
    foot_max_accel_mps2: float = 0.0
    """Beyond the paper: the acceleration bound of ``foot_max_speed_mps``."""
    land_on_circle: bool = False
    """Beyond the paper: the kicking foot's target is kept inside the
    landing circle of eq. (10), so the foot comes to rest on the circle
    (theta = 1) instead of crossing it at full speed: it lands without
    sliding (the paper's feet are points and land at any speed)."""
    swing_to_landing_point: bool = False
    """Beyond the paper: from lift-off on, the kicking foot's target is its
    landing point, the forward crossing of eq. (10)'s landing circle at
    eq. (6)'s lateral target (:func:`~simreg_drake.core.foot_location.landing_point_on_circle`),
    so the foot goes straight there at the swing's bounds and comes to rest
    on it (theta = 1) instead of trailing eq. (6)'s target, whose speed
    follows the COM's, across the circle.  The swing then lasts about as
    long every step whatever the COM's speed, and the foot lands without
    horizontal speed.  A recovery step (adaptive stepping) still aims at
    the capture point.  Needs the bounded swing (``foot_max_speed_mps``);
    excludes ``land_on_circle``."""

    touchdown_clearance_m: float = 0.0
    """Beyond the paper, landing by descent: the swing profile comes down to
    this height (m) over the landing point instead of to the ground, and
    from there the foot comes straight down at ``touchdown_descent_mps``
    until the plant reports it on the ground (the full body's
    ``foot_contact``), so it touches with little horizontal speed and at a
    known vertical one, wherever the ground is.  A foot that finds no
    ground lands at ``touchdown_search_depth_m`` below the expected one.
    The single support lasts the descent longer.  0: off (the paper: the
    foot lands when it reaches the landing circle, theta = 1).  The straight
    walk only (not walk-anywhere)."""
    touchdown_descent_mps: float = 0.05
    """Landing by descent: the foot's speed (m/s) straight down from ``touchdown_clearance_m``."""
    touchdown_search_depth_m: float = 0.005
    """Landing by descent: the lowest the foot goes looking for the ground, below the ground it expected (m)."""

    # --- toe-off (beyond the paper; extensions/toe_off.py) ---
    toe_off_max_deg: float = 0.0
    """Beyond the paper: in double support the rear sole's heel lifts about
    its toe edge by up to this (deg), as the desired COM gets ahead of it
    (:class:`~simreg_drake.extensions.toe_off.ToeOff`); its support is then
    the toe edge only.  0: off (flat feet, the paper)."""
    toe_off_start_m: float = 0.07
    """The heel starts to lift when the desired COM is this far (m) ahead of the rear footprint."""
    toe_off_full_m: float = 0.13
    """... and is lifted by ``toe_off_max_deg`` from this distance (m) on."""
    toe_off_edge_m: float = 0.0544
    """The toe edge (the heel lift's pivot) this far ahead of the foot point (m): mighty's toe
    (0.0564 m) less the 2 mm contact spheres' radius."""
    toe_off_rate_dps: float = 150.0
    """The heel lifts and comes down at most this fast (deg/s)."""
    toe_off_unpitch_theta: float = 0.3
    """After lift-off the swinging sole loses its pitch over this first part of its swing progress."""

    # --- goal-state transition (eq. 11) ---
    r: float = 0.9
    stride_m: float = 0.3
    steps: int = 6
    first_swing_foot: str = "right"
    reading: str = "modified"
    settle_speed_mps: float = 0.05
    """``modified`` reading only: after the last step the reference moves to
    the feet midpoint once the COM is slower than this."""

    # --- the legs' step bounds (both controllers and the capture bound) ---
    max_step_length_m: float = 0.45
    """A step lands at most this far from the pivot foot along x, ahead or behind (m)."""
    max_step_width_m: float = 0.25
    """A step lands at most this far from the pivot foot across, in y (m)."""
    min_swing_s: float = 0.15
    """A swing lasts at least this long (s)."""

    # --- adaptive stepping (beyond the paper; ``reading: modified`` only) ---
    adaptive_stepping: bool = True
    """Beyond the paper: the swing under way re-decides every tick where and
    when it lands (:mod:`~simreg_drake.core.stepping`): the landing circle of
    eq. (10) grows to reach ``capture_margin_m`` beyond the COM's capture
    point, the foot lands when it reaches the step bounds, early for a push
    toward the stance side, and recovery steps (beyond ``steps``) are taken
    in any stage while the simulated ZMP is more than ``recovery_margin_m``
    outside the double support; eq. (6)'s lateral ratio is then
    ``adaptive_lambda_y``.  Without effect under ``reading: literal`` (the
    paper as printed)."""
    capture_margin_m: float = 0.015
    """Adaptive stepping: a walk's step lands at least this far (m) beyond the COM's capture point, and a
    recovery step once the support holds the capture point this far inside (at least 0).  Negative: the
    landing circle grows only once the capture point is that far beyond the nominal landing point (the
    full body's undisturbed walk lands up to 9 mm behind it)."""
    recovery_margin_m: float = 0.03
    """Adaptive stepping: a recovery step is taken while the simulated ZMP is more than this (m) outside
    the double support (the undisturbed walks stay within 0.024 m)."""
    adaptive_lambda_y: float = 1.5
    """Adaptive stepping: eq. (6)'s lateral step ratio (> 1) in place of ``lambda_y`` (3 over-corrects a
    lateral push)."""
    liftoff_tolerance_m: float = 0.0
    """Beyond the paper: the walk's lift-off (the desired ZMP inside the pivoting sole, section II-B) also
    takes the desired ZMP up to this distance (m) outside that sole; the ZMP saturator then moves it into
    the sole at the lift-off, by at most this much.  0: the paper's rule.  The full body at strides
    beyond 0.07 m (:func:`~simreg_drake.models.mighty_dynamic.mighty_dynamic_walk_config`): 0.01, else
    its lateral weight transfer is late, the rear foot lifts with the COM too far ahead and the walk
    speeds up step after step.  Less than ``foot_y_m - sole_side_m`` (the standing ZMP's distance from
    a sole), so standing never lifts a foot."""

    # --- sole and initial stance ---
    sole_toe_m: float = 0.055
    sole_heel_m: float = 0.04
    sole_side_m: float = 0.035
    foot_y_m: float = 0.045
    """Initial feet at (0, +foot_y) left and (0, -foot_y) right."""
    initial_com_m: list[float] = field(default_factory=lambda: [0.0, 0.0])

    # --- the robot (--model mighty, mighty-dynamic) ---
    mighty_urdf: str = ""
    """Path of a URDF of mighty to load instead of the bundled
    ``models/mighty.urdf`` (e.g. with other masses): the same robot name,
    joint, link and frame names; relative paths are from the working
    folder.  Empty: the bundled model."""

    # --- full-body dynamics (--model mighty-dynamic only) ---
    full_body: FullBodyConfig = field(default_factory=FullBodyConfig)

    # --- walk-anywhere (goals, velocity commands, turning) ---
    walk_anywhere: WalkAnywhereConfig = field(default_factory=WalkAnywhereConfig)

    # --- sampling ---
    control_period_s: float = 0.001
    """Period of every discrete controller block (1 kHz)."""

    @property
    def omega(self) -> float:
        """sqrt(g / z) in 1/s (eq. 3 with z constant and zdd = 0)."""
        return math.sqrt(self.gravity_mps2 / self.com_height_m)

    @property
    def omega2(self) -> float:
        """g / z in 1/s^2."""
        return self.gravity_mps2 / self.com_height_m

    @property
    def sole(self) -> Sole:
        """The sole rectangle the controller knows (``sole_toe_m``, ``sole_heel_m``, ``sole_side_m``)."""
        return Sole(self.sole_toe_m, self.sole_heel_m, self.sole_side_m)

    @property
    def sole_half_length_m(self) -> float:
        """Half the sole's length (m): about how far its toe moves per radian when it turns (walk-anywhere
        weighs a sole's yaw with it)."""
        return 0.5 * (self.sole_toe_m + self.sole_heel_m)

    @property
    def initial_feet(self) -> tuple:
        """((left x, y), (right x, y)) of the initial stance (m): (0, +-``foot_y_m``)."""
        return (0.0, self.foot_y_m), (0.0, -self.foot_y_m)

    @property
    def foot_location(self) -> FootLocationParams:
        """The constants of eq. (6)-(8) for the foot planner (``adaptive_lambda_y`` with adaptive stepping)."""
        lambda_y = self.adaptive_lambda_y if self.adapts_steps else self.lambda_y
        return FootLocationParams(self.lambda_x, lambda_y, self.a_m2, self.inner_boundary_offset_m,
                                  self.max_foot_lag_m)

    @property
    def step_bounds(self) -> StepBounds:
        """The legs' step bounds (``max_step_length_m``, ``max_step_width_m``, ``min_swing_s``)."""
        return StepBounds(self.max_step_length_m, self.max_step_width_m, self.min_swing_s)

    @property
    def touchdown_descent_s(self) -> float:
        """Landing by descent: how long (s) the foot may come down looking for the ground (its
        clearance and search depth at ``touchdown_descent_mps``); 0 when ``touchdown_clearance_m`` is 0."""
        if self.touchdown_clearance_m <= 0.0:
            return 0.0
        return descent_duration_s(self.touchdown_clearance_m, self.touchdown_descent_mps,
                                  self.touchdown_search_depth_m)

    @property
    def adapts_steps(self) -> bool:
        """True when adaptive stepping acts: ``adaptive_stepping`` under ``reading: modified``."""
        return bool(self.adaptive_stepping) and self.reading == "modified"

    @property
    def adaptive(self) -> AdaptiveStepping | None:
        """The constants of adaptive stepping, or None when it does not act (:attr:`adapts_steps`)."""
        if not self.adapts_steps:
            return None
        return AdaptiveStepping(self.step_bounds, self.omega, self.capture_margin_m, self.recovery_margin_m,
                                self.inner_boundary_offset_m, self.sole_side_m, 2.0 * self.foot_y_m)

    def validate(self) -> "WalkConfig":
        """Raises ConfigError naming the first field out of its range."""
        _positive(self, "gravity_mps2")
        _positive(self, "com_height_m")
        _positive(self, "mass_kg")
        for name in ("poles_x", "poles_y"):
            poles = getattr(self, name)
            if len(poles) != 3:
                raise ConfigError(f"{name}: needs exactly 3 poles (1/s), got {len(poles)}")
            for p in poles:
                if not _finite(p) or p >= 0:
                    raise ConfigError(f"{name}: every pole must be real and negative (1/s), got {p}")
            if len(set(poles)) != 3:
                raise ConfigError(f"{name}: poles must be distinct, got {list(poles)}")
        for name in ("lambda_x", "lambda_y"):
            v = getattr(self, name)
            if not _finite(v) or v <= 1.0:
                raise ConfigError(f"{name}: must be > 1 (eq. 6), got {v}")
        _positive(self, "a_m2")
        _positive(self, "inner_boundary_offset_m")
        v = self.observer_bandwidth_radps
        if not _finite(v) or v < 0:
            raise ConfigError(f"observer_bandwidth_radps: must be >= 0 rad/s, got {v}")
        if not _finite(self.max_foot_lag_m) or self.max_foot_lag_m < 0:
            raise ConfigError(f"max_foot_lag_m: must be >= 0 m (0 disables), got {self.max_foot_lag_m}")
        v = self.swing_height_m
        if not _finite(v) or v < 0:
            raise ConfigError(f"swing_height_m: must be >= 0 m, got {v}")
        _positive(self, "filter_tau_s")
        if self.swing_profile not in SWING_PROFILES:
            raise ConfigError(f"swing_profile: must be one of {SWING_PROFILES}, got {self.swing_profile!r}")
        for name in ("foot_max_speed_mps", "foot_max_accel_mps2"):
            v = getattr(self, name)
            if not _finite(v) or v < 0:
                raise ConfigError(f"{name}: must be >= 0 (0 disables), got {v}")
        if (self.foot_max_speed_mps > 0) != (self.foot_max_accel_mps2 > 0):
            raise ConfigError("foot_max_speed_mps, foot_max_accel_mps2: set both (> 0) or neither (0), got "
                              f"{self.foot_max_speed_mps} and {self.foot_max_accel_mps2}")
        v = self.toe_off_max_deg
        if not _finite(v) or not 0.0 <= v <= 45.0:
            raise ConfigError(f"toe_off_max_deg: must be in [0, 45] deg (0: off), got {v}")
        if not (_finite(self.toe_off_start_m) and _finite(self.toe_off_full_m)
                and 0.0 <= self.toe_off_start_m < self.toe_off_full_m):
            raise ConfigError(f"toe_off_start_m, toe_off_full_m: need 0 <= start < full (m), got "
                              f"{self.toe_off_start_m} and {self.toe_off_full_m}")
        for name in ("toe_off_edge_m", "toe_off_rate_dps"):
            _positive(self, name)
        v = self.toe_off_unpitch_theta
        if not _finite(v) or not 0.0 < v <= 1.0:
            raise ConfigError(f"toe_off_unpitch_theta: must be in (0, 1], got {v}")
        if not isinstance(self.land_on_circle, bool):
            raise ConfigError(f"land_on_circle: must be true or false, got {self.land_on_circle!r}")
        if not isinstance(self.swing_to_landing_point, bool):
            raise ConfigError(f"swing_to_landing_point: must be true or false, got {self.swing_to_landing_point!r}")
        if self.swing_to_landing_point and self.land_on_circle:
            raise ConfigError("swing_to_landing_point, land_on_circle: at most one may be true")
        if self.swing_to_landing_point and self.foot_max_speed_mps <= 0:
            raise ConfigError("swing_to_landing_point: needs the bounded swing (foot_max_speed_mps, "
                              "foot_max_accel_mps2 > 0); the paper's filter would jump the foot to its landing point")
        v = self.touchdown_clearance_m
        if not _finite(v) or v < 0.0 or (v > 0.0 and v >= self.swing_height_m):
            raise ConfigError(f"touchdown_clearance_m: must be in [0, swing_height_m = {self.swing_height_m:g}) m "
                              f"(0: off), got {v}")
        v = self.touchdown_descent_mps
        if not _finite(v) or not 0.0 < v <= 1.0:
            raise ConfigError(f"touchdown_descent_mps: must be in (0, 1] m/s, got {v}")
        v = self.touchdown_search_depth_m
        if not _finite(v) or not 0.0 <= v <= 0.05:
            raise ConfigError(f"touchdown_search_depth_m: must be in [0, 0.05] m, got {v}")
        if not _finite(self.r) or not 0.0 < self.r < 1.0:
            raise ConfigError(f"r: must be in (0, 1) (eq. 11), got {self.r}")
        if not _finite(self.stride_m) or self.stride_m < 0:
            raise ConfigError(f"stride_m: must be >= 0 m, got {self.stride_m}")
        if isinstance(self.steps, bool) or not isinstance(self.steps, int) or self.steps < 0:
            raise ConfigError(f"steps: must be an integer >= 0, got {self.steps!r}")
        if self.first_swing_foot not in FEET:
            raise ConfigError(f"first_swing_foot: must be one of {FEET}, got {self.first_swing_foot!r}")
        if self.reading not in READINGS:
            raise ConfigError(f"reading: must be one of {READINGS}, got {self.reading!r}")
        _positive(self, "settle_speed_mps")
        for name in ("max_step_length_m", "max_step_width_m"):
            v = getattr(self, name)
            if not _finite(v) or not 0.0 < v <= 2.0:
                raise ConfigError(f"{name}: must be in (0, 2] m, got {v}")
        if self.max_step_width_m <= self.inner_boundary_offset_m:
            raise ConfigError(f"max_step_width_m: must be > inner_boundary_offset_m = {self.inner_boundary_offset_m} m "
                              f"(a step must clear eq. 8's inner boundary), got {self.max_step_width_m}")
        v = self.min_swing_s
        if not _finite(v) or not 0.0 <= v <= 2.0:
            raise ConfigError(f"min_swing_s: must be in [0, 2] s, got {v}")
        if not isinstance(self.adaptive_stepping, bool):
            raise ConfigError(f"adaptive_stepping: must be true or false, got {self.adaptive_stepping!r}")
        v = self.capture_margin_m
        if not _finite(v) or not -0.2 <= v <= 0.5:
            raise ConfigError(f"capture_margin_m: must be in [-0.2, 0.5] m, got {v}")
        v = self.recovery_margin_m
        if not _finite(v) or not 0.0 <= v <= 0.5:
            raise ConfigError(f"recovery_margin_m: must be in [0, 0.5] m, got {v}")
        v = self.adaptive_lambda_y
        if not _finite(v) or v <= 1.0:
            raise ConfigError(f"adaptive_lambda_y: must be > 1 (eq. 6), got {v}")
        for name in ("sole_toe_m", "sole_heel_m", "sole_side_m"):
            _positive(self, name)
        _positive(self, "foot_y_m")
        if self.foot_y_m <= self.sole_side_m:
            raise ConfigError(
                f"foot_y_m: must be > sole_side_m = {self.sole_side_m} m so the soles do not "
                f"overlap, got {self.foot_y_m}")
        v = self.liftoff_tolerance_m
        gap = min(self.foot_y_m - self.sole_side_m, 0.05)
        if not _finite(v) or not 0.0 <= v < gap:
            raise ConfigError(f"liftoff_tolerance_m: must be in [0, {gap:g}) m (less than foot_y_m - sole_side_m, "
                              f"the standing ZMP's distance from a sole), got {v}")
        if len(self.initial_com_m) != 2 or not all(_finite(v) for v in self.initial_com_m):
            raise ConfigError(f"initial_com_m: needs 2 finite values (x, y) in m, got {self.initial_com_m}")
        v = self.control_period_s
        if not _finite(v) or not 1e-4 <= v <= 0.01:
            raise ConfigError(f"control_period_s: must be in [0.0001, 0.01] s (10 kHz to 100 Hz), got {v}")
        if not isinstance(self.mighty_urdf, str):
            raise ConfigError(f"mighty_urdf: must be a path (string), got {self.mighty_urdf!r}")
        if self.mighty_urdf:
            p = Path(self.mighty_urdf)
            if not p.exists():
                raise ConfigError(f"mighty_urdf: no such file: {self.mighty_urdf}")
            if not p.is_file():
                raise ConfigError(f"mighty_urdf: {self.mighty_urdf} is not a regular file")
        if not isinstance(self.full_body, FullBodyConfig):
            raise ConfigError(f"full_body: must be a mapping of FullBodyConfig fields, got {self.full_body!r}")
        self.full_body.validate()
        if not isinstance(self.walk_anywhere, WalkAnywhereConfig):
            raise ConfigError(f"walk_anywhere: must be a mapping of WalkAnywhereConfig fields, "
                              f"got {self.walk_anywhere!r}")
        self.walk_anywhere.validate()
        if self.touchdown_clearance_m > 0.0 and self.walk_anywhere.enabled:
            raise ConfigError("touchdown_clearance_m: landing by descent is for the straight walk; set it to 0 "
                              "for walk-anywhere")
        ticks = self.full_body.sensor_latency_s / self.control_period_s
        if abs(ticks - round(ticks)) > 1e-6:
            raise ConfigError(f"full_body.sensor_latency_s: must be a whole number of control periods "
                              f"({self.control_period_s} s), got {self.full_body.sensor_latency_s}")
        return self

    def step_limits(self):
        """Walk-anywhere's :class:`~simreg_drake.core.command.StepLimits` for this walk's stride and stance
        (``StepLimits.for_walk``) with ``walk_anywhere``'s yaw limit and clearance, validated."""
        from .core.command import StepLimits
        w = self.walk_anywhere
        extra = {k: getattr(w, k) for k in ("max_sideways_m", "max_stride_change_m") if getattr(w, k) > 0.0}
        return StepLimits.for_walk(self.stride_m, self.foot_y_m, max_yaw_rad=math.radians(w.max_yaw_deg),
                                   clearance_m=w.clearance_m, **extra,
                                   inner_boundary_offset_m=self.inner_boundary_offset_m).validate(self.sole)

    def with_overrides(self, **kwargs) -> "WalkConfig":
        """A validated copy with the given fields replaced."""
        unknown = set(kwargs) - {f.name for f in dataclasses.fields(self)}
        if unknown:
            raise ConfigError(f"unknown configuration field(s): {sorted(unknown)}")
        return dataclasses.replace(self, **kwargs).validate()


REALISTIC_EFFECTS: dict[str, dict] = {
    "ground_friction": {"friction": 0.5},
    "joint_friction": {"joint_damping_nms_per_rad": 0.05, "joint_coulomb_friction_fraction": 0.03},
    "rotor_inertia": {"rotor_inertia": True},
    "latency": {"sensors": True, "sensor_latency_s": 0.002},
    "encoder_noise": {"sensors": True, "encoder_noise_rad": 0.001},
    "attitude_noise": {"sensors": True, "attitude_noise_deg": 0.5},
    "foot_force_noise": {"sensors": True, "foot_force_noise_fraction": 0.02},
    "mass_error": {"mass_scale": 1.1},
    "com_shift": {"link_com_shift_m": 0.005},
    "slope": {"ground_slope_deg": 3.0},
    "bumps": {"ground_bump_height_m": 0.003},
}
"""Each effect of the realistic plant and its documented "realistic" value (``full_body`` fields).

The levels: ground friction 0.5; joint friction (viscous 0.05 N m s/rad, Coulomb 3 % of each
motor's stall torque: mighty's gearheads' order of magnitude, the model data gives no figure); the motors' reflected rotor inertia (on by default); sensing with 2 ms latency, 1 mrad
encoder noise, 0.5 deg attitude noise, 2 % foot force noise; the plant's mass +10 % (the draws:
+-10 %) and each link's COM moved up to 5 mm; a 3 deg slope (uphill; -3 downhill); bumps of
+-3 mm."""


def realistic(config: "WalkConfig", effects=None) -> "WalkConfig":
    """``config`` with the realistic plant's effects on (``--realistic``): all of
    :data:`REALISTIC_EFFECTS`, or only those named in ``effects``.  Validated."""
    names = list(REALISTIC_EFFECTS) if effects is None else list(effects)
    fields = {}
    for name in names:
        if name not in REALISTIC_EFFECTS:
            raise ConfigError(f"realistic effect: must be one of {sorted(REALISTIC_EFFECTS)}, got {name!r}"
                              f"{did_you_mean(name, REALISTIC_EFFECTS)}")
        fields.update(REALISTIC_EFFECTS[name])
    return dataclasses.replace(config, full_body=dataclasses.replace(config.full_body, **fields)).validate()


def nominal_plant(config: "WalkConfig") -> "WalkConfig":
    """``config`` with every field of :data:`REALISTIC_EFFECTS` (and the seeds) at its default: the
    undisturbed walk on flat ground whose footsteps and timing the baseline's schedule takes."""
    defaults = FullBodyConfig()
    # The effects' fields, and the seeds and shapes that go with them.
    names = {k for fields in REALISTIC_EFFECTS.values() for k in fields}
    names |= {"joint_coulomb_speed_radps", "sensor_seed", "model_error_seed", "ground_seed", "ground_bump_size_m"}
    return dataclasses.replace(config, full_body=dataclasses.replace(
        config.full_body, **{k: getattr(defaults, k) for k in names})).validate()


def _finite(v) -> bool:
    """A finite number: not a bool (``float(True)`` is 1, so ``com_height_m=True`` would pass), not NaN or inf."""
    if isinstance(v, bool):
        return False
    try:
        return math.isfinite(float(v))
    except (TypeError, ValueError):
        return False


def _positive(cfg, name, value=None):
    v = getattr(cfg, name) if value is None else value
    if not _finite(v) or v <= 0:
        raise ConfigError(f"{name}: must be > 0, got {v}")


def load_config(path: str | Path, defaults: WalkConfig | None = None) -> WalkConfig:
    """Reads a YAML file written by :func:`dump_config` (any subset of fields).

    Fields the file leaves out keep their value in ``defaults`` (default:
    :class:`WalkConfig`'s; pass a model's preset, e.g.
    ``MODELS["mighty"].preset()``, to start from that model's).  Raises
    ConfigError if the file is missing, unreadable, malformed, has an
    unknown key (with the nearest accepted one) or a value out of range.
    """
    path = Path(path)
    if not path.exists():
        raise ConfigError(f"config file not found: {path}")
    if path.is_dir():
        raise ConfigError(f"config file {path} cannot be read: it is a directory, not a YAML file")
    if not path.is_file():
        raise ConfigError(f"config file {path} cannot be read: not a regular file")
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as e:
        raise ConfigError(f"config file {path} cannot be read: {e.strerror or e}") from None
    except UnicodeDecodeError as e:
        raise ConfigError(f"config file {path} cannot be read: not UTF-8 text (byte {e.start})") from None
    return load_config_text(text, source=str(path), defaults=defaults)


def did_you_mean(word: str, choices) -> str:
    """`` (did you mean 'x'?)`` for the choice nearest to a mistyped ``word``, or an empty string."""
    import difflib
    close = difflib.get_close_matches(str(word), [str(c) for c in choices], n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _check_keys(data: dict, schema, source: str, prefix: str = "") -> None:
    fields = [f.name for f in dataclasses.fields(schema)]
    for key in map(str, data):
        if key not in fields:
            raise ConfigError(f"config {source}: unknown field {prefix + key!r}{did_you_mean(key, fields)}; "
                              f"accepted: {sorted(fields)}")


class _UniqueKeyLoader(yaml.SafeLoader):
    """yaml.SafeLoader refusing a key given twice (safe_load silently keeps the last one)."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            try:
                if key in seen:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"field {key!r} is given twice", key_node.start_mark)
                seen.add(key)
            except TypeError:  # unhashable: SafeLoader reports it below
                pass
        return super().construct_mapping(node, deep=deep)


def load_config_text(text: str, source: str = "<string>", defaults: WalkConfig | None = None) -> WalkConfig:
    """Parses YAML text into a validated WalkConfig (see :func:`load_config`)."""
    base = WalkConfig() if defaults is None else copy.deepcopy(defaults)
    if not text.strip():
        return base.validate()
    try:
        data = yaml.load(text, Loader=_UniqueKeyLoader)
    except yaml.YAMLError as e:
        where = ""
        mark = getattr(e, "problem_mark", None)
        if mark is not None:
            where = f" (line {mark.line + 1}, column {mark.column + 1})"
        raise ConfigError(f"config {source}: malformed YAML{where}: {getattr(e, 'problem', e)}") from None
    if data is None:
        return base.validate()
    if not isinstance(data, dict):
        raise ConfigError(f"config {source}: must be a mapping of field: value, got {type(data).__name__}")
    _check_keys(data, WalkConfig, source)
    if isinstance(data.get("full_body"), dict):
        _check_keys(data["full_body"], FullBodyConfig, source, prefix="full_body.")
    if isinstance(data.get("walk_anywhere"), dict):
        _check_keys(data["walk_anywhere"], WalkAnywhereConfig, source, prefix="walk_anywhere.")
    fields = {f.name: f for f in dataclasses.fields(WalkConfig)}
    expected = {int: "an integer", float: "a number", str: "a string", bool: "true or false",
                FullBodyConfig: f"a mapping of {sorted(FullBodyConfig.__dataclass_fields__)}",
                WalkAnywhereConfig: f"a mapping of {sorted(WalkAnywhereConfig.__dataclass_fields__)}"}
    for key, value in data.items():
        # Load field by field so a wrong type names its field (a sub-config's field by its dotted name).
        schema = fields[key].type
        if schema in (FullBodyConfig, WalkAnywhereConfig) and isinstance(value, dict):
            sub = {f.name: f for f in dataclasses.fields(schema)}
            for k, v in value.items():
                try:
                    yaml_load_typed(schema=schema, data=yaml.safe_dump({k: v}))
                except Exception:
                    raise ConfigError(f"{key}.{k}: must be {expected.get(sub[k].type, 'a list of numbers')}, "
                                      f"got {v!r}") from None
            continue
        try:
            yaml_load_typed(schema=WalkConfig, data=yaml.safe_dump({key: value}))
        except Exception:
            raise ConfigError(f"{key}: must be {expected.get(schema, 'a list of numbers')}, got {value!r}") from None
    cfg = yaml_load_typed(schema=WalkConfig, data=text, defaults=base)
    return cfg.validate()


def dump_config(cfg: WalkConfig) -> str:
    """The YAML text of cfg, readable back by :func:`load_config_text`."""
    return yaml_dump_typed(cfg)
