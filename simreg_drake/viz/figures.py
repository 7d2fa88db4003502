"""The paper's Fig. 10 and Fig. 11 redrawn from a run, and its top view (matplotlib, no display)."""

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..sim.outputs import atomic_write  # noqa: E402



def _loci(ax, r, axis: int, t_max=None):
    t = r.t
    sel = slice(None) if t_max is None else t <= t_max
    name = "xy"[axis]
    ax.plot(t[sel], r.reference_com[sel, axis], color="red", lw=1.0, label=f"ref {name} (referential COM)")
    ax.plot(t[sel], r.com_state[sel, axis], color="black", lw=1.6, label=f"{name} (COM)")
    ax.plot(t[sel], r.simulated_zmp[sel, axis], color="green", lw=1.0, ls="--", label=f"simulated ZMP {name}~_Z")
    ax.plot(t[sel], r.desired_zmp[sel, axis], color="blue", lw=1.2, label=f"desired ZMP d{name}_Z")
    ax.plot(t[sel], r.foot_targets[sel, axis], color="orange", lw=0.8, ls=":", label=f"d{name}_L (left target)")
    ax.plot(t[sel], r.foot_targets[sel, 2 + axis], color="purple", lw=0.8, ls=":", label=f"d{name}_R (right target)")
    ax.plot(t[sel], r.foot_positions[sel, axis], color="orange", lw=1.2, label=f"{name}_L (left, filtered)")
    ax.plot(t[sel], r.foot_positions[sel, 3 + axis], color="purple", lw=1.2, label=f"{name}_R (right, filtered)")
    ax.set_ylabel(f"{name} [m]")
    ax.grid(True, alpha=0.3)


def _figure(r, t_max, title):
    fig, axes = plt.subplots(2, 1, figsize=(10, 8), sharex=True)
    _loci(axes[0], r, 0, t_max)
    _loci(axes[1], r, 1, t_max)
    axes[1].set_xlabel("t [s]")
    for e in r.events:
        if t_max is None or e["t"] <= t_max:
            for ax in axes:
                ax.axvline(e["t"], color="gray", lw=0.5, alpha=0.5,
                           ls="-" if e["event"] == "touchdown" else ":")
    for p in getattr(r, "pushes", ()):
        if t_max is None or p.t_s <= t_max:
            for axis, ax in enumerate(axes):
                _push_arrow(ax, r, p, axis)
    axes[0].legend(loc="upper left", fontsize=7, ncol=2)
    fig.suptitle(f"{title}: stride {r.config.stride_m} m, {r.config.steps} steps, reading '{r.config.reading}'"
                 "\n(grey lines: lift-off dotted, touchdown solid)", fontsize=10)
    fig.tight_layout()
    return fig


def _push_arrow(ax, r, push, axis: int) -> None:
    """A push drawn on one axis' panel: its interval shaded, an arrow at the COM along the force's
    component on that axis (length in proportion to the component, a fifth of the panel for |F|)."""
    import numpy as np
    ax.axvspan(push.t_s, push.t_end_s, color="crimson", alpha=0.12, lw=0)
    f = (push.fx_n, push.fy_n)[axis]
    magnitude = float(np.hypot(push.fx_n, push.fy_n))
    if abs(f) <= 1e-9 * magnitude or len(r.t) == 0:  # no component on this axis (cos 90 deg is 6e-17)
        return
    i = min(int(np.searchsorted(r.t, push.t_s)), len(r.t) - 1)
    y0 = r.com_state[i, axis]
    lo, hi = ax.get_ylim()
    dy = 0.2 * (hi - lo) * f / magnitude
    ax.annotate("", xy=(push.t_s, y0 + dy), xytext=(push.t_s, y0),
                arrowprops=dict(arrowstyle="->", color="crimson", lw=1.8))
    ax.text(push.t_s, y0 + dy, f" push {'xy'[axis]} {f:+.0f} N, {push.duration_s:g} s", color="crimson",
            fontsize=7, va="bottom" if dy >= 0 else "top")


