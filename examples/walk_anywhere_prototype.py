"""Walk-anywhere on the pendulum before the integration: the design of docs/walk_anywhere.md, measured.

    python examples/walk_anywhere_prototype.py --goal 0.6,0.4,90 [--out DIR]
    python examples/walk_anywhere_prototype.py --command 0,0.2,0,0 --command 3,0,0,30 \\
        --command 6,0,0.05,0 --command 9,0,0,0 --duration 13
    python examples/walk_anywhere_prototype.py --model mighty --goal 0.5,0

A throwaway: the Fig. 8 blocks folded into one discrete LeafSystem
(``PrototypeController``) driving the pendulum, with the rules of the design
(numbered as in docs/walk_anywhere.md, "The rules") on the kernels of
``simreg_drake.core.heading`` and ``core.command``.  It exists so that the
design's numbers can be reproduced until the real blocks take the rules
over (the integration step); then it goes.  It prints one summary line
(fell, steps, the largest distance of the desired ZMP outside the real
support, the least gap between the soles, the goal errors or the segments'
mean speeds) and with ``--out`` writes ``path.png``
(:func:`~simreg_drake.viz.figures.save_path_figure`).
"""

import argparse
import json
import math
from pathlib import Path
from typing import NamedTuple

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import VectorLogSink

from simreg_drake.blocks.simulated_regulator import placed_gains
from simreg_drake.blocks.walk_command import CommandSchedule, GoalCommand
from simreg_drake.config import WalkConfig
from simreg_drake.core.command import (StepLimits, WalkCommand, attach_option_values, parse_command, parse_goal,
                                       plan_step)
from simreg_drake.core.heading import (Pose2, angle_difference, feet_heading, pose_swing_progress,
                                       posed_support_edges, realigned_foot_target, realigned_reference,
                                       rotated_sole_edges, rotated_sole_polygon, separating_gap, to_heading,
                                       to_world)
from simreg_drake.core.polygon import inside_edges, project_edges
from simreg_drake.core.swing import swing_height
from simreg_drake.plants.pendulum import InvertedPendulumPlant

DOUBLE, SINGLE = 0.0, 1.0
WALKING, STOPPING, SETTLED = 0.0, 1.0, 2.0
TARGET_BEYOND = 0.05
"""Rule 4: the planned landing is aimed at this fraction beyond itself, so the filtered foot crosses the
landing circle (theta = 1) instead of creeping up to it."""
IOTA_DEADBAND_M2 = 1e-6
"""Rule 4: iota (eq. 7) within this of 0 from below counts as 0 (a COM at rest does not step)."""
REPLAN_BEFORE_THETA = 0.5
"""Rule 3: the swinging foot's landing follows the command until this far through the swing."""


class State(NamedTuple):
    """The prototype's discrete state: the gait (with yaws), the simulated ZMP, the foot filters."""

    phase: float
    pivot: float
    lx: float
    ly: float
    lyaw: float
    rx: float
    ry: float
    ryaw: float
    k0x: float
    k0y: float
    k0yaw: float
    ldx: float
    ldy: float
    ldyaw: float
    su: float
    sw: float
    steps: float
    stage: float
    t_td: float
    step_s: float
    refx: float
    refy: float
    zsx: float
    zsy: float
    f1: tuple
    f2: tuple
    hold: tuple

    def pose(self, foot: int) -> Pose2:
        return Pose2(self.lx, self.ly, self.lyaw) if foot == 0 else Pose2(self.rx, self.ry, self.ryaw)

    def with_pose(self, foot: int, p) -> "State":
        if foot == 0:
            return self._replace(lx=p[0], ly=p[1], lyaw=p[2])
        return self._replace(rx=p[0], ry=p[1], ryaw=p[2])


N_SCALARS = 24


def _pack(s: State) -> list:
    return list(s[:N_SCALARS]) + list(s.f1) + list(s.f2) + list(s.hold)


def _unpack(v) -> State:
    v = list(v)
    return State(*v[:N_SCALARS], tuple(v[N_SCALARS:N_SCALARS + 6]), tuple(v[N_SCALARS + 6:N_SCALARS + 12]),
                 tuple(v[N_SCALARS + 12:N_SCALARS + 18]))


def _side(left: bool) -> float:
    return 1.0 if left else -1.0


