"""simreg_drake.extensions.com_filter: the LIPM Kalman filter of the COM state, its noise and its latency compensation."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from simreg_drake.extensions.com_filter import ComKalmanFilter, lipm_transition, steady_state_gain

OMEGA = math.sqrt(9.8 / 0.26)
DT = 0.001


def test_lipm_transition_is_the_exact_flow():
    """(A, B) over dt equal the integrated c'' = omega^2 (c - p) with p held."""
    A, B = lipm_transition(OMEGA, 0.01)
    sol = solve_ivp(lambda t, s: [s[1], OMEGA ** 2 * (s[0] - 0.03)], (0, 0.01), [0.01, -0.2], rtol=1e-12, atol=1e-14)
    assert np.allclose(A @ [0.01, -0.2] + B * 0.03, sol.y[:, -1], atol=1e-10)


def test_steady_state_gain_is_a_fixed_point_of_the_riccati_recursion():
    """The gain is stable: the error dynamics (I - K C) A have their eigenvalues inside the unit circle."""
    A, _ = lipm_transition(OMEGA, DT)
    K = steady_state_gain(A, 0.002, 2.0, DT)
    E = (np.eye(2) - np.outer(K, [1.0, 0.0])) @ A
    assert np.max(np.abs(np.linalg.eigvals(E))) < 1.0
    assert 0.0 < K[0] < 1.0 and K[1] > 0.0
    # Less noise: a larger position gain (the filter trusts the measurement more).
    assert steady_state_gain(A, 0.0001, 2.0, DT)[0] > K[0]


def _lipm_run(latency_ticks, noise, seed=0, n=2000):
    """A pendulum's [x, xdot] under a varying ZMP; the filter fed its delayed, noisy position and ZMP."""
    rng = np.random.default_rng(seed)
    A, B = lipm_transition(OMEGA, DT)
    s = np.array([0.0, 0.05])
    truth, zmps = [], []
    for k in range(n):
        p = s[0] + 0.02 * math.sin(2 * math.pi * 0.8 * k * DT) - 0.004 * s[1]  # a ZMP that keeps it bounded
        truth.append(s.copy())
        zmps.append(p)
        s = A @ s + B * p
    f = ComKalmanFilter(omega=OMEGA, period_s=DT, position_noise_m=max(noise, 1e-4), acceleration_noise_mps2=2.0,
                        latency_s=latency_ticks * DT)
    ctx = f.CreateDefaultContext()
    out = []
    for k in range(n):
        j = max(0, k - latency_ticks)
        f.com_position_input.FixValue(ctx, [truth[j][0] + noise * rng.normal(), 0.0, 0.26])
        f.measured_zmp_input.FixValue(ctx, [zmps[j], 0.0])
        out.append(f.com_state_output.Eval(ctx).copy())
        ctx.SetDiscreteState(f.EvalUniquePeriodicDiscreteUpdate(ctx).value())
    return np.array(truth), np.array(out)


def test_filter_tracks_a_pendulum_and_compensates_the_latency():
    """Exact delayed data: the estimate is the current state (latency predicted away) to micrometres."""
    truth, est = _lipm_run(2, 0.0)
    err = est[500:, [0, 2]] - truth[500:]
    assert np.max(np.abs(err[:, 0])) < 2e-5 and np.max(np.abs(err[:, 1])) < 2e-4
    # Without the compensation the same data lag by 2 ticks: a larger error.
    f_lag = truth[498:-2, 0]
    assert np.max(np.abs(f_lag - truth[500:, 0])) > 5 * np.max(np.abs(err[:, 0]))


def test_filter_smooths_position_noise_into_a_usable_velocity():
    """2.3 mm of white position noise (0.5 deg of attitude at 0.26 m): the velocity error stays a few cm/s."""
    truth, est = _lipm_run(2, 0.0023, seed=1)
    v_err = est[500:, 2] - truth[500:, 1]
    x_err = est[500:, 0] - truth[500:, 0]
    assert np.sqrt(np.mean(v_err ** 2)) < 0.03
    assert np.sqrt(np.mean(x_err ** 2)) < 0.0023  # better than one measurement
    naive = np.diff(truth[500:, 0] + 0.0023 * np.random.default_rng(1).normal(size=len(truth) - 500)) / DT
    assert np.sqrt(np.mean(v_err ** 2)) < 0.01 * np.std(naive)


def test_filter_refuses_a_bad_latency():
    """A negative latency is refused."""
    with pytest.raises(Exception, match="latency_s"):
        ComKalmanFilter(omega=OMEGA, period_s=DT, position_noise_m=0.001, acceleration_noise_mps2=1.0, latency_s=-1)
