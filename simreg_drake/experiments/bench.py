"""Benchmarks of the pendulum walk and of the full-body model (``simreg-drake bench``).

Every figure is measured in this one process, ``repeats`` times, and shown as
the median with its min-max spread:

* **walk**: the paper's walk (default config, ``steps`` 6, 10 s simulated) run
  by :func:`~simreg_drake.models.pendulum.run_walk`; the figure is its ``wall_time``,
  the simulator loop alone (``Simulator.AdvanceTo`` with the fall monitor
  and the nine loggers; diagram build, context set-up and log extraction
  excluded).  It is compared with :func:`bare_walk`, the same control law
  written as a plain Python loop (the limit a Diagram can approach).
* **controller tick**: the cost of one 1 kHz tick of the controller systems
  (plant, monitor and loggers excluded): see :func:`controller_tick_cost`.
* **full body**: the real-time factor of mighty in full dynamics standing
  and walking, each run against the MultibodyPlant alone for the same
  simulated time (:func:`time_full_body`), and the cost of the IK and the
  feed-forward per tick (:func:`ik_feedforward_tick_cost`).
* **scaling**: the simulator loop for 10, 20 and 40 s simulated with
  ``steps`` large enough to keep walking the whole time, and the time to
  build the Diagram.

``json_path``: every figure of the table (its values, median, min and max)
with the machine (CPUs and their model, the load average before and after,
Python, drake, numba) and the commit of the package, so one run can be
compared with another (:func:`bench_json`).
"""

import json
import os
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass

import numpy as np

from ..config import WalkConfig
from ..core.gait import GaitState
from ..errors import ConfigError
from .bare_loop import bare_walk


# ----------------------------------------------------------------------------
# Measurements


def _spread(values):
    """(median, min, max) of a list of numbers."""
    return statistics.median(values), min(values), max(values)