class PrototypeController(LeafSystem):
    """Fig. 8 with walk-anywhere's rules, folded into one 1 kHz system (inputs com_state, walk_command)."""

    def __init__(self, cfg: WalkConfig, limits: StepLimits):
        super().__init__()
        self.c, self.lim, self.sole = cfg, limits, tuple(cfg.sole)
        self.kx = placed_gains(cfg.omega2, cfg.poles_x, "poles_x")
        self.ky = placed_gains(cfg.omega2, cfg.poles_y, "poles_y")
        self.T = cfg.control_period_s
        self.a = math.exp(-self.T / cfg.filter_tau_s)  # 1/(tau s + 1)^2 as two exact first-order stages
        self.yaw_length = 0.5 * (cfg.sole_toe_m + cfg.sole_heel_m)
        (lx, ly), (rx, ry) = cfg.initial_feet
        feet = (lx, ly, 0.0, rx, ry, 0.0)
        s0 = State(DOUBLE, 0.0 if cfg.first_swing_foot == "right" else 1.0, lx, ly, 0.0, rx, ry, 0.0,
                   0, 0, 0, 0, 0, 0, 0, 0, 0, SETTLED, 0, 0, *cfg.initial_com_m, *cfg.initial_com_m,
                   feet, feet, feet)
        self.com_state_input = self.DeclareVectorInputPort("com_state", 4)
        self.walk_command_input = self.DeclareVectorInputPort("walk_command", 8)
        self._index = self.DeclareDiscreteState(BasicVector(_pack(s0)))
        self.desired_zmp_output = self.DeclareVectorOutputPort("desired_zmp", 2, self._calc_desired_zmp,
                                                               prerequisites_of_calc={self.xd_ticket()})
        self.state_output = self.DeclareStateOutputPort("state", self._index)
        self.DeclarePeriodicDiscreteUpdateEvent(self.T, 0.0, self._update)

    # Rule 6: the support polygon of the rotated soles; the desired ZMP its nearest point.
    def support_edges(self, s: State):
        p = int(s.pivot)
        single = s.phase > 0.5
        return posed_support_edges(s.pose(0), s.pose(1), not single or p == 0, not single or p == 1, self.sole)

    def desired_zmp(self, s: State):
        return project_edges(self.support_edges(s), s.zsx, s.zsy)

    def _calc_desired_zmp(self, context, out):
        out.SetFromVector(self.desired_zmp(_unpack(context.get_discrete_state(self._index).get_value())))

    # Rule 7: eq. (5) in the pivot's heading frame (the x poles forward, the y poles sideways).
    def zmp_rate(self, s: State, com, ref):
        psi = s.pose(int(s.pivot)).yaw
        c, sn = math.cos(psi), math.sin(psi)

        def local(dx, dy):
            return c * dx + sn * dy, -sn * dx + c * dy
        rc, v, rz = local(ref[0] - com[0], ref[1] - com[1]), local(com[2], com[3]), local(ref[0] - s.zsx,
                                                                                          ref[1] - s.zsy)
        ru = self.kx[0] * rc[0] - self.kx[1] * v[0] + self.kx[2] * rz[0]
        rw = self.ky[0] * rc[1] - self.ky[1] * v[1] + self.ky[2] * rz[1]
        return c * ru - sn * rw, sn * ru + c * rw

    # Rule 5: eq. (10) with the sole's yaw.
    def theta(self, s: State, f2) -> float:
        k = 1 - int(s.pivot)
        return pose_swing_progress(f2[3 * k:3 * k + 3], (s.k0x, s.k0y, s.k0yaw), (s.ldx, s.ldy, s.ldyaw),
                                   self.yaw_length)

    # Rule 2: the lateral reference of single support.
    def reference(self, s: State, f2):
        if s.phase > 0.5 and s.stage == WALKING:
            pivot = s.pose(int(s.pivot))
            long_step = not inside_edges(rotated_sole_edges(*pivot, *self.sole), s.refx, s.refy)
            theta = self.theta(s, f2) if long_step else 0.0
            lw = to_heading(pivot, s.ldx, s.ldy)[1]
            return to_world(pivot, self.c.r * s.su, (1.0 - theta) * self.c.r * s.sw + theta * lw)
        return s.refx, s.refy

    def _reference_stride(self, plan, kicking_left: bool):
        """Rule 1: eq. (11)'s s, without the lateral part of a leading side step (the COM stays on the pivot)."""
        sw = plan.stride_w_m
        return plan.stride_u_m, (0.0 if _side(kicking_left) * sw > 0.0 else sw)

    def _update(self, context, dstate):
        s = _unpack(context.get_discrete_state(self._index).get_value())
        t = context.get_time()
        com = self.com_state_input.Eval(context).tolist()
        cmd = WalkCommand(*self.walk_command_input.Eval(context).tolist())
        zd = self.desired_zmp(s)
        f1, f2 = list(s.f1), list(s.f2)
        a = self.a
        nf1 = [a * y + (1 - a) * u for y, u in zip(f1, s.hold)]
        nf2 = [a * y + (1 - a) * u for y, u in zip(f2, f1)]
        touchdown = s.phase > 0.5 and self.theta(s, f2) >= 1.0
        if touchdown:  # the paper's reset: the simulated ZMP to the desired ZMP of the support before landing
            zs = zd
        else:
            r = self.zmp_rate(s, com, self.reference(s, f2))
            zs = (s.zsx + self.T * r[0], s.zsy + self.T * r[1])
        s = s._replace(zsx=zs[0], zsy=zs[1])
        if touchdown:
            k = 1 - int(s.pivot)
            foot = f2[3 * k:3 * k + 3]
            s = s.with_pose(k, (foot[0], foot[1], s.ldyaw))._replace(
                phase=DOUBLE, pivot=float(k), steps=s.steps + 1, step_s=t - s.t_td, t_td=t)
        elif s.phase > 0.5 and s.stage == WALKING and self.theta(s, f2) < REPLAN_BEFORE_THETA:
            # Rule 3: the landing of the swinging foot follows the command until mid-swing.
            p = int(s.pivot)
            k0 = Pose2(s.k0x, s.k0y, s.k0yaw)
            plan = plan_step(s.pose(p), k0, p == 1, cmd, s.step_s, self.lim, self.sole)
            if plan.step:
                land = plan.landing_pose(s.pose(p))
                su, sw = self._reference_stride(plan, p == 1)
                s = s._replace(ldx=land.x, ldy=land.y, ldyaw=k0.yaw + angle_difference(land.yaw, k0.yaw),
                               su=su, sw=sw)
        if s.phase < 0.5:
            p, kick = int(s.pivot), 1 - int(s.pivot)
            plan = plan_step(s.pose(p), s.pose(kick), kick == 0, cmd, s.step_s, self.lim, self.sole)
            if plan.step:  # Rule 1: eq. (11) realigned, re-planned every tick of double support
                su, sw = self._reference_stride(plan, kick == 0)
                ref = realigned_reference(s.pose(p), su, sw, self.c.r)
                s = s._replace(stage=WALKING, refx=ref[0], refy=ref[1])
                if inside_edges(rotated_sole_edges(*s.pose(p), *self.sole), zd[0], zd[1]):  # Rule 3: lift-off
                    land, k0 = plan.landing_pose(s.pose(p)), s.pose(kick)
                    s = s._replace(phase=SINGLE, k0x=k0.x, k0y=k0.y, k0yaw=k0.yaw, ldx=land.x, ldy=land.y,
                                   ldyaw=k0.yaw + angle_difference(land.yaw, k0.yaw), su=su, sw=sw)
                    if s.step_s <= 0.0:
                        s = s._replace(t_td=t - self.lim.nominal_step_s)
            else:  # Rule 8: no step: the two-stage stop, in the feet's heading frame
                h = feet_heading(s.pose(0), s.pose(1))
                if s.stage == WALKING:
                    ref = to_world(h, 0.0, to_heading(h, *s.pose(p)[:2])[1])
                    s = s._replace(stage=STOPPING, refx=ref[0], refy=ref[1])
                elif s.stage == STOPPING and math.hypot(com[2], com[3]) < self.c.settle_speed_mps:
                    s = s._replace(stage=SETTLED, refx=h.x, refy=h.y)
                elif s.stage == SETTLED:
                    s = s._replace(refx=h.x, refy=h.y)
        hold = [s.lx, s.ly, s.lyaw, s.rx, s.ry, s.ryaw]
        if s.phase > 0.5:  # Rule 4: the kicking foot's target, eq. (6)-(8) realigned around the planned landing
            p, k = int(s.pivot), 1 - int(s.pivot)
            pivot = s.pose(p)
            lu, lw = to_heading(pivot, s.ldx, s.ldy)
            ku, kw = to_heading(pivot, s.k0x, s.k0y)
            aim = to_world(pivot, lu + TARGET_BEYOND * (lu - ku), lw + TARGET_BEYOND * (lw - kw))
            cu, cw = to_heading(pivot, com[0], com[1])
            su, sw = to_heading(pivot, zs[0], zs[1])
            du, dw = to_heading(pivot, zd[0], zd[1])
            if -IOTA_DEADBAND_M2 < (cu - su) * (cu - du) < 0.0:
                su = cu
            if -IOTA_DEADBAND_M2 < (cw - sw) * (cw - dw) < 0.0:
                sw = cw
            yaws = (angle_difference(s.k0yaw, pivot.yaw), angle_difference(s.ldyaw, pivot.yaw))
            tx, ty = realigned_foot_target(self.c.foot_location, pivot, com[:2], to_world(pivot, su, sw), zd, aim,
                                           k == 0, yaws, self.sole)
            hold[3 * k:3 * k + 3] = [tx, ty, s.ldyaw]
        s = s._replace(f1=tuple(nf1), f2=tuple(nf2), hold=tuple(hold))
        dstate.get_mutable_vector(self._index).SetFromVector(_pack(s))


