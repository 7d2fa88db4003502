"""mighty in Drake's full dynamics: the sensors, the beyond-the-paper pieces, standing, and walking (issue 4)."""

import dataclasses
import math
import warnings

import numpy as np
import pytest
from pydrake.geometry import Box, HalfSpace, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from simreg_drake import mighty
from simreg_drake.com_estimator import ComEstimator
from simreg_drake.config import WalkConfig, mighty_dynamic_walk_config, mighty_walk_config
from simreg_drake.contact_zmp import ContactZmpSensor, center_of_pressure
from simreg_drake.diagram import build_walking_diagram
from simreg_drake.errors import ConfigError
from simreg_drake.foot_planner import within_landing_circle
from simreg_drake.foot_trajectory import BoundedFootTrajectory, bounded_step
from simreg_drake.kernels import BOX_DESCENT, BOX_RISE, box_swing_height
from simreg_drake.low_pass_filter import FootTargetFilter

G = 9.81  # MultibodyPlant's default gravity


# ----------------------------------------------------------------------------
# Measured ZMP and COM


def test_center_of_pressure_of_vertical_forces():
    """Vertical forces only: the ZMP is their force-weighted mean, the total their sum; no load is NaN."""
    points = np.array([[0.1, 0.0, 0.0], [-0.1, 0.0, 0.0], [0.0, 0.05, 0.0]])
    forces = np.array([[0.0, 0.0, 10.0], [0.0, 0.0, 10.0], [0.0, 0.0, 20.0]])
    zmp, total = center_of_pressure(points, forces)
    assert total == pytest.approx(40.0)
    assert np.allclose(zmp, [0.0, 0.025])
    zmp, total = center_of_pressure(points, -forces)  # pulling, not pushing: no support
    assert np.all(np.isnan(zmp))


def test_center_of_pressure_moment_of_tangential_forces():
    """Tangential forces at contact points above the plane shift the ZMP by -h f_t / f_z (both axes)."""
    zmp, _ = center_of_pressure(np.array([[0.0, 0.0, 0.02]]), np.array([[1.0, -2.0, 10.0]]))
    assert np.allclose(zmp, [-0.002, 0.004])
    zmp, _ = center_of_pressure(np.array([[0.0, 0.0, 0.02]]), np.array([[1.0, -2.0, 10.0]]), ground_z=0.02)
    assert np.allclose(zmp, [0.0, 0.0])


def _two_feet_on_ground(masses=(1.0, 3.0), y=(0.1, -0.1)):
    """Two boxes ('left', 'right' feet) resting on four corner spheres each; sensor and estimator wired."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=1e-3, discrete_contact_approximation="sap"),
                                 builder)
    friction = CoulombFriction(1.0, 1.0)
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(), HalfSpace(), "ground", friction)
    bodies = []
    for name, m in zip(("left", "right"), masses):
        body = plant.AddRigidBody(name, SpatialInertia(m, np.zeros(3), UnitInertia.SolidBox(0.08, 0.06, 0.02)))
        for dx in (-0.04, 0.04):
            for dy in (-0.03, 0.03):
                plant.RegisterCollisionGeometry(body, RigidTransform([dx, dy, -0.01]), Sphere(0.002),
                                                f"{name}{dx}{dy}", friction)
        plant.RegisterVisualGeometry(body, RigidTransform(), Box(0.08, 0.06, 0.02), name, [1, 1, 1, 1])
        bodies.append(body)
    plant.Finalize()
    sensor = builder.AddSystem(ContactZmpSensor(plant, [bodies[0]], [bodies[1]], contact_threshold_n=1.0))
    builder.Connect(plant.get_contact_results_output_port(), sensor.contact_results_input)
    estimator = builder.AddSystem(ComEstimator(plant, [plant.GetModelInstanceByName("DefaultModelInstance")]))
    builder.Connect(plant.get_state_output_port(), estimator.plant_state_input)
    sim = Simulator(builder.Build())
    pc = plant.GetMyMutableContextFromRoot(sim.get_mutable_context())
    for body, yk in zip(bodies, y):
        plant.SetFreeBodyPose(pc, body, RigidTransform([0.0, yk, 0.012]))
    return plant, bodies, sensor, estimator, sim


def test_contact_zmp_sensor_two_feet_at_rest():
    """Two feet at rest: each foot's normal force is its weight, both in contact, the ZMP under the COM."""
    plant, bodies, sensor, estimator, sim = _two_feet_on_ground()
    sim.AdvanceTo(0.5)
    ctx = sim.get_context()
    sc = sensor.GetMyContextFromRoot(ctx)
    forces = sensor.foot_normal_forces_output.Eval(sc)
    assert forces == pytest.approx([1.0 * G, 3.0 * G], rel=1e-3)
    assert list(sensor.foot_contact_output.Eval(sc)) == [1.0, 1.0]
    com = plant.CalcCenterOfMassPositionInWorld(plant.GetMyContextFromRoot(ctx))
    assert np.allclose(sensor.measured_zmp_output.Eval(sc), com[0:2], atol=1e-4)
    assert sensor.measured_zmp_output.Eval(sc)[1] == pytest.approx(-0.05, abs=1e-4)