def save_frontier(rows, path: Path, title: str = "Push-recovery frontier", no_step_limit_mps=None,
                  bound_mps=None) -> None:
    """Polar plot of a push-sweep frontier: per phase, the largest recovered COM velocity change (m/s)
    against the push direction (deg from +x forward toward +y left), one curve per controller.

    ``rows`` are dicts with ``controller``, ``phase``, ``direction_deg``, ``max_delta_v_mps``;
    ``no_step_limit_mps`` (optional) is drawn as a dashed circle; ``bound_mps`` (optional, direction
    (deg) -> m/s) as a dotted grey curve: the infinite-step capture bound.
    """
    import numpy as np
    phases = list(dict.fromkeys(r["phase"] for r in rows))
    controllers = list(dict.fromkeys(r["controller"] for r in rows))
    colours = {"simreg": "tab:blue", "zmp-preview": "tab:red"}
    fig, axes = plt.subplots(1, max(1, len(phases)), subplot_kw={"projection": "polar"},
                             figsize=(4.2 * max(1, len(phases)), 4.6), squeeze=False)
    top = max([float(r["max_delta_v_mps"]) for r in rows] + [no_step_limit_mps or 0.0, 1e-3]
              + list((bound_mps or {}).values()))
    for ax, phase in zip(axes[0], phases):
        for c in controllers:
            sel = sorted((r for r in rows if r["phase"] == phase and r["controller"] == c),
                         key=lambda r: float(r["direction_deg"]))
            if not sel:
                continue
            a = np.radians([float(r["direction_deg"]) for r in sel] + [float(sel[0]["direction_deg"])])
            v = [float(r["max_delta_v_mps"]) for r in sel] + [float(sel[0]["max_delta_v_mps"])]
            ax.plot(a, v, "o-", color=colours.get(c), label=c, lw=1.5, ms=4)
        if no_step_limit_mps:
            th = np.linspace(0, 2 * np.pi, 100)
            ax.plot(th, np.full_like(th, no_step_limit_mps), "k--", lw=0.8, label="omega x toe")
        if bound_mps:
            ds = sorted(bound_mps)
            ax.plot(np.radians(ds + ds[:1]), [bound_mps[d] for d in ds + ds[:1]], ":", color="grey", lw=1.2,
                    label="capture bound (inf. steps)")
        ax.set_ylim(0, 1.1 * top)
        ax.set_title(phase, fontsize=10)
    axes[0][0].legend(loc="lower left", bbox_to_anchor=(-0.25, -0.2), fontsize=8)
    fig.suptitle(f"{title}\nlargest recovered COM velocity change (m/s) by push direction (0 deg = forward, "
                 "90 deg = left)", fontsize=10)
    fig.tight_layout()
    _save(fig, path)


def save_fig10(result, path: Path) -> None:
    """Fig. 10: loci of ref COM, COM, simulated and desired ZMP, foot targets and feet, in x and y."""
    fig = _figure(result, None, "Fig. 10 (redrawn): loci of COM, ZMP and feet")
    _save(fig, path)


def save_fig11(result, path: Path) -> None:
    """Fig. 11: the same loci zoomed to t = 0 - 1.5 s."""
    fig = _figure(result, 1.5, "Fig. 11 (redrawn): zoom t = 0 - 1.5 s")
    _save(fig, path)


def walk_footprints(result) -> list:
    """The footprints of a run for :func:`path_figure`: (foot, x, y, yaw) of the two feet at the start (the
    first gait state) and of every touchdown (``events``), m and rad, in time order."""
    footprints = []
    if len(result.t):
        first = result.gait(0)
        footprints += [(name, *first.foot_pose(foot)) for foot, name in enumerate(("left", "right"))]
    footprints += [(e["foot"], e["x"], e["y"], e.get("yaw", 0.0)) for e in result.events
                   if e["event"] == "touchdown"]
    return footprints


def save_walk_path(result, path: Path) -> Path:
    """``path.png`` of a run: :func:`save_path_figure` of its footprints (:func:`walk_footprints`), the COM
    path, the referential COM and the goal (``result.goal``, if any)."""
    goal = result.goal_pose() if hasattr(result, "goal_pose") else getattr(result, "goal", None)
    title = "Path (top view)"
    if goal is not None:
        title += f": goal ({goal[0]:g} m, {goal[1]:g} m, {math.degrees(goal[2]):g} deg)"
    return save_path_figure(path, footprints=walk_footprints(result), com_xy=result.com_state[:, 0:2],
                            sole=tuple(result.config.sole), reference_xy=result.reference_com, goal=goal,
                            title=title)


