"""The paper's Fig. 10 and Fig. 11 redrawn from a run (matplotlib, no display)."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402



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
    axes[0].legend(loc="upper left", fontsize=7, ncol=2)
    fig.suptitle(f"{title}: stride {r.config.stride_m} m, {r.config.steps} steps, reading '{r.config.reading}'"
                 "\n(grey lines: lift-off dotted, touchdown solid)", fontsize=10)
    fig.tight_layout()
    return fig


def save_fig10(result, path: Path) -> None:
    """Fig. 10: loci of ref COM, COM, simulated and desired ZMP, foot targets and feet, in x and y."""
    fig = _figure(result, None, "Fig. 10 (redrawn): loci of COM, ZMP and feet")
    _save(fig, path)


def save_fig11(result, path: Path) -> None:
    """Fig. 11: the same loci zoomed to t = 0 - 1.5 s."""
    fig = _figure(result, 1.5, "Fig. 11 (redrawn): zoom t = 0 - 1.5 s")
    _save(fig, path)


def _save(fig, path: Path) -> None:
    import os
    import tempfile
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".png", dir=path.parent)
    os.close(fd)
    from .walk import file_mode
    os.chmod(tmp, file_mode())
    try:
        fig.savefig(tmp, dpi=110)
        os.replace(tmp, path)
    finally:
        plt.close(fig)
        if os.path.exists(tmp):
            os.unlink(tmp)
