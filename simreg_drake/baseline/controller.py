"""The time-slaved baseline controller (``--controller zmp-preview``) wired like the simulated regulator.

:func:`add_zmp_preview_controller` is the counterpart of
:func:`simreg_drake.models.controller.add_walking_controller`: the same
inputs (a measured COM state, a plant's ZMP input) and the same downstream
blocks (the project's ZmpSaturator and IP observer), so a plant that takes
the simulated regulator takes the baseline too.
"""

from pydrake.systems.framework import DiagramBuilder

from ..blocks.ip_observer import IpObserver, connect_desired_zmp
from ..blocks.zmp_saturator import ZmpSaturator
from ..config import WalkConfig
from .schedule import FootstepSchedule, ScheduledGait
from .zmp_preview import DEFAULT_COMDD_WEIGHT, DEFAULT_ZMP_WEIGHT, ZmpPreviewController

#: The simulated regulator's log names (same sizes) from the baseline's blocks, as (log name, system
#: name, port name): ``reference_com`` is the plan's nominal COM and ``simulated_zmp`` the unbounded
#: ZMP command.
ZMP_PREVIEW_LOGGED_PORTS = (
    ("reference_com", "zmp_preview", "nominal_com"),
    ("com_state", "plant", "com_state"),
    ("simulated_zmp", "zmp_preview", "zmp_command"),
    ("desired_zmp", "zmp_saturator", "desired_zmp"),
    ("foot_targets", "scheduled_gait", "foot_targets"),
    ("foot_positions", "scheduled_gait", "foot_positions"),
    ("gait_state", "scheduled_gait", "gait_state"),
    ("support", "scheduled_gait", "support"),
    ("desired_com_state", "ip_observer", "desired_com_state"),
)


def add_zmp_preview_controller(builder: DiagramBuilder, config: WalkConfig, schedule: FootstepSchedule,
                               horizon_s: float, com_state_port, zmp_input_port, observer_zmp_offset_port=None,
                               zmp_weight: float = DEFAULT_ZMP_WEIGHT,
                               comdd_weight: float = DEFAULT_COMDD_WEIGHT) -> dict:
    """Adds the baseline's blocks and wires them to a plant's ports (as ``add_walking_controller`` does).

    Systems: ``scheduled_gait`` (:class:`~simreg_drake.baseline.schedule.ScheduledGait`),
    ``zmp_preview`` (:class:`~simreg_drake.baseline.zmp_preview.ZmpPreviewController`,
    planned over ``horizon_s`` s), ``zmp_saturator`` (the command moved into
    the scheduled support) and ``ip_observer`` (driven by the desired ZMP,
    plus ``observer_zmp_offset_port`` through an Adder ``observer_zmp`` if
    given).  ``config`` is a validated configuration; the schedule's steps
    must lie within its step bounds (the same legs as the simulated
    regulator's: SimregError otherwise).  Returns them by name.
    """
    s = {}
    c = config
    schedule.check_step_bounds(c.step_bounds)
    gait = s["scheduled_gait"] = builder.AddNamedSystem("scheduled_gait", ScheduledGait(
        schedule, swing_height_m=c.swing_height_m, profile=c.swing_profile, period_s=c.control_period_s))
    preview = s["zmp_preview"] = builder.AddNamedSystem("zmp_preview", ZmpPreviewController(
        schedule, horizon_s, com_height_m=c.com_height_m, gravity_mps2=c.gravity_mps2, sole=c.sole,
        initial_com_m=c.initial_com_m, period_s=c.control_period_s, zmp_weight=zmp_weight,
        comdd_weight=comdd_weight))
    sat = s["zmp_saturator"] = builder.AddNamedSystem("zmp_saturator", ZmpSaturator(c.sole))
    obs = s["ip_observer"] = builder.AddNamedSystem("ip_observer", IpObserver(
        gravity_mps2=c.gravity_mps2, com_height_m=c.com_height_m,
        observer_bandwidth_radps=c.observer_bandwidth_radps, initial_com_m=c.initial_com_m))
    builder.Connect(com_state_port, preview.com_state_input)
    builder.Connect(com_state_port, obs.com_state_input)
    builder.Connect(preview.zmp_command_output, sat.simulated_zmp_input)
    builder.Connect(gait.support_output, sat.support_input)
    adder = connect_desired_zmp(builder, obs, sat.desired_zmp_output, observer_zmp_offset_port)
    if adder is not None:
        s["observer_zmp"] = adder
    if zmp_input_port is not None:
        builder.Connect(sat.desired_zmp_output, zmp_input_port)
    return s
