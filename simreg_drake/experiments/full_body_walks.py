"""The figures of one full-body walk, shared by the experiments that run many (stride range, realistic plant)."""

from __future__ import annotations

import math
import warnings

from ..config import WalkConfig


def walking_speed_mps(events) -> float:
    """The touchdowns' mean forward advance (m/s), first to last touchdown; NaN with fewer than two."""
    td = [e for e in events if e["event"] == "touchdown"]
    if len(td) < 2 or td[-1]["t"] <= td[0]["t"]:
        return math.nan
    return (td[-1]["x"] - td[0]["x"]) / (td[-1]["t"] - td[0]["t"])


def walk_figures(config: WalkConfig, duration_s: float) -> dict:
    """Runs the full-body walk of ``config`` for ``duration_s`` s (no recording) and returns its figures:
    whether and when it fell, the steps (and recovery steps), whether it came to rest (slower than
    ``settle_speed_mps`` at the end), the largest landing error, the walking speed, the measured -
    desired ZMP (RMS, max), the largest torque as a fraction of its limit, the lowest torso height as
    a fraction of standing (above the ground plane), the COM's drift and the real-time factor."""
    from ..models.mighty_dynamic import run_mighty_dynamic_walk
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = run_mighty_dynamic_walk(config, duration_s, record=False)
    s = r.summary()
    return {"fell": s["fell"], "fall_time_s": s["fall_time_s"], "fall_reason": s["fall_reason"],
            "steps": s["steps"], "recovery_steps": s["recovery_steps"],
            "at_rest": bool(not s["fell"] and s["final_com_speed"] < config.settle_speed_mps),
            "final_com_speed_mps": s["final_com_speed"], "max_landing_error_m": s["max_landing_error_m"],
            "walking_speed_mps": walking_speed_mps(r.events), "zmp_error_rms_m": s["zmp_error_rms_m"],
            "zmp_error_max_m": s["zmp_error_max_m"], "max_torque_fraction": s["max_torque_fraction"],
            "min_torso_height_fraction": s["min_torso_height_fraction"], "com_drift_m": s["com_drift_m"],
            "real_time_factor": s["real_time_factor"]}


def figures_line(m: dict) -> str:
    """One line of :func:`walk_figures`' figures."""
    fell = f"FELL at {m['fall_time_s']:.2f} s ({m['fall_reason']})" if m["fell"] else "no fall"
    rest = "at rest" if m["at_rest"] else f"not at rest ({m['final_com_speed_mps']:.3f} m/s)"
    return (f"{fell}, {m['steps']} steps (+{m['recovery_steps']} recovery), {rest}, "
            f"landings within {1e3 * m['max_landing_error_m']:.1f} mm, {m['walking_speed_mps']:.3f} m/s, "
            f"ZMP error {1e3 * m['zmp_error_rms_m']:.1f} mm RMS / {1e3 * m['zmp_error_max_m']:.0f} mm max, "
            f"torque <= {100 * m['max_torque_fraction']:.0f} % of its limit, "
            f"torso >= {100 * m['min_torso_height_fraction']:.1f} %, COM drift {1e3 * m['com_drift_m']:.2f} mm, "
            f"real-time factor {m['real_time_factor']:.2f}")
