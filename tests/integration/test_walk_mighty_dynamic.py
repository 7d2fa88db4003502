"""mighty in Drake's full dynamics end to end: standing, the feed-forward, four steps, longer strides (a toe-off past
the flat-foot limit), and the baseline."""

import dataclasses
import math
import warnings

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import EventStatus

from simreg_drake.baseline.schedule import FootstepSchedule
from simreg_drake.core.gait import SETTLED, GaitState
from simreg_drake.models.mighty_dynamic import (build_mighty_dynamic_diagram, mighty_dynamic_walk_config,
                                                run_mighty_dynamic_walk, simulate_mighty_dynamic)
from simreg_drake.models.mighty_replay import mighty_walk_config
from simreg_drake.plants import mighty
from simreg_drake.sim.results import FullBodyResult


def _run(config, duration_s):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return run_mighty_dynamic_walk(config, duration_s)


@pytest.fixture(scope="module")
def standing_plain():
    """The replay's preset (no feed-forward) standing 1.5 s on its PD servos."""
    return _run(dataclasses.replace(mighty_walk_config(), steps=0).validate(), 1.5)


@pytest.fixture(scope="module")
def standing_fed():
    """The full-body preset (feed-forward and the rest) standing 3 s."""
    return _run(dataclasses.replace(mighty_dynamic_walk_config(), steps=0).validate(), 3.0)


def _at(result, t):
    return int(np.searchsorted(result.t, t - 1e-9))


def _watched_walk(walking, watch, duration_s):
    """Simulates a built walk ``duration_s`` with ``watch`` as the simulator's monitor; returns the root context."""
    sim = Simulator(walking.diagram)
    context = sim.get_mutable_context()
    walking.initialize(context)
    sim.set_monitor(watch)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sim.AdvanceTo(duration_s)
    return context


def test_mighty_stands_in_full_dynamics(standing_plain):
    """Standing 1.5 s on PD servos: no fall, COM within 5 mm, both feet loaded, measured ZMP between them."""
    r = standing_plain
    assert isinstance(r, FullBodyResult) and not r.fell, r.fall_reason
    assert np.linalg.norm(r.com_position[-1, :2] - r.com_position[0, :2]) < 5e-3
    assert np.min(r.torso_z) > 0.95 * r.standing_torso_height_m
    loaded = np.all(np.isfinite(r.measured_zmp), axis=1)
    assert loaded[-1]
    assert np.max(np.abs(r.measured_zmp[loaded][-500:, 1])) < 0.042


@pytest.mark.slow  # with the standing_fed fixture: 3 s of mighty in full dynamics
def test_feedforward_takes_the_sag_out_of_standing(standing_plain, standing_fed):
    """Standing 1 s: without feed-forward the servos sag (COM ~1 mm back); with it the COM stays put."""
    sag = [np.linalg.norm(r.com_position[_at(r, 1.0), 0:2]) for r in (standing_plain, standing_fed)]
    assert sag[0] > 5e-4
    assert sag[1] < 2e-4


@pytest.mark.slow  # the standing_fed fixture, if not run above
def test_dynamic_config_stands(standing_fed):
    """mighty_dynamic_walk_config with no command stands 3 s: no fall, COM within 5 mm, summary figures sane."""
    s = standing_fed.summary()
    assert not s["fell"], s["fall_reason"]
    assert s["model"] == "mighty-dynamic" and s["steps"] == 0
    assert s["com_drift_m"] < 5e-3
    assert s["min_torso_height_fraction"] > 0.95 and s["min_body_height_m"] > 0.02
    assert s["zmp_error_rms_m"] < 5e-3 and s["com_tracking_error_rms_m"] < 1e-3
    assert 0.0 < s["max_torque_fraction"] < 1.0 and s["real_time_factor"] > 0.0