def save_walk_figures(result, out_dir: Path) -> list[Path]:
    """``fig10.png``, ``fig11.png`` and ``path.png`` (the top view) of a run into ``out_dir``; returns their
    paths."""
    out_dir = Path(out_dir)
    paths = [out_dir / "fig10.png", out_dir / "fig11.png", out_dir / "path.png"]
    save_fig10(result, paths[0])
    save_fig11(result, paths[1])
    save_walk_path(result, paths[2])
    return paths


def _save(fig, path: Path) -> None:
    """Saves ``fig`` as a PNG at ``path`` atomically (:func:`~simreg_drake.sim.outputs.atomic_write`)."""
    try:
        atomic_write(Path(path), lambda f: fig.savefig(f, format="png", dpi=110), binary=True)
    finally:
        plt.close(fig)


FOOT_COLOURS = {"left": "tab:orange", "right": "tab:purple"}
"""Footprint colours of :func:`path_figure` (the left and right foot colours of Fig. 10's redraw)."""


def path_figure(*, footprints, com_xy, sole, reference_xy=None, goal=None, title: str = "Path (top view)"):
    """A top view of a walk (matplotlib Figure): footprints, the COM path and its reference, the goal.

    ``footprints``: (foot, x, y, yaw) per footprint, ``foot`` ``"left"`` /
    ``"right"`` (or 0 / 1), m and rad, world frame (e.g. the initial feet
    and the touchdowns of ``events.csv``), each drawn as its sole
    rectangle (``sole``: toe, heel, side in m) turned by its yaw;
    ``com_xy`` (n, 2) the COM path (black) and ``reference_xy`` (n, 2) the
    referential COM (red); ``goal`` (x, y[, yaw]) a star with an arrow
    along its yaw.  Axes in m, equal scale.
    """
    import numpy as np
    from matplotlib.patches import Polygon as PolygonPatch

    from ..core.heading import sole_corners

    fig, ax = plt.subplots(figsize=(7, 7))
    drawn = set()
    points = []
    for foot, x, y, yaw in footprints:
        name = foot if isinstance(foot, str) else ("left", "right")[int(foot)]
        corners = sole_corners(float(x), float(y), float(yaw), *sole)
        points.extend(corners)
        ax.add_patch(PolygonPatch(corners, closed=True, fill=True, alpha=0.25, lw=1.0,
                                  facecolor=FOOT_COLOURS[name], edgecolor=FOOT_COLOURS[name],
                                  label=f"{name} footprints" if name not in drawn else None))
        drawn.add(name)
    com = np.asarray(com_xy, dtype=float).reshape(-1, 2)
    if len(com):
        ax.plot(com[:, 0], com[:, 1], color="black", lw=1.5, label="COM")
        points.extend(map(tuple, com))
    if reference_xy is not None:
        ref = np.asarray(reference_xy, dtype=float).reshape(-1, 2)
        ax.plot(ref[:, 0], ref[:, 1], color="red", lw=1.0, ls="--", label="reference COM (eq. 11)")
        points.extend(map(tuple, ref))
    if goal is not None:
        gx, gy = float(goal[0]), float(goal[1])
        gyaw = float(goal[2]) if len(goal) > 2 else 0.0
        ax.plot([gx], [gy], marker="*", ms=14, color="tab:green", ls="none", label="goal", zorder=5)
        length = 0.3 * (sole[0] + sole[1]) + 0.05
        tip = (gx + length * np.cos(gyaw), gy + length * np.sin(gyaw))
        ax.annotate("", xy=tip, xytext=(gx, gy), arrowprops=dict(arrowstyle="->", color="tab:green", lw=2.0),
                    zorder=5)
        points.extend([(gx, gy), tip])  # the view holds the arrow too
    if points:
        p = np.asarray(points, dtype=float)
        centre = 0.5 * (p.min(axis=0) + p.max(axis=0))
        half = 0.55 * max(float((p.max(axis=0) - p.min(axis=0)).max()), 0.2)  # a square view, 10 % margin
        ax.set_xlim(centre[0] - half, centre[0] + half)
        ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return fig


def save_path_figure(path: Path, *, footprints, com_xy, sole, reference_xy=None, goal=None,
                     title: str = "Path (top view)") -> Path:
    """Writes :func:`path_figure` as a PNG at ``path`` atomically (``path.png`` of a run); returns the path."""
    fig = path_figure(footprints=footprints, com_xy=com_xy, sole=sole, reference_xy=reference_xy, goal=goal,
                      title=title)
    _save(fig, Path(path))
    return Path(path)
