"""simreg_drake.plants.sensors: the foot wrenches, the noise levels and the latency of mighty's sensors."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, VectorLogSink

from simreg_drake.config import FullBodyConfig
from simreg_drake.plants import mighty
from simreg_drake.plants.contact_zmp import ContactZmpSensor
from simreg_drake.plants.full_body import add_mighty_dynamic_plant
from simreg_drake.plants.sensors import JOINTS, KINEMATIC_SIZE, QUATERNION, RobotSensors, add_sensors

PERIOD = 0.001


def _sensed_plant(latency_s=0.0, encoder=0.0, attitude=0.0, force=0.0, moment=0.0, seed=0):
    """mighty's plant standing in its IK pose with its servos holding it, the sensors and loggers of truth and measurement."""
    builder = DiagramBuilder()
    plant, _, instance = add_mighty_dynamic_plant(builder, FullBodyConfig())
    feet = {side: [plant.GetFrameByName(mighty.SOLE_FRAMES[side]).body(),
                   plant.GetBodyByName(mighty.FOOT_BODIES[side])] for side in ("left", "right")}
    soles = [plant.GetFrameByName(mighty.SOLE_FRAMES[s]) for s in ("left", "right")]
    systems, kin, wrench = add_sensors(builder, plant, instance, feet, soles, period_s=PERIOD, latency_s=latency_s,
                                       encoder_noise_rad=encoder, attitude_noise_rad=attitude, force_noise_n=force,
                                       moment_noise_nm=moment, seed=seed)
    ik_plant = mighty.make_mighty_plant()
    q0 = mighty.standing_pose(ik_plant, ik_plant.CreateDefaultContext(), 0.26, mighty.ANKLE_Y_M)
    joints_q = [plant.GetJointByName(n).position_start() for n in mighty.JOINT_NAMES]
    actuated = [plant.get_joint_actuator(i).joint().position_start() for i in plant.GetJointActuatorIndices()]
    # Servo targets a little off the pose, so the robot moves (a latency is seen on a changing signal).
    target = np.concatenate([q0[actuated] + 0.05, np.zeros(len(actuated))])
    src = builder.AddSystem(ConstantVectorSource(target))
    builder.Connect(src.get_output_port(), plant.get_desired_state_input_port(instance))
    logs = {}
    for name, port in (("truth", plant.get_state_output_port(instance)), ("kinematic", kin), ("wrench", wrench),
                       ("true_wrench", systems["foot_wrench_sensor"].foot_wrenches_output)):
        logs[name] = builder.AddSystem(VectorLogSink(port.size(), PERIOD))
        builder.Connect(port, logs[name].get_input_port())
    diagram = builder.Build()
    return diagram, plant, systems, logs, q0, joints_q


def _run(diagram, plant, systems, logs, q0, duration):
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    plant.SetPositions(plant.GetMyMutableContextFromRoot(ctx), q0)
    sim.AdvanceTo(duration)
    return {name: log.FindLog(ctx).data().T for name, log in logs.items()}


def test_measured_latency_equals_the_configured_one():
    """With 2 ms of latency and no noise, each measured joint angle is the true one of exactly 2 ticks before."""
    diagram, plant, systems, logs, q0, joints_q = _sensed_plant(latency_s=0.002)
    data = _run(diagram, plant, systems, logs, q0, 0.05)
    truth = data["truth"][:, joints_q]
    measured = data["kinematic"][:, JOINTS]
    assert np.max(np.abs(np.diff(truth, axis=0))) > 1e-4  # the joints move
    lags = [np.max(np.abs(measured[10:] - truth[10 - k:len(truth) - k])) for k in range(5)]
    assert int(np.argmin(lags)) == 2
    assert lags[2] < 1e-12
    assert lags[0] > 1e-5
    # The wrench measurement is as late.
    w_lag = [np.max(np.abs(data["wrench"][10:] - data["true_wrench"][10 - k:len(truth) - k])) for k in range(5)]
    assert int(np.argmin(w_lag)) == 2


def test_no_latency_reads_the_same_tick():
    """Without latency the measurement is the true state of the same tick."""
    diagram, plant, systems, logs, q0, joints_q = _sensed_plant()
    data = _run(diagram, plant, systems, logs, q0, 0.02)
    assert np.max(np.abs(data["kinematic"][:, JOINTS] - data["truth"][:, joints_q])) < 1e-12
    assert "kinematic_latency" not in systems