def run_prototype(cfg: WalkConfig, limits: StepLimits, source, duration_s: float) -> dict:
    """Runs the prototype on the pendulum of ``cfg`` (RK3, steps of the control period); the logs."""
    b = DiagramBuilder()
    plant = b.AddSystem(InvertedPendulumPlant(gravity_mps2=cfg.gravity_mps2, com_height_m=cfg.com_height_m,
                                              mass_kg=cfg.mass_kg, initial_com_m=cfg.initial_com_m))
    ctrl = b.AddSystem(PrototypeController(cfg, limits))
    src = b.AddSystem(source)
    b.Connect(plant.com_state_output, ctrl.com_state_input)
    b.Connect(src.walk_command_output, ctrl.walk_command_input)
    b.Connect(ctrl.desired_zmp_output, plant.zmp_input)
    logs = {}
    for name, port in (("state", ctrl.state_output), ("com", plant.com_state_output),
                       ("zmp", ctrl.desired_zmp_output), ("command", src.walk_command_output)):
        logs[name] = b.AddSystem(VectorLogSink(port.size(), cfg.control_period_s))
        b.Connect(port, logs[name].get_input_port())
    diagram = b.Build()
    sim = Simulator(diagram)
    ApplySimulatorConfig(SimulatorConfig(integration_scheme="runge_kutta3", max_step_size=cfg.control_period_s,
                                         use_error_control=False, target_realtime_rate=0.0), sim)
    ctx = sim.get_mutable_context()
    sim.Initialize()
    fell, t = False, 0.0
    while t < duration_s - 1e-9 and not fell:
        t = min(duration_s, t + 0.1)
        sim.AdvanceTo(t)
        com = plant.com_state_output.Eval(diagram.GetSubsystemContext(plant, ctx))
        zd = ctrl.desired_zmp_output.Eval(diagram.GetSubsystemContext(ctrl, ctx))
        fell = not np.all(np.isfinite(com)) or math.hypot(com[0] - zd[0], com[1] - zd[1]) > 0.3
    out = {name: log.FindLog(ctx) for name, log in logs.items()}
    return {"t": out["state"].sample_times(), "states": [_unpack(v) for v in out["state"].data().T],
            "com": out["com"].data().T, "zmp": out["zmp"].data().T, "command": out["command"].data().T,
            "fell": fell, "controller": ctrl}