def time_walks(config: WalkConfig, duration_s: float, repeats: int, floor_blocks: int | None = None) -> dict:
    """Wall times (s) of the Diagram's simulator loop, the whole ``run_walk`` and :func:`bare_walk`.

    The Diagram and the bare loop are run alternately, so a change of load on
    the machine hits both; each repetition gives one ratio.  With
    ``floor_blocks``, each repetition also runs :func:`framework_floor` with
    that many blocks right after the Diagram: ``floor`` and ``ratio_floor``
    (Diagram / floor, per repetition).
    """
    from ..models.pendulum import run_walk
    loop, total, bare, ratio, floor, ratio_floor = [], [], [], [], [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = run_walk(config, duration_s)
        total.append(time.perf_counter() - t0)
        loop.append(r.wall_time)
        if floor_blocks:
            floor.append(framework_floor(floor_blocks, duration_s, config.control_period_s))
            ratio_floor.append(r.wall_time / floor[-1])
        b = bare_walk(config, duration_s)
        bare.append(b.wall_time)
        ratio.append(r.wall_time / b.wall_time)
    return {"loop": loop, "total": total, "bare": bare, "ratio": ratio, "floor": floor, "ratio_floor": ratio_floor,
            "events": (len(r.events), len(b.events)), "fell": (r.fell, b.fell)}


def time_floor(config: WalkConfig, duration_s: float, repeats: int) -> dict:
    """:func:`framework_floor` with as many blocks as the walking Diagram has Python LeafSystems.

    Each repetition also times :func:`bare_walk`, for the floor's ratio to the limit.
    """
    from ..models.pendulum import build_walking_diagram
    n = len(python_leaf_systems(build_walking_diagram(config, with_loggers=False).diagram))
    floor, ratio = [], []
    for _ in range(repeats):
        f = framework_floor(n, duration_s, config.control_period_s)
        floor.append(f)
        ratio.append(f / bare_walk(config, duration_s).wall_time)
    return {"blocks": n, "floor": floor, "ratio": ratio}


def python_leaf_systems(system) -> list:
    """The leaf systems written in Python inside ``system`` (a Diagram), recursively: the Fig. 8 blocks."""
    from pydrake.systems.framework import Diagram
    found = []
    for sub in system.GetSystems():
        if isinstance(sub, Diagram):
            found += python_leaf_systems(sub)
        elif not type(sub).__module__.startswith("pydrake"):
            found.append(sub)
    return found


def framework_floor(n_blocks: int, duration_s: float, period_s: float = 0.001) -> float:
    """Wall time (s) of ``n_blocks`` Python LeafSystems that do nothing, simulated ``duration_s`` s.

    The floor of a Diagram with one Python LeafSystem per block: each block
    has a periodic discrete update every ``period_s`` that reads its input
    (the previous block's output, a 4-vector of its discrete state) and
    changes nothing, so a tick costs ``n_blocks`` updates and ``n_blocks -
    1`` output calcs, each a crossing from Drake's C++ into Python, and
    no arithmetic.  The walking Diagram crosses about as often a tick
    (the fall monitor and the polygon cache besides).
    """
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder, LeafSystem

    class _Empty(LeafSystem):
        def __init__(self, with_input):
            super().__init__()
            self._x = self.DeclareDiscreteState(4)
            self.u = self.DeclareVectorInputPort("u", 4) if with_input else None
            self.DeclareVectorOutputPort("y", 4, self._calc, prerequisites_of_calc={self.xd_ticket()})
            self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

        def _calc(self, context, output):
            output.SetFromVector(context.get_discrete_state(self._x).get_value())

        def _update(self, context, discrete_state):
            if self.u is not None:
                self.u.Eval(context)

    if isinstance(n_blocks, bool) or not isinstance(n_blocks, int) or n_blocks < 1:
        raise ConfigError(f"framework_floor n_blocks: must be an integer >= 1, got {n_blocks!r}")
    builder = DiagramBuilder()
    blocks = [builder.AddSystem(_Empty(i > 0)) for i in range(n_blocks)]
    for a, b in zip(blocks, blocks[1:]):
        builder.Connect(a.get_output_port(), b.get_input_port())
    simulator = Simulator(builder.Build())
    simulator.Initialize()
    t0 = time.perf_counter()
    simulator.AdvanceTo(duration_s)
    return time.perf_counter() - t0


def controller_tick_cost(config: WalkConfig, sample_times=None, iterations: int = 200) -> dict:
    """Cost (s) of one 1 kHz tick of all the controller systems together, the plant excluded.

    Method: the walk is simulated (its own Diagram, no loggers) and stopped
    at ``sample_times`` (default every 0.1 s from 0.05 to 2.95 s: double
    and single support, stopping, standing).  At each stop, repeatedly:
    every cache of the context is invalidated (mutable access to the
    discrete and the continuous state, as a tick does), then
    ``EvalUniquePeriodicDiscreteUpdate`` of each discrete block (simulated
    regulator, gait transition, foot-target hold) on its own context
    computes the tick's updates, which evaluates every controller output
    they read (desired ZMP and its support polygon cache, support,
    reference COM, touchdown, foot targets), and the outputs no update
    reads are evaluated (swing-foot positions, the IP observer's desired
    COM).  The time of the invalidation alone is subtracted.  The plant's
    only part is its ``com_state`` output (a 4x4 C++ product).  Returns
    per-stop medians, split by support phase.  (The Diagram-level
    ``EvalUniquePeriodicDiscreteUpdate`` is not used: it re-maps every
    subsystem's events on each call, ~50 us that the Simulator does not
    spend per tick.)
    """
    from pydrake.systems.analysis import Simulator

    from ..models.pendulum import build_walking_diagram
    from ..sim.run import integration_step
    from pydrake.systems.analysis import ApplySimulatorConfig, SimulatorConfig

    if sample_times is None:
        sample_times = [0.05 + 0.1 * i for i in range(30)]
    walking = build_walking_diagram(config, with_loggers=False)
    diagram = walking.diagram
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    walking.initialize(context)
    ApplySimulatorConfig(SimulatorConfig(integration_scheme="runge_kutta3", use_error_control=False,
                                         max_step_size=integration_step(config)), simulator)
    simulator.Initialize()
    swing, obs, gait = walking.system("swing_foot"), walking.system("ip_observer"), walking.system("gait_transition")
    reg, hold = walking.system("simulated_regulator"), walking.system("foot_target_hold")
    swing_ctx, obs_ctx, gait_ctx, reg_ctx, hold_ctx = (
        s.GetMyContextFromRoot(context) for s in (swing, obs, gait, reg, hold))
    swing_out, obs_out = swing.foot_positions_output, obs.desired_com_output
    per_stop, phases = [], []
    clock = time.perf_counter
    for t in sample_times:
        simulator.AdvanceTo(t)
        g = gait.gait_state_output.Eval(gait_ctx)
        phases.append(GaitState(*g.tolist()).support_label())
        base, full = [], []
        for _ in range(iterations):
            t0 = clock()
            context.get_mutable_discrete_state()
            context.get_mutable_continuous_state()
            t1 = clock()
            context.get_mutable_discrete_state()
            context.get_mutable_continuous_state()
            reg.EvalUniquePeriodicDiscreteUpdate(reg_ctx)
            gait.EvalUniquePeriodicDiscreteUpdate(gait_ctx)
            hold.EvalUniquePeriodicDiscreteUpdate(hold_ctx)
            swing_out.Eval(swing_ctx)
            obs_out.Eval(obs_ctx)
            t2 = clock()
            base.append(t1 - t0)
            full.append(t2 - t1)
        per_stop.append(max(0.0, statistics.median(full) - statistics.median(base)))
    return {"per_stop": per_stop, "phases": phases, "times": list(sample_times)}


def time_scaling(durations=(10.0, 20.0, 40.0), repeats: int = 3) -> dict:
    """Simulator-loop wall time (s) for each simulated duration, walking the whole time.

    ``steps`` is set to a million so the walk never stops (about 0.4 s per
    step: 100 steps in 40 s).
    """
    from ..models.pendulum import run_walk
    cfg = WalkConfig(steps=1_000_000).validate()
    out = {d: [] for d in durations}
    steps = {}
    for _ in range(repeats):
        for d in durations:
            r = run_walk(cfg, d)
            out[d].append(r.wall_time)
            steps[d] = (r.summary()["steps"], r.fell)
    return {"walls": out, "steps": steps}


def time_build(config: WalkConfig, repeats: int) -> dict:
    """Wall times (s) of ``build_walking_diagram`` (with its loggers) and of the simulator set-up."""
    from pydrake.systems.analysis import Simulator

    from ..models.pendulum import build_walking_diagram
    build, setup = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        walking = build_walking_diagram(config)
        t1 = time.perf_counter()
        simulator = Simulator(walking.diagram)
        walking.initialize(simulator.get_mutable_context())
        simulator.Initialize()
        setup.append(time.perf_counter() - t1)
        build.append(t1 - t0)
    return {"build": build, "setup": setup}


def plant_alone(config: WalkConfig, duration_s: float) -> float:
    """Wall time (s) of mighty's MultibodyPlant alone standing ``duration_s`` s: the plant's share.

    The full-body diagram's plant (same step, contact geometry, PD servos),
    with its desired state fixed at the controller's standing pose and no
    feed-forward: the cost of the physics with both soles in contact, and
    nothing in Python.
    """
    import warnings

    from pydrake.multibody.tree import JointActuatorIndex
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder

    from ..models.mighty_replay import ik_observer_for
    from ..plants.full_body import add_mighty_dynamic_plant
    builder = DiagramBuilder()
    plant, _, instance = add_mighty_dynamic_plant(builder, config.full_body, config.mighty_urdf)
    diagram = builder.Build()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        q0 = ik_observer_for(config).initial_positions()
    simulator = Simulator(diagram)
    pc = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    plant.SetPositions(pc, q0)
    joints = [plant.get_joint_actuator(JointActuatorIndex(i)).joint() for i in range(plant.num_actuators())]
    desired = np.concatenate([[q0[j.position_start()] for j in joints], np.zeros(len(joints))])
    plant.get_desired_state_input_port(instance).FixValue(pc, desired)
    plant.get_actuation_input_port(instance).FixValue(pc, np.zeros(plant.num_actuated_dofs(instance)))
    simulator.Initialize()
    t0 = time.perf_counter()
    simulator.AdvanceTo(duration_s)
    return time.perf_counter() - t0


def plant_replay(config: WalkConfig, duration_s: float) -> dict:
    """The walk's own plant cost: the full-body walk, then its plant alone replaying the walk's inputs.

    Runs the full-body walk of ``config`` for ``duration_s`` s, recording at
    every step the plant's desired-state (the servos' targets) and actuation
    (the feed-forward) inputs, then the same MultibodyPlant alone with those
    inputs played back by C++ ``TrajectorySource`` s (zero-order hold) from
    the walk's initial state: the same physics, contact sequence and SAP
    solves as the walk, and nothing in Python.  Returns the wall times (s)
    ``walk`` (with the recording monitor), ``replay`` and ``standing``
    (:func:`plant_alone` for the same time), and ``replay_torso_error_m``,
    the replayed torso position's distance from the walk's at the end (the
    replay reproduces the walk).
    """
    import warnings

    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder, EventStatus
    from pydrake.systems.primitives import TrajectorySource
    from pydrake.trajectories import PiecewisePolynomial

    from ..models.mighty_dynamic import build_mighty_dynamic_diagram
    from ..plants import mighty
    from ..plants.full_body import add_mighty_dynamic_plant
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        walking = build_mighty_dynamic_diagram(config, None, with_loggers=False)
    simulator = Simulator(walking.diagram)
    context = simulator.get_mutable_context()
    walking.initialize(context)
    plant, instance = walking.plant, walking.model_instance
    plant_context = plant.GetMyContextFromRoot(context)
    desired_port, actuation_port = plant.get_desired_state_input_port(instance), plant.get_actuation_input_port(instance)
    q_start = plant.GetPositions(plant_context).copy()
    times, desired, actuation = [], [], []

    def record(root):
        # At the end of each step: the inputs the plant's next update reads.
        times.append(root.get_time())
        desired.append(desired_port.Eval(plant_context).copy())
        actuation.append(actuation_port.Eval(plant_context).copy())
        return EventStatus.Succeeded()

    simulator.set_monitor(record)
    simulator.Initialize()
    t0 = time.perf_counter()
    simulator.AdvanceTo(duration_s)
    walk_wall = time.perf_counter() - t0
    simulator.clear_monitor()
    q_end = plant.GetPositions(plant_context).copy()

    builder = DiagramBuilder()
    replay_plant, _, replay_instance = add_mighty_dynamic_plant(builder, config.full_body, config.mighty_urdf)
    t = np.array(times)
    for port, values in ((replay_plant.get_desired_state_input_port(replay_instance), desired),
                         (replay_plant.get_actuation_input_port(replay_instance), actuation)):
        source = builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(t, np.array(values).T)))
        builder.Connect(source.get_output_port(), port)
    replay = Simulator(builder.Build())
    replay_context = replay_plant.GetMyMutableContextFromRoot(replay.get_mutable_context())
    replay_plant.SetPositions(replay_context, q_start)
    replay.Initialize()
    # The hold's last sample is at the walk's last step: replay up to it.
    t_end = float(t[-1])
    t0 = time.perf_counter()
    replay.AdvanceTo(t_end)
    replay_wall = time.perf_counter() - t0
    z = mighty.torso_z_index(plant)
    torso = slice(z - 2, z + 1)  # the floating base's position in q
    error = float(np.linalg.norm(replay_plant.GetPositions(replay_context)[torso] - q_end[torso]))
    return {"walk": walk_wall, "replay": replay_wall, "standing": plant_alone(config, t_end),
            "replay_torso_error_m": error}