@pytest.mark.slow
def test_dynamic_walk_starts_walks_four_steps_and_stops():
    """Full dynamics: start, four steps landing within 5 mm of their footprints, stop, stand; no fall."""
    cfg = dataclasses.replace(mighty_dynamic_walk_config(), steps=4).validate()
    r = _run(cfg, 5.0)
    s = r.summary()
    assert not s["fell"], s["fall_reason"]
    assert s["steps"] == 4
    assert [e["event"] for e in r.events] == ["liftoff", "touchdown"] * 4
    # The foot lands on contact, up to 20 % of the way before eq. (10)'s circle: strides of 0.06 - 0.07 m.
    landed = [e["x"] for e in r.events if e["event"] == "touchdown"]
    assert all(0.85 * cfg.stride_m <= b - a <= 1.01 * cfg.stride_m for a, b in zip([0.0] + landed, landed))
    assert max(r.landing_errors_m) < 0.005
    assert s["min_torso_height_fraction"] > 0.95 and s["min_body_height_m"] > 0.02
    assert s["final_com_speed"] < 0.02  # came to rest
    assert np.linalg.norm(np.array(s["final_com"]) - s["final_feet_midpoint"]) < 0.01


@pytest.mark.slow
@pytest.mark.parametrize("stride", [0.1, 0.116])
def test_dynamic_walk_at_longer_strides_takes_its_steps_and_stops(stride):
    """Full dynamics at 0.1 m and at the legs' flat-foot limit 0.116 m (the stride's gait schedule): six steps
    landing within 1 cm of their footprints, the stop, at rest; no fall."""
    cfg = dataclasses.replace(mighty_dynamic_walk_config(stride), steps=6).validate()
    r = _run(cfg, 6.0)
    s = r.summary()
    assert not s["fell"], s["fall_reason"]
    assert s["steps"] == 6 and s["recovery_steps"] == 0
    landed = [e["x"] for e in r.events if e["event"] == "touchdown"]
    assert all(0.8 * stride <= b - a <= 1.01 * stride for a, b in zip([0.0] + landed, landed))
    assert max(r.landing_errors_m) < 0.01
    assert s["min_torso_height_fraction"] > 0.95
    assert s["final_com_speed"] < 0.05  # came to rest


@pytest.mark.slow
def test_dynamic_walk_past_the_flat_foot_limit_with_a_toe_off():
    """Full dynamics at 0.14 m, past the flat-foot limit (the schedule's toe-off): six steps, the stop, at rest,
    the torso up; the rear heel lifts in the double supports, and while it is up the desired ZMP stays on or
    ahead of its toe edge (the real support), never over the lifted heel."""
    cfg = dataclasses.replace(mighty_dynamic_walk_config(0.14), steps=6).validate()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        walking = build_mighty_dynamic_diagram(cfg, with_loggers=False)
    toe, sat, gait, est = (walking.system(n) for n in ("toe_off", "zmp_saturator", "gait_transition",
                                                        "com_estimator"))
    plant, z_index = walking.plant, mighty.torso_z_index(walking.plant)
    seen = {"pitch": 0.0, "behind_edge": -1.0, "torso": 1.0}

    def watch(root):
        flags = toe.toe_off_output.Eval(toe.GetMyContextFromRoot(root))
        seen["pitch"] = max(seen["pitch"], *toe.sole_pitch_output.Eval(toe.GetMyContextFromRoot(root)))
        g = GaitState(*gait.gait_state_output.Eval(gait.GetMyContextFromRoot(root)))
        for k in (0, 1):
            if flags[k] > 0.5:
                zx = sat.desired_zmp_output.Eval(sat.GetMyContextFromRoot(root))[0]
                seen["behind_edge"] = max(seen["behind_edge"], g.foot_xy(k)[0] + toe.edge_m - zx)
        z = plant.GetPositions(plant.GetMyContextFromRoot(root))[z_index]
        seen["torso"] = min(seen["torso"], z / walking.standing_torso_height_m)
        return EventStatus.Succeeded()

    context = _watched_walk(walking, watch, 8.0)
    g = GaitState(*gait.gait_state_output.Eval(gait.GetMyContextFromRoot(context)))
    com = est.com_state_output.Eval(est.GetMyContextFromRoot(context))
    assert seen["torso"] > 0.9 and g.steps_done == 6 and g.stage == SETTLED
    assert math.hypot(com[2], com[3]) < 0.05  # at rest
    assert seen["pitch"] > math.radians(5.0)  # (rate-bounded within the double support: about 10 deg)
    assert seen["behind_edge"] <= 1e-9


