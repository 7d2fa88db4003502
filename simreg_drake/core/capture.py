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
                            push_s: float = 0.1, xi0_m: float = 0.0, first_step_s: float | None = None,
                            r0: float | None = None) -> float:
    """Largest impulse (N s) of a push of ``push_s`` (constant force) that the pendulum survives with ``n`` steps.

    At the push's onset the pendulum of ``mass_kg`` has its capture point
    ``xi0_m`` ahead of its foot point along the push (0: standing at rest
    over it; a walking COM's capture point runs ahead of the stance foot);
    the centre of pressure sits at the sole's edge ``r`` from the onset.
    With a = F / (m omega^2) and g = e^(omega T) - 1, the capture point at
    the push's end is xi(T) = xi0 (g + 1) + (a - r) g.  With no step it must
    be within the sole: xi(T) <= r.  With n >= 1 steps the first lands
    ``first_step_s`` after the onset (default ``dt``: a step started at the
    onset; a foot already swinging may land sooner, even during the push),
    ``l`` ahead, and the next ones every ``dt`` (>= ``push_s``): the capture
    point relative to the new foot, carried back to the landing as if the
    push had ended there, must be within d_(n-1).  For ``first_step_s`` =
    ``dt``: xi(dt) = r + (xi(T) - r) e^(omega (dt - T)) <= l + d_(n-1).
    ``r0`` (default ``r``) is the centre of pressure's reach before the
    first step, e.g. of a double support's polygon from the foot point.
    Negative when even no push is recoverable from that state.
    """
    _check(mass_kg=mass_kg, omega=omega, r=r, dt=dt, push_s=push_s)
    if not l >= 0.0:
        raise ValueError(f"l: must be >= 0 m, got {l}")
    if push_s > dt:
        raise ValueError(f"push_s: the bound needs the push ({push_s} s) no longer than a step ({dt} s)")
    if not math.isfinite(xi0_m):
        raise ValueError(f"xi0_m: must be a finite number of m, got {xi0_m!r}")
    r0 = r if r0 is None else r0
    if not (math.isfinite(r0) and r0 >= r):
        raise ValueError(f"r0: must be a finite reach >= r = {r} m, got {r0!r}")
    tau = dt if first_step_s is None else first_step_s
    if not (math.isfinite(tau) and 0.0 <= tau <= dt):
        raise ValueError(f"first_step_s: must be in [0, dt = {dt}] s, got {first_step_s!r}")
    if n == 0:
        g = math.exp(omega * push_s) - 1.0
        a = (r0 - xi0_m) * (g + 1.0) / g
        return mass_kg * omega * omega * a * push_s
    d_prev = capture_region_radius(r, l, dt, omega, math.inf if n == math.inf else n - 1)
    # The capture point relative to the new foot at the landing, push-free equivalent: affine in a.
    f0, f1 = (_landed_capture_point(omega, r0, r, l, push_s, xi0_m, tau, a) for a in (0.0, 1.0))
    a = (d_prev - f0) / (f1 - f0)
    return mass_kg * omega * omega * a * push_s


def _landed_capture_point(omega, r0, r, l, push_s, xi0, tau, a):
    """Capture point (m) relative to the first step's foot at its landing ``tau``, for a push of a (m) lasting
    ``push_s``, the centre of pressure at ``r0`` before it: xi' = r + (xi'(T) - r) e^(-omega (T - tau)) when the
    push outlasts the landing."""
    def flow(xi, p, acc, t):  # xi' = omega (xi - p + acc): constant centre of pressure p and push acc
        return (p - acc) + (xi - p + acc) * math.exp(omega * t)
    if tau >= push_s:
        return flow(flow(xi0, r0, a, push_s), r0, 0.0, tau - push_s) - l
    landed = flow(xi0, r0, a, tau) - l
    end = flow(landed, r, a, push_s - tau)
    return r + (end - r) * math.exp(-omega * (push_s - tau))


def support_reach(half_extents, direction_rad: float) -> float:
    """How far (m) a box of ``half_extents`` (ahead, behind, left, right) reaches along ``direction_rad``.

    The support function of the box: e.g. a sole's toe, heel and sides (the
    centre of pressure's reach), or the step bounds around the pivot foot.
    """
    ahead, behind, left, right = (float(v) for v in half_extents)
    c, s = math.cos(direction_rad), math.sin(direction_rad)
    return (ahead if c >= 0.0 else behind) * abs(c) + (left if s >= 0.0 else right) * abs(s)


def directional_impulse_bounds(mass_kg: float, omega: float, sole, step, dt: float, direction_deg: float,
                               push_s: float = 0.1, steps=(0, 1, 2, math.inf), xi0_m=(0.0, 0.0),
                               first_step_s: float | None = None, support=None) -> dict:
    """The impulse bound (N s) along a push direction, for each step count of ``steps``.

    ``sole`` = (toe, heel, left side, right side) reach of the centre of
    pressure around the foot point and ``step`` = (ahead, behind, left,
    right) bounds of a step (m), both in the walking frame (x forward, y
    left); the one-dimensional pendulum along the push direction (degrees
    from +x toward +y) sees their support functions as r and l, and the
    component of ``xi0_m`` (the capture point's offset (x, y) from the foot
    point at the onset, m; default at rest) along it; ``first_step_s`` as
    in :func:`max_recoverable_impulse`; ``support`` (toe, heel, left,
    right; default ``sole``) the reach of the support before the first step
    (a double support's, around the same foot point).
    """
    a = math.radians(direction_deg)
    r, l = support_reach(sole, a), support_reach(step, a)
    xi = float(xi0_m[0]) * math.cos(a) + float(xi0_m[1]) * math.sin(a)
    r0 = r if support is None else max(r, support_reach(support, a))
    return {n: max_recoverable_impulse(mass_kg, omega, r, l, dt, n, push_s, xi, first_step_s, r0) for n in steps}


def _check(**values):
    for name, v in values.items():
        if not (isinstance(v, (int, float, np.floating)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{name}: must be a finite number > 0, got {v!r}")
