"""mighty's sensors: joint encoders, the torso's attitude (IMU) and a force sensor in each foot.

With ``full_body.sensors`` the controller no longer reads the plant's exact
state: it reads these measurements, with white noise (seeded) and a
latency, through the state estimator
(:mod:`~simreg_drake.extensions.state_estimation`).

* :class:`FootWrenchSensor`: each foot's contact wrench as a foot force
  sensor gives it, [F_z, M_x, M_y] in the sole frame about the sole frame's
  origin (N, N m): the normal force and the two moments from which the
  foot's centre of pressure on its sole follows.
* :class:`RobotSensors`: the measurements, in two vectors: the kinematic
  one (:data:`KINEMATIC_SIZE`), [20 joint angles (rad, in
  :data:`~simreg_drake.plants.mighty.JOINT_NAMES` order), torso attitude
  quaternion (w, x, y, z, world)], and the feet's wrenches (6), each with
  its noise: the joint angles ``encoder_noise_rad``,
  the attitude a rotation by ``attitude_noise_rad`` about each torso axis,
  the normal forces ``force_noise_n`` and the moments ``moment_noise_nm``
  (standard deviations; the noise is a standard normal vector input, from
  :class:`SensorNoise`).
* :class:`SensorNoise`: seeded white Gaussian noise, one sample a tick.
* :func:`add_sensors`: those three and, for a latency,
  Drake's ``DiscreteTimeDelay`` on each vector: the controller's update at
  tick k reads the measurement of the state at tick k - latency / period
  (the delay line samples once a tick, which is one tick of the latency,
  and holds latency / period - 1 more).

The two vectors are separate so that what the kinematics give (the COM,
the soles) does not depend on the contact forces, which the plant computes
in the same step as it takes the servo targets: with no latency that
would be an algebraic loop through the IK.
"""

import math

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RotationMatrix
from pydrake.systems.framework import BasicVector, LeafSystem
from pydrake.systems.primitives import DiscreteTimeDelay

from ..errors import ConfigError
from . import mighty
from .contact_zmp import contact_forces, foot_of_bodies

NUM_JOINTS = len(mighty.JOINT_NAMES)
KINEMATIC_SIZE = NUM_JOINTS + 4
"""The kinematic measurement: [joint angles (20), torso quaternion (4)]."""
WRENCH_SIZE = 6
"""The feet's wrenches: [left F_z, M_x, M_y, right F_z, M_x, M_y]."""
NOISE_SIZE = NUM_JOINTS + 3 + 6
"""The standard normal noise input: one per joint, three for the attitude, six for the wrenches."""
JOINTS = slice(0, NUM_JOINTS)
QUATERNION = slice(NUM_JOINTS, NUM_JOINTS + 4)


class FootWrenchSensor(LeafSystem):
    """Each foot's contact wrench in its sole frame, as a force sensor in the foot measures it.

    Inputs ``contact_results`` (the plant's, point contact) and
    ``plant_state`` (the instance's [q, v]); output ``foot_wrenches`` [left
    F_z, M_x, M_y, right F_z, M_x, M_y] (N, N m): the contact forces on
    each foot (:func:`~simreg_drake.plants.contact_zmp.foot_contacts`) summed
    in its sole frame (``sole_frames``: left, right), moments about the sole
    frame's origin, which lies on the sole's bottom face (so the foot's
    centre of pressure on its sole is (-M_y, M_x) / F_z in the sole frame).
    Exact.

    .. pydrake_system::

        name: FootWrenchSensor
        input_ports:
        - contact_results
        - plant_state
        output_ports:
        - foot_wrenches
    """

    def __init__(self, plant, model_instance, left_foot_bodies, right_foot_bodies, sole_frames):
        super().__init__()
        self._plant = plant
        self._instance = model_instance
        self._sole_frames = list(sole_frames)
        self._foot_of = foot_of_bodies(left_foot_bodies, right_foot_bodies)
        self._scratch = plant.CreateDefaultContext()
        self.contact_results_input = self.DeclareAbstractInputPort(
            "contact_results", plant.get_contact_results_output_port().Allocate())
        self.plant_state_input = self.DeclareVectorInputPort(
            "plant_state", plant.num_positions(model_instance) + plant.num_velocities(model_instance))
        self.foot_wrenches_output = self.DeclareVectorOutputPort(
            "foot_wrenches", 6, self._calc_wrenches,
            prerequisites_of_calc={self.contact_results_input.ticket(), self.plant_state_input.ticket()})

    def _calc_wrenches(self, context, output):
        points, forces, feet = contact_forces(self.contact_results_input.Eval(context), self._foot_of)
        out = np.zeros(6)
        if len(points):
            x = self.plant_state_input.Eval(context)
            nq = self._plant.num_positions(self._instance)
            self._plant.SetPositions(self._scratch, self._instance, x[:nq])
            for k, frame in enumerate(self._sole_frames):
                sel = feet == k
                if not np.any(sel):
                    continue
                X_WS = frame.CalcPoseInWorld(self._scratch)
                R_SW = X_WS.rotation().matrix().T
                r = points[sel] - X_WS.translation()
                f_W = forces[sel].sum(axis=0)
                m_W = np.cross(r, forces[sel]).sum(axis=0)
                f_S, m_S = R_SW @ f_W, R_SW @ m_W
                out[3 * k:3 * k + 3] = (f_S[2], m_S[0], m_S[1])
        output.SetFromVector(out)