def summarize(run: dict, cfg: WalkConfig, goal=None, segments=()) -> dict:
    """fell, steps, zmp_outside_m (desired ZMP's largest distance outside the real support), min_sole_gap_m,
    the final COM speed; the goal errors; per segment (t0, t1) the mean forward / leftward speed and yaw rate."""
    ctrl, states, t, com = run["controller"], run["states"], run["t"], run["com"]
    sole = tuple(cfg.sole)
    worst, gap = 0.0, math.inf
    for i, s in enumerate(states):
        z = run["zmp"][i]
        nx, ny = project_edges(ctrl.support_edges(s), z[0], z[1])
        worst = max(worst, math.hypot(z[0] - nx, z[1] - ny))
        if i % 5 == 0 or (i and states[i - 1].phase != s.phase):
            gap = min(gap, separating_gap(rotated_sole_polygon(s.pose(0), sole), rotated_sole_polygon(s.pose(1), sole)))
    last = states[-1]
    out = {"fell": run["fell"], "steps": int(last.steps), "zmp_outside_m": worst, "min_sole_gap_m": gap,
           "final_speed_mps": float(math.hypot(com[-1][2], com[-1][3])), "t_end_s": float(t[-1])}
    if goal is not None:
        h = feet_heading(last.pose(0), last.pose(1))
        out["goal_position_error_m"] = float(math.hypot(com[-1][0] - goal[0], com[-1][1] - goal[1]))
        out["goal_yaw_error_deg"] = math.degrees(abs(angle_difference(h.yaw, goal[2])))
    headings = [feet_heading(s.pose(0), s.pose(1)).yaw for s in states]
    for t0, t1 in segments:
        i, j = (min(int(np.searchsorted(t, v)), len(t) - 1) for v in (t0, t1))
        frame = Pose2(com[i][0], com[i][1], headings[i])
        du, dw = to_heading(frame, com[j][0], com[j][1])
        turn = sum(angle_difference(headings[k + 1], headings[k]) for k in range(i, j))
        dt = t[j] - t[i]
        out[f"segment {t0:g}-{t1:g} s"] = {"forward_mps": du / dt, "leftward_mps": dw / dt,
                                           "yaw_rate_degps": math.degrees(turn / dt)}
    return out