def test_zmp_preview_baseline_drives_the_full_body_on_the_simreg_schedule():
    """The baseline on the full body steps at the schedule's times, no fall, landing within 1 cm."""
    cfg = dataclasses.replace(mighty_dynamic_walk_config(), steps=4).validate()
    events = [{"t": 0.224, "event": "liftoff", "foot": "right", "x": 0.0, "y": -cfg.foot_y_m},
              {"t": 0.798, "event": "touchdown", "foot": "right", "x": cfg.stride_m, "y": -cfg.foot_y_m}]
    schedule = FootstepSchedule.from_events(events, cfg.initial_feet, cfg.first_swing_foot)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        walking = build_mighty_dynamic_diagram(cfg, controller="zmp-preview", schedule=schedule, horizon_s=3.0)
        r = simulate_mighty_dynamic(walking, 1.2)
    assert not r.fell, r.fall_reason
    kinds = [(e["event"], e["foot"], round(e["t"], 3)) for e in r.events]
    assert kinds[0][:2] == ("liftoff", "right") and abs(kinds[0][2] - 0.224) <= 2e-3
    assert kinds[1][:2] == ("touchdown", "right") and abs(kinds[1][2] - 0.798) <= 2e-3
    assert max(r.landing_errors_m) < 0.01


@pytest.mark.slow
def test_landing_by_descent_touches_down_without_sliding_on_friction_half():
    """The 0.1 m schedule lands by descent: on ground friction 0.5 every touchdown comes after the foot's arrival over
    its landing point, the sole touching at under 0.08 m/s across (0.2 m/s without the descent, sliding on the cone);
    six steps and the stop, no fall."""
    cfg = dataclasses.replace(mighty_dynamic_walk_config(0.1), steps=6)
    cfg = dataclasses.replace(cfg, full_body=dataclasses.replace(cfg.full_body, friction=0.5)).validate()
    assert cfg.touchdown_clearance_m > 0.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        walking = build_mighty_dynamic_diagram(cfg, with_loggers=False)
    gait, plant = walking.system("gait_transition"), walking.plant
    soles = [plant.GetFrameByName(mighty.LEFT_SOLE_FRAME), plant.GetFrameByName(mighty.RIGHT_SOLE_FRAME)]
    last, touchdowns = {}, []

    def watch(root):
        g = GaitState(*gait.gait_state_output.Eval(gait.GetMyContextFromRoot(root)))
        if last.get("single") and not g.is_single:
            touchdowns.append((last["arrival_t"], last["speed"]))
        if g.is_single:
            v = soles[g.kicking_foot].CalcSpatialVelocityInWorld(plant.GetMyContextFromRoot(root)).translational()
            last.update(arrival_t=g.arrival_t, speed=math.hypot(v[0], v[1]))
        last["single"] = g.is_single
        return EventStatus.Succeeded()

    context = _watched_walk(walking, watch, 6.0)
    g = GaitState(*gait.gait_state_output.Eval(gait.GetMyContextFromRoot(context)))
    assert g.steps_done == 6 and g.stage == SETTLED and len(touchdowns) == 6
    assert all(arrival > 0.0 for arrival, _ in touchdowns)
    assert max(speed for _, speed in touchdowns) < 0.08, touchdowns


@pytest.mark.slow
def test_foot_damping_walks_over_the_tiles_that_fell_the_walk():
    """On +-1 mm tiles (ground seed 2) the 0.1 m walk falls after its fifth step; with foot damping control
    (``foot_damping_nms_per_rad`` 10) the same walk takes its eight steps, lands within 1 cm and comes to rest."""
    base = mighty_dynamic_walk_config(0.1)

    def walk(damping):
        fb = dataclasses.replace(base.full_body, ground_bump_height_m=0.001, ground_seed=2,
                                 foot_damping_nms_per_rad=damping)
        return _run(dataclasses.replace(base, steps=8, full_body=fb).validate(), 10.0)

    without = walk(0.0)
    assert without.fell and without.summary()["steps"] < 8
    r = walk(10.0)
    s = r.summary()
    assert not s["fell"], s["fall_reason"]
    assert s["steps"] == 8 and max(r.landing_errors_m) < 0.01
    assert s["final_com_speed"] < 0.05  # came to rest