def test_noise_levels_and_seeds():
    """Encoder, attitude and force noise have the configured standard deviations; the seed makes them reproducible."""
    diagram, plant, systems, logs, q0, joints_q = _sensed_plant(encoder=1e-3, attitude=math.radians(0.5),
                                                                force=1.1, moment=0.05, seed=3)
    data = _run(diagram, plant, systems, logs, q0, 0.4)
    e = data["kinematic"][:, JOINTS] - data["truth"][:, joints_q]
    assert np.std(e) == pytest.approx(1e-3, rel=0.05)
    assert abs(np.mean(e)) < 1e-4
    # Attitude: the angle of the measured torso rotation relative to the true one, per axis ~ 0.5 deg.
    from pydrake.common.eigen_geometry import Quaternion
    from pydrake.math import RotationMatrix
    angles = []
    for m, x in zip(data["kinematic"][::4], data["truth"][::4]):
        R_m = RotationMatrix(Quaternion(m[QUATERNION] / np.linalg.norm(m[QUATERNION])))
        R_t = RotationMatrix(Quaternion(x[0:4] / np.linalg.norm(x[0:4])))
        angles.append(R_t.inverse().multiply(R_m).ToAngleAxis().angle())
    # The angle of a 3-D Gaussian rotation vector: RMS sqrt(3) sigma.
    assert math.sqrt(np.mean(np.square(angles))) == pytest.approx(math.sqrt(3) * math.radians(0.5), rel=0.1)
    f = data["wrench"] - data["true_wrench"]
    assert np.std(f[:, [0, 3]]) == pytest.approx(1.1, rel=0.1)
    assert np.std(f[:, [1, 2, 4, 5]]) == pytest.approx(0.05, rel=0.1)
    again = _run(diagram, plant, systems, logs, q0, 0.05)
    other = _run(*_sensed_plant(encoder=1e-3, attitude=math.radians(0.5), force=1.1, moment=0.05, seed=4)[0:5], 0.05)
    n = len(again["kinematic"])
    assert np.array_equal(again["kinematic"], data["kinematic"][:n])
    assert not np.allclose(other["kinematic"], data["kinematic"][:n])


def test_foot_wrenches_carry_the_weight_and_give_the_contact_zmp():
    """Standing, the feet's normal forces sum to m g and their centres of pressure give the contact ZMP."""
    builder = DiagramBuilder()
    plant, _, instance = add_mighty_dynamic_plant(builder, FullBodyConfig())
    feet = {side: [plant.GetFrameByName(mighty.SOLE_FRAMES[side]).body(),
                   plant.GetBodyByName(mighty.FOOT_BODIES[side])] for side in ("left", "right")}
    soles = [plant.GetFrameByName(mighty.SOLE_FRAMES[s]) for s in ("left", "right")]
    systems, _, _ = add_sensors(builder, plant, instance, feet, soles, period_s=PERIOD, latency_s=0.0,
                                encoder_noise_rad=0.0, attitude_noise_rad=0.0, force_noise_n=0.0,
                                moment_noise_nm=0.0)
    zmp = builder.AddSystem(ContactZmpSensor(plant, feet["left"], feet["right"]))
    builder.Connect(plant.get_contact_results_output_port(), zmp.contact_results_input)
    ik_plant = mighty.make_mighty_plant()
    q0 = mighty.standing_pose(ik_plant, ik_plant.CreateDefaultContext(), 0.26, mighty.ANKLE_Y_M)
    actuated = [plant.get_joint_actuator(i).joint().position_start() for i in plant.GetJointActuatorIndices()]
    src = builder.AddSystem(ConstantVectorSource(np.concatenate([q0[actuated], np.zeros(len(actuated))])))
    builder.Connect(src.get_output_port(), plant.get_desired_state_input_port(instance))
    diagram = builder.Build()
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    plant.SetPositions(plant.GetMyMutableContextFromRoot(ctx), q0)
    sim.AdvanceTo(0.3)
    sensor = systems["foot_wrench_sensor"]
    w = sensor.foot_wrenches_output.Eval(sensor.GetMyContextFromRoot(ctx))
    plant_ctx = plant.GetMyContextFromRoot(ctx)
    mg = plant.CalcTotalMass(plant_ctx) * 9.81
    assert w[0] + w[3] == pytest.approx(mg, rel=0.01)
    total, p = 0.0, np.zeros(2)
    for k, frame in enumerate(soles):
        fz, mx, my = w[3 * k:3 * k + 3]
        cop = frame.CalcPoseInWorld(plant_ctx).multiply(np.array([-my / fz, mx / fz, 0.0]))
        total += fz
        p += fz * cop[0:2]
    expected = zmp.measured_zmp_output.Eval(zmp.GetMyContextFromRoot(ctx))
    assert np.allclose(p / total, expected, atol=2e-4)


def test_robot_sensors_refuse_negative_noise():
    """A negative standard deviation is refused, naming it."""
    plant = mighty.make_mighty_plant()
    with pytest.raises(Exception, match="encoder_noise_rad"):
        RobotSensors(plant, plant.GetModelInstanceByName("mighty"), encoder_noise_rad=-1.0, attitude_noise_rad=0.0,
                     force_noise_n=0.0, moment_noise_nm=0.0)
    assert KINEMATIC_SIZE == 24
