"""The physical bound to measure push recovery against: N-step capturability of the linear inverted pendulum.

After Koolen, de Boer, Rebula, Goswami and Pratt, "Capturability-based
analysis and control of legged locomotion, part 1", IJRR 2012.  Along one
direction, the pendulum (omega = sqrt(g / z)) stands on a foot whose centre
of pressure reaches ``r`` ahead of the foot point (the sole's toe, or its
side), steps at most ``l`` and takes at least ``dt`` per step.  Its
instantaneous capture point xi = x + xdot / omega (relative to the stance
foot point) is N-step capturable when xi <= d_N:

    d_0 = r,    d_N = (d_(N-1) - r + l) e^(-omega dt) + r,    d_inf = r + l e^(-omega dt) / (1 - e^(-omega dt)).

:func:`max_recoverable_impulse` turns d_N into the largest impulse of a push
of duration T (at most ``dt``) that a pendulum standing at rest over its
foot point can survive with N steps, for the ideal reaction: the centre of
pressure at the sole's edge from the push's onset and, for N >= 1, the
first step taken at the onset (so it lands ``dt`` after it).  No
controller can do better on this model; one that does has a bug in its
bounds.  SI units; impulses in N s.
"""

import math

import numpy as np


def capture_region_radius(r: float, l: float, dt: float, omega: float, n) -> float:
    """d_N (m) by the recursion d_0 = r, d_N = (d_(N-1) - r + l) e^(-omega dt) + r; ``n`` = math.inf: d_inf."""
    _check(r=r, l=l, dt=dt, omega=omega)
    e = math.exp(-omega * dt)
    if n == math.inf:
        return r + l * e / (1.0 - e)
    if isinstance(n, bool) or int(n) != n or n < 0:
        raise ValueError(f"n: must be an integer >= 0 or math.inf, got {n!r}")
    d = r
    for _ in range(int(n)):
        d = (d - r + l) * e + r
    return d


def capture_region_radius_closed_form(r: float, l: float, dt: float, omega: float, n) -> float:
    """d_N (m) in closed form: r + l e (1 - e^N) / (1 - e) with e = e^(-omega dt) (the recursion's solution)."""
    _check(r=r, l=l, dt=dt, omega=omega)
    e = math.exp(-omega * dt)
    tail = 0.0 if n == math.inf else e ** n
    return r + l * e * (1.0 - tail) / (1.0 - e)


def max_recoverable_impulse(mass_kg: float, omega: float, r: float, l: float, dt: float, n,
                            push_s: float = 0.1) -> float:
    """Largest impulse (N s) of a push of ``push_s`` (constant force) that the pendulum survives with ``n`` steps.

    The pendulum of ``mass_kg`` stands at rest over its foot point; the
    centre of pressure sits at the sole's edge ``r`` from the push's onset.
    With a = F / (m omega^2), the capture point during the push is
    xi(t) = (e^(omega t) - 1)(a - r).  With no step it must end within the
    sole: xi(T) <= r.  With n >= 1 steps the first starts at the onset and
    lands at ``dt`` (>= ``push_s``): xi(dt) = r + (xi(T) - r) e^(omega (dt - T))
    must be within l + d_(n-1) (the step, then n - 1 more).
    """
    _check(mass_kg=mass_kg, omega=omega, r=r, dt=dt, push_s=push_s)
    if not l >= 0.0:
        raise ValueError(f"l: must be >= 0 m, got {l}")
    if push_s > dt:
        raise ValueError(f"push_s: the bound needs the push ({push_s} s) no longer than a step ({dt} s)")
    g = math.exp(omega * push_s) - 1.0
    if n == 0:
        a = r * (g + 1.0) / g
    else:
        d_prev = capture_region_radius(r, l, dt, omega, math.inf if n == math.inf else n - 1)
        a = ((l + d_prev - r) * math.exp(-omega * (dt - push_s)) + r * (g + 1.0)) / g
    return mass_kg * omega * omega * a * push_s


def support_reach(half_extents, direction_rad: float) -> float:
    """How far (m) a box of ``half_extents`` (ahead, behind, left, right) reaches along ``direction_rad``.

    The support function of the box: e.g. a sole's toe, heel and sides (the
    centre of pressure's reach), or the step bounds around the pivot foot.
    """
    ahead, behind, left, right = (float(v) for v in half_extents)
    c, s = math.cos(direction_rad), math.sin(direction_rad)
    return (ahead if c >= 0.0 else behind) * abs(c) + (left if s >= 0.0 else right) * abs(s)


def directional_impulse_bounds(mass_kg: float, omega: float, sole, step, dt: float, direction_deg: float,
                               push_s: float = 0.1, steps=(0, 1, 2, math.inf)) -> dict:
    """The impulse bound (N s) along a push direction, for each step count of ``steps``.

    ``sole`` = (toe, heel, left side, right side) reach of the centre of
    pressure around the foot point and ``step`` = (ahead, behind, left,
    right) bounds of a step (m), both in the walking frame (x forward, y
    left); the one-dimensional pendulum along the push direction (degrees
    from +x toward +y) sees their support functions as r and l.
    """
    a = math.radians(direction_deg)
    r, l = support_reach(sole, a), support_reach(step, a)
    return {n: max_recoverable_impulse(mass_kg, omega, r, l, dt, n, push_s) for n in steps}


def _check(**values):
    for name, v in values.items():
        if not (isinstance(v, (int, float, np.floating)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{name}: must be a finite number > 0, got {v!r}")