def time_full_body(repeats: int, stand_s: float = 3.0, walk_s: float = 1.6) -> dict:
    """The full-body mighty run: real-time factors standing and walking, each against the plant alone.

    ``stand``: :func:`~simreg_drake.models.mighty_dynamic.mighty_dynamic_walk_config` with
    no steps for ``stand_s``; ``walk``: its walk for ``walk_s`` (1.6 s: the
    first two steps; 15 s: the 20 steps and the stop).  Wall times are the
    simulator loops (``wall_time``); each is followed by :func:`plant_alone`
    for the same simulated time: ``plant_share`` (the standing run's),
    ``walk_over_plant`` (the walk's wall time over the plant alone's).
    ``floor_rtf``: the real-time factor of the plant alone plus
    :func:`framework_floor` with as many empty blocks as the full-body
    Diagram has Python LeafSystems (``floor_blocks``), the best a Diagram
    of this shape could do with free arithmetic.
    """
    import dataclasses
    import warnings

    from ..models.mighty_dynamic import (build_mighty_dynamic_diagram, mighty_dynamic_walk_config,
                                         run_mighty_dynamic_walk)
    base = mighty_dynamic_walk_config()
    stand_cfg = dataclasses.replace(base, steps=0).validate()
    out = {"stand_rtf": [], "walk_rtf": [], "plant_share": [], "plant_rtf": [], "walk_steps": [],
           "floor_rtf": [], "walk_over_plant": [], "walk_wall": [], "walk_plant_wall": [],
           "replay_over_standing": [], "walk_over_replay": []}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out["floor_blocks"] = len(python_leaf_systems(build_mighty_dynamic_diagram(base, with_loggers=False).diagram))
    for _ in range(repeats):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            stand = run_mighty_dynamic_walk(stand_cfg, stand_s, record=False)
            plant = plant_alone(base, stand_s)
            walk = run_mighty_dynamic_walk(base, walk_s, record=False)
            walk_plant = plant_alone(base, walk_s)
        out["stand_rtf"].append(stand.sim_time / stand.wall_time)
        out["walk_rtf"].append(walk.sim_time / walk.wall_time)
        out["walk_wall"].append(walk.wall_time)
        out["walk_plant_wall"].append(walk_plant)
        out["walk_over_plant"].append(walk.wall_time / walk_plant)
        out["plant_rtf"].append(stand_s / plant)
        out["plant_share"].append(plant / stand.wall_time)
        out["walk_steps"].append((walk.summary()["steps"], walk.fell))
        out["floor_rtf"].append(stand_s / (plant + framework_floor(out["floor_blocks"], stand_s,
                                                                   base.control_period_s)))
        replay = plant_replay(base, walk_s)
        out["replay_over_standing"].append(replay["replay"] / replay["standing"])
        out["walk_over_replay"].append(walk.wall_time / replay["replay"])
    return out