def save_path(run: dict, cfg: WalkConfig, path, goal=None, title="") -> None:
    """``path.png`` of a prototype run: the initial feet and every touchdown, the COM, its reference."""
    from simreg_drake.viz.figures import save_path_figure
    states = run["states"]
    prints = [("left", *states[0].pose(0)), ("right", *states[0].pose(1))]
    for a, b in zip(states, states[1:]):
        if a.phase > 0.5 and b.phase < 0.5:
            k = int(b.pivot)
            prints.append((("left", "right")[k], *b.pose(k)))
    ref = np.array([[s.refx, s.refy] for s in states])
    save_path_figure(path, footprints=prints, com_xy=run["com"][:, :2], reference_xy=ref, sole=cfg.sole,
                     goal=goal, title=title)


def main(argv=None):
    import sys
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--goal", type=parse_goal, help="X,Y[,YAW_DEG] (m, m, deg; world frame)")
    p.add_argument("--command", type=parse_command, action="append", default=[], help="T,VX,VY,WZ (s, m/s, deg/s)")
    p.add_argument("--model", choices=("pendulum", "mighty"), default="pendulum",
                   help="the pendulum of the paper, or mighty's preset on the pendulum (the replay's controller)")
    p.add_argument("--duration", type=float, default=14.0, help="simulated seconds")
    p.add_argument("--max-yaw-deg", type=float, default=30.0, help="StepLimits.max_yaw_rad in degrees")
    p.add_argument("--out", type=Path, help="folder for path.png and summary.json")
    args = p.parse_args(attach_option_values(sys.argv[1:] if argv is None else argv))
    if args.model == "mighty":
        from simreg_drake.models.mighty_replay import mighty_walk_config
        cfg = mighty_walk_config()
    else:
        cfg = WalkConfig().validate()
    limits = StepLimits.for_walk(cfg.stride_m, cfg.foot_y_m, max_yaw_rad=math.radians(args.max_yaw_deg)
                                 ).validate(cfg.sole)
    if args.goal is not None:
        source, goal, segments = GoalCommand(*args.goal.goal_pose), args.goal.goal_pose, ()
    else:
        source, goal = CommandSchedule(args.command), None
        times = sorted(c.t_s for c in args.command)
        segments = list(zip(times, times[1:]))
    run = run_prototype(cfg, limits, source, args.duration)
    summary = summarize(run, cfg, goal, segments)
    print(json.dumps(summary))
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        what = (f"goal ({goal[0]:g}, {goal[1]:g}, {math.degrees(goal[2]):g} deg)" if goal is not None
                else "command schedule")
        save_path(run, cfg, args.out / "path.png", goal, f"walk-anywhere prototype, {args.model}: {what}")
        (args.out / "summary.json").write_text(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