def test_contact_zmp_sensor_without_load():
    """A foot in the air: no force, no contact, and with no foot loaded the measured ZMP is NaN."""
    plant, bodies, sensor, estimator, sim = _two_feet_on_ground()
    pc = plant.GetMyMutableContextFromRoot(sim.get_mutable_context())
    plant.SetFreeBodyPose(pc, bodies[1], RigidTransform([0.0, -0.1, 0.5]))
    sc = sensor.GetMyContextFromRoot(sim.get_context())
    sim.AdvanceTo(0.2)
    assert sensor.foot_normal_forces_output.Eval(sc)[1] == 0.0
    assert list(sensor.foot_contact_output.Eval(sc)) == [1.0, 0.0]
    plant.SetFreeBodyPose(pc, bodies[0], RigidTransform([0.0, 0.1, 0.5]))
    plant.SetFreeBodyPose(pc, bodies[1], RigidTransform([0.0, -0.1, 0.5]))
    sim.AdvanceTo(0.21)  # the discrete plant's contact results are sampled at its steps
    assert list(sensor.foot_normal_forces_output.Eval(sc)) == [0.0, 0.0]
    assert np.all(np.isnan(sensor.measured_zmp_output.Eval(sc)))


def test_com_estimator_matches_mighty_plant():
    """On mighty's full-body plant, in motion, ComEstimator = CalcCenterOfMass{Position,TranslationalVelocity}."""
    from simreg_drake.full_body import build_mighty_dynamic_diagram
    walking = build_mighty_dynamic_diagram(mighty_walk_config(), with_loggers=False)
    sim = Simulator(walking.diagram)
    walking.initialize(sim.get_mutable_context())
    plant, est = walking.plant, walking.system("com_estimator")
    pc = plant.GetMyMutableContextFromRoot(sim.get_mutable_context())
    rng = np.random.default_rng(4)
    plant.SetVelocities(pc, rng.normal(0.0, 0.3, plant.num_velocities()))
    ec = est.GetMyContextFromRoot(sim.get_context())
    p = plant.CalcCenterOfMassPositionInWorld(pc, [walking.model_instance])
    v = plant.CalcCenterOfMassTranslationalVelocityInWorld(pc, [walking.model_instance])
    assert np.allclose(est.com_position_output.Eval(ec), p)
    assert np.allclose(est.com_state_output.Eval(ec), [p[0], p[1], v[0], v[1]])
    assert p[2] == pytest.approx(mighty_walk_config().com_height_m, abs=1e-4)


# ----------------------------------------------------------------------------
# The beyond-the-paper pieces, each off by default


def test_new_fields_default_to_the_paper():
    """Defaults keep the paper: ellipse, 1/(tau s + 1)^2 filter, no landing clamp, no feed-forward."""
    c = WalkConfig().validate()
    assert (c.swing_profile, c.foot_max_speed_mps, c.foot_max_accel_mps2, c.land_on_circle) == \
        ("ellipse", 0.0, 0.0, False)
    assert not c.full_body.feedforward and not c.full_body.momentum_compensation
    assert (c.full_body.contact_touchdown_theta, c.full_body.force_difference_gain_m_per_ns,
            c.full_body.stance_feedback) == (1.0, 0.0, False)
    assert isinstance(build_walking_diagram(c).system("foot_filter"), FootTargetFilter)
    d = mighty_dynamic_walk_config()
    assert isinstance(build_walking_diagram(d).system("foot_filter"), BoundedFootTrajectory)


@pytest.mark.parametrize("fields, name", [
    (dict(swing_profile="square"), "swing_profile"),
    (dict(foot_max_speed_mps=1.0), "foot_max_speed_mps"),
    (dict(foot_max_speed_mps=-1.0, foot_max_accel_mps2=1.0), "foot_max_speed_mps"),
    (dict(land_on_circle=1), "land_on_circle"),
])
def test_new_fields_are_validated(fields, name):
    with pytest.raises(ConfigError, match=name):
        WalkConfig(**fields).validate()


