"""Beyond the paper: foot damping control's kernels (Kajita et al., IROS 2010), one sole at a time.

A rigid sole on uneven ground rests on three of its corners, or rocks on
two: its centre of pressure cannot reach where the desired ZMP asks.  The
ankle's target is turned so the measured centre of pressure moves toward
the desired one: a sole whose pressure lies ahead of where it should
pitches toe up, one whose pressure lies to its left rolls its left edge up,
at a rate of the ankle-torque error over a damping (N m s/rad), and the
turn leaks back to level with a time constant.  Sole frame: x forward, y
left, on the sole's bottom face; pitch positive toe down, roll positive
left edge up (the IK observer's ``sole_pitch``, ``sole_roll``).
"""

from .heading import to_heading


def desired_sole_cop(zmp_x: float, zmp_y: float, foot_x: float, foot_y: float, yaw: float,
                     toe_m: float, heel_m: float, side_m: float) -> tuple:
    """The desired ZMP's nearest point (x, y; m, sole frame) of the sole rectangle at (foot_x, foot_y, yaw).

    World (zmp, foot: m; yaw: rad); the rectangle reaches ``toe_m`` ahead,
    ``heel_m`` behind and ``side_m`` to each side of the foot point.
    """
    u, w = to_heading((foot_x, foot_y, yaw), zmp_x, zmp_y)
    return min(max(u, -heel_m), toe_m), min(max(w, -side_m), side_m)


def measured_sole_cop(fz_n: float, mx_nm: float, my_nm: float) -> tuple:
    """The centre of pressure (x, y; m, sole frame) of a foot wrench [F_z, M_x, M_y] about the sole frame's origin."""
    return -my_nm / fz_n, mx_nm / fz_n


def damping_rates(pitch: float, roll: float, fz_n: float, cop_measured, cop_desired, damping_nms_per_rad: float,
                  leak_s: float) -> tuple:
    """(d pitch / dt, d roll / dt) (rad/s) of a loaded sole.

    The ankle-torque error about the sole's y axis is F_z (x_measured -
    x_desired) (N m), about its x axis F_z (y_measured - y_desired); each
    turns the sole's target at that error over ``damping_nms_per_rad``,
    against a leak of the angle over ``leak_s`` (s).
    """
    ex = cop_measured[0] - cop_desired[0]
    ey = cop_measured[1] - cop_desired[1]
    return (-fz_n * ex / damping_nms_per_rad - pitch / leak_s,
            fz_n * ey / damping_nms_per_rad - roll / leak_s)