_CALLBACK_MODULES = ("plants.com_estimator", "plants.contact_zmp", "plants.push", "blocks.ik_observer",
                     "blocks.simulated_regulator", "blocks.zmp_saturator", "blocks.gait_transition",
                     "blocks.foot_planner", "blocks.swing_foot", "extensions.feedforward",
                     "extensions.foot_force_control", "extensions.stance_feedback", "extensions.bounded_swing")
"""The modules whose LeafSystems :func:`callback_costs` times."""


def callback_costs(walk_s: float = 2.0) -> dict:
    """CPU time (s per control tick) of each Python system's own callbacks in the full-body walk.

    Every ``_calc*`` and ``_update*`` method of the LeafSystems of
    :data:`_CALLBACK_MODULES` is wrapped, for the duration of this call,
    before the Diagram of :func:`~simreg_drake.models.mighty_dynamic.mighty_dynamic_walk_config`
    is built, and timed with ``time.thread_time`` (this thread's CPU time,
    so another job on the machine does not count) over ``walk_s`` of the
    walk.  Each callback's time is its own: the callbacks of other systems
    it evaluates through its inputs are subtracted; what it calls of Drake
    (its ports' Evals, the plant's calls, the compiled kernels) is counted.
    Returns ``{system class: s per tick}``, ``ticks``, and ``ik_feedforward``
    (the IK's and the feed-forward's, together).  Only class and method
    names: the same function times the code before the compiled kernels.
    """
    import importlib
    import inspect
    import warnings

    from pydrake.systems.framework import LeafSystem

    from ..models.mighty_dynamic import build_mighty_dynamic_diagram, mighty_dynamic_walk_config, simulate_mighty_dynamic
    clock = time.thread_time
    own, stack, patched = {}, [], []

    def wrap(cls_name, f):
        def timed(*args, **kwargs):
            stack.append(0.0)
            t0 = clock()
            try:
                return f(*args, **kwargs)
            finally:
                dt = clock() - t0
                nested = stack.pop()
                own[cls_name] = own.get(cls_name, 0.0) + dt - nested
                if stack:
                    stack[-1] += dt
        return timed

    package = __name__.rsplit(".", 2)[0]
    for name in _CALLBACK_MODULES:
        module = importlib.import_module(f"{package}.{name}")
        for cls_name, cls in inspect.getmembers(module, inspect.isclass):
            if issubclass(cls, LeafSystem) and cls.__module__ == module.__name__:
                for attr, f in list(vars(cls).items()):
                    if callable(f) and (attr.startswith("_calc") or attr.startswith("_update")):
                        patched.append((cls, attr, f))
                        setattr(cls, attr, wrap(cls_name, f))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            walking = build_mighty_dynamic_diagram(mighty_dynamic_walk_config())
            own.clear()
            result = simulate_mighty_dynamic(walking, walk_s)
    finally:
        for cls, attr, f in patched:
            setattr(cls, attr, f)
    ticks = max(1.0, result.sim_time / walking.config.control_period_s)
    costs = {k: v / ticks for k, v in sorted(own.items(), key=lambda kv: -kv[1])}
    return {"per_tick": costs, "ticks": ticks,
            "ik_feedforward": costs.get("IkObserver", 0.0) + costs.get("InverseDynamicsFeedForward", 0.0),
            "python_total": sum(costs.values())}