@pytest.mark.parametrize("fields, name", [
    (dict(contact_touchdown_theta=0.0), "contact_touchdown_theta"),
    (dict(contact_touchdown_theta=1.5), "contact_touchdown_theta"),
    (dict(force_difference_gain_m_per_ns=-1e-3), "force_difference_gain_m_per_ns"),
    (dict(force_difference_leak_s=0.0), "force_difference_leak_s"),
    (dict(stance_feedback="yes"), "stance_feedback"),
])
def test_new_full_body_fields_are_validated(fields, name):
    """Out-of-range closed-loop fields of full_body are refused naming the field."""
    fb = dataclasses.replace(WalkConfig().full_body, **fields)
    with pytest.raises(ConfigError, match=name):
        WalkConfig(full_body=fb).validate()


def test_momentum_compensation_needs_feedforward():
    fb = dataclasses.replace(WalkConfig().full_body, momentum_compensation=True)
    with pytest.raises(ConfigError, match="momentum_compensation"):
        WalkConfig(full_body=fb).validate()


def test_bounded_step_reaches_the_target_at_rest_within_bounds():
    """The bounded trajectory arrives exactly, at rest, never faster than v_max nor harder than a_max."""
    T, vmax, amax = 1e-3, 1.0, 20.0
    p, v = (0.0, 0.0), (0.0, 0.0)
    target = (0.2, 0.05)
    speeds, accels = [], []
    for _ in range(1000):
        p_new, v_new = bounded_step(p, v, target, vmax, amax, T)
        speeds.append(math.hypot(*v_new))
        accels.append(math.hypot(v_new[0] - v[0], v_new[1] - v[1]) / T)
        p, v = p_new, v_new
        if p == target and v == (0.0, 0.0):
            break
    assert p == target and v == (0.0, 0.0)
    assert max(speeds) <= vmax + 1e-12
    assert max(accels[:-1]) <= amax + 1e-9  # the last tick stops on the target (a few mm/s)
    d = math.hypot(*target)
    t_min = d / vmax + vmax / amax  # trapezoid: accelerate, cruise, brake
    assert len(speeds) * T == pytest.approx(t_min, rel=0.05)


def test_bounded_foot_trajectory_system_follows_its_target():
    """The system version: steady output, then each foot pair moves on its own to its target."""
    sys_ = BoundedFootTrajectory(1e-3, 0.5, 10.0)
    ctx = sys_.CreateDefaultContext()
    sys_.set_steady_output(ctx, [0.0, 0.04, 0.0, -0.04])
    sys_.foot_targets_input.FixValue(ctx, [0.0, 0.04, 0.1, -0.04])
    sim = Simulator(sys_, ctx)
    sim.AdvanceTo(0.1)
    out = sys_.filtered_foot_positions_output.Eval(sim.get_context())
    assert out[0:2] == pytest.approx([0.0, 0.04])
    assert 0.0 < out[2] < 0.1
    sim.AdvanceTo(0.5)
    assert sys_.filtered_foot_positions_output.Eval(sim.get_context()) == pytest.approx([0.0, 0.04, 0.1, -0.04])


def test_box_swing_height_profile():
    """Box profile: 0 at lift-off and touchdown, h in between, continuous, flat at both ends."""
    h = 0.015
    thetas = np.linspace(0.0, 1.0, 2001)
    z = np.array([box_swing_height(t, h) for t in thetas])
    assert z[0] == 0.0 and z[-1] == 0.0
    assert np.all(z >= 0.0) and z.max() == pytest.approx(h)
    assert np.all(z[(thetas >= BOX_RISE) & (thetas <= 1.0 - BOX_DESCENT)] == pytest.approx(h))
    assert np.max(np.abs(np.diff(z))) < 0.01 * h  # continuous
    assert box_swing_height(1e-4, h) < 1e-5 and box_swing_height(1.0 - 1e-4, h) < 1e-5  # zero slope


def test_within_landing_circle():
    """Outside the landing circle a target is moved onto it (just outside, theta = 1); inside it is kept."""
    x, y = within_landing_circle(0.3, 0.0, 0.0, 0.0, 0.2)
    assert math.hypot(x, y) >= 0.2 and x == pytest.approx(0.2) and y == 0.0
    assert within_landing_circle(0.1, 0.05, 0.0, 0.0, 0.2) == [0.1, 0.05]


def test_the_dynamic_config_walks_the_pendulum():
    """The pendulum with mighty_dynamic_walk_config's controller walks its 20 steps and stops, no sideward step."""
    from simreg_drake.walk import run_walk
    r = run_walk(mighty_dynamic_walk_config(), 25.0)
    s = r.summary()
    assert s["steps"] == 20 and not s["fell"] and s["final_com_speed"] < 0.01
    assert max(abs(e["y"]) for e in r.events) < 0.06  # footprints within 2 cm of the feet's y: no sideward step


# ----------------------------------------------------------------------------
# Full dynamics


def _run(config, duration_s):
    from simreg_drake.full_body import run_mighty_dynamic_walk
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return run_mighty_dynamic_walk(config, duration_s)