def noise_sample(seed: int, tick: int, size: int) -> np.ndarray:
    """The standard normal sample (size,) of control tick ``tick`` for ``seed``: a pure function of both
    (numpy's counter-based Philox generator keyed on the seed, its counter the tick)."""
    return np.random.Generator(np.random.Philox(key=int(seed), counter=[int(tick), 0, 0, 0])).standard_normal(size)


class SensorNoise(LeafSystem):
    """Seeded white Gaussian noise: ``noise`` (``size`` standard normal samples), a new sample every ``period_s``.

    Discrete state [tick, sample]: the sample of tick k is
    :func:`noise_sample` (``seed``, k), so a run is reproducible from its
    seed and two Contexts do not share a generator.  A discrete (not an
    unrestricted) update, so the sample changes in the same update as the
    controller's blocks (which then solve once a tick).

    .. pydrake_system::

        name: SensorNoise
        output_ports:
        - noise
    """

    def __init__(self, size: int, period_s: float, seed: int):
        super().__init__()
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ConfigError(f"SensorNoise seed: must be an integer >= 0, got {seed!r}")
        self._size, self._seed = int(size), int(seed)
        self._state_index = self.DeclareDiscreteState(BasicVector([0.0, *noise_sample(self._seed, 0, self._size)]))
        self.noise_output = self.DeclareVectorOutputPort(
            "noise", self._size, lambda c, o: o.SetFromVector(c.get_discrete_state(self._state_index).get_value()[1:]),
            prerequisites_of_calc={self.xd_ticket()})
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    def _update(self, context, discrete_state):
        k = int(context.get_discrete_state(self._state_index).GetAtIndex(0)) + 1
        discrete_state.get_mutable_vector(self._state_index).SetFromVector(
            [float(k), *noise_sample(self._seed, k, self._size)])


class RobotSensors(LeafSystem):
    """The robot's measurements (module docstring) with white noise, from the plant's state and the feet's wrenches.

    Inputs ``plant_state`` (mighty's instance [q, v]), ``foot_wrenches``
    (:class:`FootWrenchSensor`) and ``noise`` (:data:`NOISE_SIZE` standard
    normal samples); outputs ``kinematic_measurement``
    (:data:`KINEMATIC_SIZE`, from the state and the noise) and
    ``wrench_measurement`` (6, from the wrenches and the noise), pure
    functions of them (direct feedthrough).  The attitude noise is the
    rotation by the vector ``attitude_noise_rad`` * noise (rad, torso axes)
    applied after the true attitude, the quaternion kept normalised with w >= 0.

    .. pydrake_system::

        name: RobotSensors
        input_ports:
        - plant_state
        - foot_wrenches
        - noise
        output_ports:
        - kinematic_measurement
        - wrench_measurement
    """

    def __init__(self, plant, model_instance, *, encoder_noise_rad: float, attitude_noise_rad: float,
                 force_noise_n: float, moment_noise_nm: float):
        super().__init__()
        for name, v in (("encoder_noise_rad", encoder_noise_rad), ("attitude_noise_rad", attitude_noise_rad),
                        ("force_noise_n", force_noise_n), ("moment_noise_nm", moment_noise_nm)):
            if not (math.isfinite(v) and v >= 0):
                raise ConfigError(f"RobotSensors {name}: must be >= 0, got {v}")
        torso = plant.GetBodyByName(mighty.TORSO_BODY, model_instance)
        # Index of each measured quantity in the instance's state [q, v].
        first = min(plant.get_joint(j).position_start() for j in plant.GetJointIndices(model_instance)
                    if plant.get_joint(j).num_positions() > 0)
        self._quat = torso.floating_positions_start() - first
        self._joints = np.array([plant.GetJointByName(n, model_instance).position_start() - first
                                 for n in mighty.JOINT_NAMES])
        self._sigma_q = float(encoder_noise_rad)
        self._sigma_att = float(attitude_noise_rad)
        self._sigma_w = np.array([force_noise_n, moment_noise_nm, moment_noise_nm] * 2, dtype=float)
        self.plant_state_input = self.DeclareVectorInputPort(
            "plant_state", plant.num_positions(model_instance) + plant.num_velocities(model_instance))
        self.foot_wrenches_input = self.DeclareVectorInputPort("foot_wrenches", 6)
        self.noise_input = self.DeclareVectorInputPort("noise", NOISE_SIZE)
        self.kinematic_measurement_output = self.DeclareVectorOutputPort(
            "kinematic_measurement", KINEMATIC_SIZE, self._calc_kinematic,
            prerequisites_of_calc={self.plant_state_input.ticket(), self.noise_input.ticket()})
        self.wrench_measurement_output = self.DeclareVectorOutputPort(
            "wrench_measurement", WRENCH_SIZE, self._calc_wrench,
            prerequisites_of_calc={self.foot_wrenches_input.ticket(), self.noise_input.ticket()})

    def kinematic_measurement(self, plant_state, noise) -> np.ndarray:
        """The kinematic measurement of an instance state [q, v] with the standard normal ``noise``."""
        x, n = np.asarray(plant_state, dtype=float), np.asarray(noise, dtype=float)
        out = np.empty(KINEMATIC_SIZE)
        out[JOINTS] = x[self._joints] + self._sigma_q * n[0:NUM_JOINTS]
        w, qx, qy, qz = x[self._quat:self._quat + 4]
        quat = np.array([w, qx, qy, qz]) / math.sqrt(w * w + qx * qx + qy * qy + qz * qz)
        if self._sigma_att > 0.0:
            R = RotationMatrix(Quaternion(quat))
            dR = RotationMatrix(_exp_so3(self._sigma_att * n[NUM_JOINTS:NUM_JOINTS + 3]))
            quat = (R @ dR).ToQuaternion().wxyz()
        if quat[0] < 0.0:
            quat = -quat
        out[QUATERNION] = quat
        return out

    def _calc_kinematic(self, context, output):
        output.SetFromVector(self.kinematic_measurement(self.plant_state_input.Eval(context),
                                                        self.noise_input.Eval(context)))

    def _calc_wrench(self, context, output):
        n = self.noise_input.Eval(context)
        output.SetFromVector(self.foot_wrenches_input.Eval(context) + self._sigma_w * n[NUM_JOINTS + 3:])