# ----------------------------------------------------------------------------
# The table


@dataclass
class BenchRow:
    figure: str
    values: list
    unit: str
    scale: float = 1.0
    target: str = ""

    def cells(self):
        med, lo, hi = _spread(self.values)
        f = _fmt(self.scale)
        return [self.figure, f(med), f"{f(lo)} - {f(hi)}", self.unit, self.target]


def _fmt(scale):
    def f(v):
        v = v * scale
        if v >= 100:
            return f"{v:.0f}"
        if v >= 10:
            return f"{v:.1f}"
        return f"{v:.2f}" if v >= 1 else f"{v:.3f}"
    return f


def run_bench(repeats: int = 5, walk_duration_s: float = 10.0, scaling=(10.0, 20.0, 40.0),
              tick_iterations: int = 200, out=None, full_body=(3.0, 1.6), json_path=None) -> list:
    """Measures every figure of the module docstring and prints the table to ``out`` (stdout).

    ``full_body``: (standing, walking) simulated seconds of the full-body
    figures (15 s walking: the 20 steps and the stop), or None to leave them
    out.  ``json_path``: also write the figures there (:func:`bench_json`).
    """
    import platform
    out = out or sys.stdout
    started = _machine()
    cfg = WalkConfig(steps=6).validate()
    rows = []
    print(f"simreg-drake bench: pendulum walk, {repeats} repetition(s) per figure in this process; "
          f"median and min - max (Python {platform.python_version()}, drake "
          f"{_drake_version()}, {_cpus()} CPU(s))", file=out, flush=True)
    from ..models.pendulum import build_walking_diagram
    n_blocks = len(python_leaf_systems(build_walking_diagram(cfg, with_loggers=False).diagram))
    walks = time_walks(cfg, walk_duration_s, repeats, floor_blocks=n_blocks)
    d = f"{walk_duration_s:g} s"
    rows.append(BenchRow(f"walk {d}: Diagram, simulator loop alone", walks["loop"], "s"))
    rows.append(BenchRow(f"walk {d}: bare Python loop (the limit)", walks["bare"], "s"))
    rows.append(BenchRow("  ratio Diagram / bare loop", walks["ratio"], "x", target="<= 3"))
    rows.append(BenchRow(f"walk {d}: run_walk total (build + loop + logs)", walks["total"], "s"))
    rows.append(BenchRow(f"floor: {n_blocks} empty Python blocks at 1 kHz, {d}", walks["floor"], "s"))
    rows.append(BenchRow("  ratio Diagram / floor (each after the other)", walks["ratio_floor"], "x",
                         target="<= 1.5"))
    rows.append(BenchRow("  ratio floor / bare loop", [f / b for f, b in zip(walks["floor"], walks["bare"])], "x"))
    tick = controller_tick_cost(cfg, iterations=tick_iterations) if tick_iterations else None
    if tick:
        rows.append(BenchRow("controller tick, all states", tick["per_stop"], "us", 1e6, "<= 150 us"))
        for label in ("double", "left", "right"):
            vals = [v for v, p in zip(tick["per_stop"], tick["phases"]) if p == label]
            if vals:
                name = "double support" if label == "double" else f"single support ({label} pivot)"
                rows.append(BenchRow(f"  in {name}, {len(vals)} state(s)", vals, "us", 1e6))
    scale = time_scaling(scaling, repeats) if scaling else None
    if scale:
        for dur, walls in scale["walls"].items():
            rows.append(BenchRow(f"walking {dur:g} s (steps 1e6: never stops)", walls, "s"))
        for dur, walls in scale["walls"].items():
            rows.append(BenchRow(f"  per simulated second, {dur:g} s run", [w / dur for w in walls], "ms", 1e3))
    build = time_build(cfg, repeats)
    rows.append(BenchRow("diagram build (build_walking_diagram)", build["build"], "ms", 1e3))
    rows.append(BenchRow("simulator set-up (Simulator + Initialize)", build["setup"], "ms", 1e3))

    body = time_full_body(repeats, *full_body) if full_body else None
    if body:
        rows.append(BenchRow(f"full body (mighty-dynamic): standing {full_body[0]:g} s, real-time factor",
                             body["stand_rtf"], "x", target=">= 1"))
        rows.append(BenchRow(f"  walking, first {full_body[1]:g} s, real-time factor", body["walk_rtf"], "x",
                             target=">= 1"))
        rows.append(BenchRow(f"  walking {full_body[1]:g} s, wall time", body["walk_wall"], "s"))
        rows.append(BenchRow(f"  the plant alone {full_body[1]:g} s, wall time", body["walk_plant_wall"], "s"))
        rows.append(BenchRow("  ratio walking / plant alone (each after the other)", body["walk_over_plant"], "x",
                             target="<= 2.5"))
        rows.append(BenchRow("  the plant alone replaying the walk's inputs / standing",
                             body["replay_over_standing"], "x"))
        rows.append(BenchRow("  ratio walking / the plant replaying it", body["walk_over_replay"], "x"))
        rows.append(BenchRow("  MultibodyPlant alone standing, real-time factor", body["plant_rtf"], "x"))
        rows.append(BenchRow("  plant share of the standing run's wall time", body["plant_share"], "%", 100.0))
        rows.append(BenchRow("  the rest (Python systems, IK, sensors, loggers)",
                             [1.0 - v for v in body["plant_share"]], "%", 100.0))
        rows.append(BenchRow(f"  floor: plant alone + {body['floor_blocks']} empty Python blocks, real-time factor",
                             body["floor_rtf"], "x"))
        costs = [callback_costs(min(2.0, full_body[1])) for _ in range(repeats)]
        rows.append(BenchRow("  IK + feed-forward per tick (their callbacks' CPU time)",
                             [c["ik_feedforward"] for c in costs], "us", 1e6, "<= 300 us"))
        rows.append(BenchRow("  every Python system's callbacks per tick (CPU time)",
                             [c["python_total"] for c in costs], "us", 1e6))
        for name in costs[0]["per_tick"]:
            rows.append(BenchRow(f"    {name}", [c["per_tick"].get(name, 0.0) for c in costs], "us", 1e6))

    table = [["figure", "median", "min - max", "unit", "target"]] + [r.cells() for r in rows]
    widths = [max(len(row[i]) for row in table) for i in range(5)]
    for i, row in enumerate(table):
        print("  ".join(c.ljust(w) if j in (0, 3, 4) else c.rjust(w) for j, (c, w) in enumerate(zip(row, widths)))
              .rstrip(), file=out)
        if i == 0:
            print("  ".join("-" * w for w in widths), file=out)
    ev_d, ev_b = walks["events"]
    print(f"\nwalk: default config with steps 6; the Diagram is timed on Simulator.AdvanceTo alone (fixed-step "
          f"RK3, fall monitor, loggers); the bare loop (simreg_drake.experiments.bare_loop.bare_walk) runs the same "
          f"control law at the same 1 kHz tick in plain Python floats, integrating the pendulum and the foot filters "
          f"exactly; both logged the same signals and found {ev_d} / {ev_b} lift-offs and touchdowns.", file=out)
    print(f"floor: simreg_drake.experiments.bench.framework_floor, {n_blocks} Python LeafSystems (as many as the "
          f"walking Diagram has) that only read their input in a 1 kHz update, run after each walk: what one Python "
          f"LeafSystem per block costs before any arithmetic (no continuous state, no logger, no monitor).", file=out)
    if tick:
        print("controller tick: at each of the stops of the walk, caches invalidated, then "
              "EvalUniquePeriodicDiscreteUpdate of the regulator, the gait transition and the target hold "
              "(and so every output they read) plus the swing-foot and IP-observer outputs, minus the "
              "invalidation alone (see simreg_drake.experiments.bench.controller_tick_cost).", file=out)
    if scale:
        st = ", ".join(f"{d:g} s: {s[0]} steps{' FELL' if s[1] else ''}" for d, s in scale["steps"].items())
        print(f"scaling: steps = 1e6 so the robot walks the whole run ({st}).", file=out)
    if body:
        st = ", ".join(f"{n} steps{' FELL' if f else ''}" for n, f in body["walk_steps"])
        print("full body: simreg_drake.experiments.bench.time_full_body; the plant alone is the same MultibodyPlant "
              "(1 ms, SAP, 8 contact spheres, PD servos) standing with fixed desired joint states "
              f"(simreg_drake.experiments.bench.plant_alone), run after each walk for the same time; the replay "
              f"(simreg_drake.experiments.bench.plant_replay) is the plant alone fed the walk's recorded servo "
              f"targets and feed-forward, the walk's own physics; walks: {st}; "
              "callbacks: simreg_drake.experiments.bench.callback_costs (each system's own, thread CPU time).",
              file=out)
    if json_path is not None:
        doc = bench_json(rows, repeats, started, _machine())
        with open(json_path, "w") as f:
            json.dump(doc, f, indent=2)
        print(f"wrote {json_path}", file=out)
    return rows