def test_feedforward_takes_the_sag_out_of_standing():
    """Standing 1 s: without feed-forward the servos sag (COM ~1 mm back); with it the COM stays put."""
    plain = dataclasses.replace(mighty_walk_config(), steps=0).validate()
    fed = dataclasses.replace(mighty_dynamic_walk_config(), steps=0).validate()
    sag = [np.linalg.norm(_run(c, 1.0).com_position[-1, 0:2]) for c in (plain, fed)]
    assert sag[0] > 5e-4
    assert sag[1] < 2e-4


def test_dynamic_config_stands():
    """mighty_dynamic_walk_config with no command stands 3 s: no fall, COM within 5 mm, summary figures sane."""
    r = _run(dataclasses.replace(mighty_dynamic_walk_config(), steps=0).validate(), 3.0)
    s = r.summary()
    assert not s["fell"], s["fall_reason"]
    assert s["com_drift_m"] < 5e-3
    assert s["min_torso_height_fraction"] > 0.95 and s["min_body_height_m"] > 0.02
    assert s["zmp_error_rms_m"] < 5e-3 and s["com_tracking_error_rms_m"] < 1e-3
    assert 0.0 < s["max_torque_fraction"] < 1.0 and s["real_time_factor"] > 0.0


def test_dynamic_walk_starts_walks_four_steps_and_stops():
    """Full dynamics: start, four steps landing within 5 mm of their footprints, stop, stand; no fall."""
    cfg = dataclasses.replace(mighty_dynamic_walk_config(), steps=4).validate()
    r = _run(cfg, 5.0)
    s = r.summary()
    assert not s["fell"], s["fall_reason"]
    assert s["steps"] == 4
    kinds = [e["event"] for e in r.events]
    assert kinds == ["liftoff", "touchdown"] * 4
    # The foot lands on contact, up to 20 % of the way before eq. (10)'s circle: strides of 0.06 - 0.07 m.
    landed = [e["x"] for e in r.events if e["event"] == "touchdown"]
    assert all(0.85 * cfg.stride_m <= b - a <= 1.01 * cfg.stride_m for a, b in zip([0.0] + landed, landed))
    assert max(r.landing_errors_m) < 0.005
    assert s["min_torso_height_fraction"] > 0.95 and s["min_body_height_m"] > 0.02
    assert s["final_com_speed"] < 0.02  # came to rest
    assert np.linalg.norm(np.array(s["final_com"]) - s["final_feet_midpoint"]) < 0.01


def test_zmp_preview_baseline_drives_the_full_body_on_the_simreg_schedule():
    """The time-slaved baseline on the full body: its first lift-off is the schedule's, no fall in 1.2 s."""
    from simreg_drake.footstep_schedule import FootstepSchedule
    from simreg_drake.full_body import build_mighty_dynamic_diagram, simulate_mighty_dynamic
    cfg = dataclasses.replace(mighty_dynamic_walk_config(), steps=4).validate()
    events = [{"t": 0.224, "event": "liftoff", "foot": "right", "x": 0.0, "y": -cfg.foot_y_m},
              {"t": 0.798, "event": "touchdown", "foot": "right", "x": cfg.stride_m, "y": -cfg.foot_y_m}]
    schedule = FootstepSchedule.from_events(events, cfg)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        walking = build_mighty_dynamic_diagram(cfg, controller="zmp-preview", schedule=schedule, horizon_s=3.0)
        r = simulate_mighty_dynamic(walking, 1.2)
    assert not r.fell, r.fall_reason
    kinds = [(e["event"], e["foot"], round(e["t"], 3)) for e in r.events]
    assert kinds[0][:2] == ("liftoff", "right") and abs(kinds[0][2] - 0.224) <= 2e-3
    assert kinds[1][:2] == ("touchdown", "right") and abs(kinds[1][2] - 0.798) <= 2e-3
    assert max(r.landing_errors_m) < 0.01


def test_dynamic_diagram_solves_the_ik_once_a_tick(monkeypatch):
    """The plant and the controller update from the same state, so the IK's solution is computed once a tick."""
    from simreg_drake.full_body import build_mighty_dynamic_diagram
    from simreg_drake.ik_observer import IkObserver
    solves = []
    original = IkObserver._calc_solution

    def counting(self, context, value):
        solves.append(context.get_time())
        original(self, context, value)
    monkeypatch.setattr(IkObserver, "_calc_solution", counting)  # before the cache binds it
    walking = build_mighty_dynamic_diagram(mighty_dynamic_walk_config())
    simulator = Simulator(walking.diagram)
    walking.initialize(simulator.get_mutable_context())
    simulator.Initialize()
    solves.clear()
    ticks = 50
    simulator.AdvanceTo(ticks * walking.config.control_period_s)
    assert len(solves) == ticks