def _exp_so3(w) -> np.ndarray:
    """The rotation matrix of the rotation vector w (rad), Rodrigues' formula."""
    w = np.asarray(w, dtype=float)
    a = float(np.linalg.norm(w))
    if a < 1e-12:
        return np.eye(3)
    k = w / a
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(a) * K + (1.0 - math.cos(a)) * K @ K


def add_sensors(builder, plant, model_instance, feet_bodies, sole_frames, *, period_s: float,
                latency_s: float, encoder_noise_rad: float, attitude_noise_rad: float, force_noise_n: float,
                moment_noise_nm: float, seed: int = 0):
    """Adds mighty's sensors to ``builder`` and wires them to ``plant``; returns (systems by name, the
    kinematic measurement output port, the wrench measurement output port).

    Systems: ``foot_wrench_sensor`` (:class:`FootWrenchSensor`),
    ``sensor_noise`` (:class:`SensorNoise` of ``seed``, sampled every ``period_s``),
    ``robot_sensors`` (:class:`RobotSensors`) and, for ``latency_s`` > 0,
    ``kinematic_latency`` and ``wrench_latency`` (``DiscreteTimeDelay`` s of
    latency_s / period_s - 1 updates: with their sampling, a latency of
    latency_s).
    ``feet_bodies``: {"left": bodies, "right": bodies}; ``sole_frames``:
    (left, right).
    """
    ticks = int(round(latency_s / period_s))
    if ticks < 0 or abs(ticks * period_s - latency_s) > 1e-9:
        raise ConfigError(f"sensor latency: must be a whole number of periods ({period_s} s), got {latency_s}")
    s = {}
    wrench = s["foot_wrench_sensor"] = builder.AddNamedSystem("foot_wrench_sensor", FootWrenchSensor(
        plant, model_instance, feet_bodies["left"], feet_bodies["right"], sole_frames))
    builder.Connect(plant.get_contact_results_output_port(), wrench.contact_results_input)
    builder.Connect(plant.get_state_output_port(model_instance), wrench.plant_state_input)
    noise = s["sensor_noise"] = builder.AddNamedSystem("sensor_noise", SensorNoise(NOISE_SIZE, period_s, seed))
    sensors = s["robot_sensors"] = builder.AddNamedSystem("robot_sensors", RobotSensors(
        plant, model_instance, encoder_noise_rad=encoder_noise_rad, attitude_noise_rad=attitude_noise_rad,
        force_noise_n=force_noise_n, moment_noise_nm=moment_noise_nm))
    builder.Connect(plant.get_state_output_port(model_instance), sensors.plant_state_input)
    builder.Connect(wrench.foot_wrenches_output, sensors.foot_wrenches_input)
    builder.Connect(noise.get_output_port(), sensors.noise_input)
    ports = [sensors.kinematic_measurement_output, sensors.wrench_measurement_output]
    if ticks > 0:
        for k, (name, size) in enumerate((("kinematic_latency", KINEMATIC_SIZE), ("wrench_latency", WRENCH_SIZE))):
            delay = s[name] = builder.AddNamedSystem(name, DiscreteTimeDelay(period_s, ticks - 1, size))
            builder.Connect(ports[k], delay.get_input_port())
            ports[k] = delay.get_output_port()
    return s, ports[0], ports[1]