def bench_json(rows, repeats: int, machine_before: dict, machine_after: dict) -> dict:
    """The document ``bench --json`` writes: the commit, the machine, and every figure's values.

    Each figure: its name, its unit and target as printed, its values (one
    per repetition or state, in that unit), their median, min and max.
    """
    figures = []
    for r in rows:
        vals = [v * r.scale for v in r.values]
        med, lo, hi = _spread(vals)
        figures.append({"figure": r.figure.strip(), "unit": r.unit, "target": r.target, "values": vals,
                        "median": med, "min": lo, "max": hi})
    machine = {k: v for k, v in machine_before.items() if k not in ("loadavg", "time")}
    machine["loadavg_before"] = machine_before["loadavg"]
    machine["loadavg_after"] = machine_after["loadavg"]
    return {"date": machine_before["time"], "commit": _commit(), "repeats": repeats, "machine": machine,
            "figures": figures}


def _machine() -> dict:
    import platform
    model = ""
    try:
        with open("/proc/cpuinfo") as f:
            model = next((ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")), "")
    except OSError:
        pass
    try:
        load = list(os.getloadavg())
    except OSError:
        load = []
    try:
        from importlib.metadata import version
        numba_version = version("numba")
    except Exception:  # noqa: BLE001 -- reported as unknown
        numba_version = "?"
    return {"time": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "cpus": _cpus(), "cpu_model": model,
            "platform": platform.platform(), "python": platform.python_version(), "drake": _drake_version(),
            "numba": numba_version, "loadavg": load}


def _commit() -> dict:
    """The git commit of the package's checkout (``revision``, ``dirty``), or empty strings outside one."""
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        rev = subprocess.run(["git", "-C", here, "rev-parse", "HEAD"], capture_output=True, text=True, timeout=10)
        status = subprocess.run(["git", "-C", here, "status", "--porcelain", "--untracked-files=no"],
                                capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return {"revision": "", "dirty": None}
    if rev.returncode != 0:
        return {"revision": "", "dirty": None}
    return {"revision": rev.stdout.strip(), "dirty": bool(status.stdout.strip())}


def _cpus():
    import os
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def _drake_version():
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version("drake")
    except PackageNotFoundError:
        return "?"
