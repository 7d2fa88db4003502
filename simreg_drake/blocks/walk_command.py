"""Sources for the controller's ``walk_command`` input: a schedule of commands in time, a constant goal."""

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import AbstractParameterIndex, BasicVector, LeafSystem, NumericParameterIndex

from ..core.command import WALK_COMMAND_SIZE, WalkCommand, command_at, command_schedule
from ..errors import ConfigError


class CommandSchedule(LeafSystem):
    """The ``--command`` list as a function of time: a piecewise-constant :class:`WalkCommand`.

    Output ``walk_command`` (:data:`~simreg_drake.core.command.WALK_COMMAND_SIZE`
    floats, a :class:`~simreg_drake.core.command.WalkCommand`: mode, vx and
    vy in m/s in the robot's heading frame, wz in rad/s, goal x, y in m and
    yaw in rad, stop) = :func:`~simreg_drake.core.command.command_at`
    (schedule, t): the command of the last entry whose time has come,
    standing before the first.  A pure function of the Context's time and of
    its abstract parameter, the schedule (a tuple of
    :class:`~simreg_drake.core.command.TimedCommand`, validated and sorted;
    default: ``schedule`` given to the constructor), so one built Diagram
    runs any schedule: :meth:`set_schedule` per trial.  No state, no events.

    .. pydrake_system::

        name: CommandSchedule
        output_ports:
        - walk_command
    """

    def __init__(self, schedule=()):
        super().__init__()
        self._schedule_index = self.DeclareAbstractParameter(AbstractValue.Make(command_schedule(schedule)))
        prereq = {self.time_ticket(), self.abstract_parameter_ticket(AbstractParameterIndex(self._schedule_index))}
        self.walk_command_output = self.DeclareVectorOutputPort(
            "walk_command", WALK_COMMAND_SIZE, self._calc_walk_command, prerequisites_of_calc=prereq)

    def schedule(self, context) -> tuple:
        """The schedule of this context (sorted :class:`TimedCommand` s)."""
        return context.get_abstract_parameter(self._schedule_index).get_value()

    def set_schedule(self, context, schedule) -> None:
        """Replaces the schedule of this context (validated and sorted)."""
        context.get_mutable_abstract_parameter(self._schedule_index).set_value(command_schedule(schedule))

    def _calc_walk_command(self, context, output):
        output.SetFromVector(command_at(self.schedule(context), context.get_time()))


class GoalCommand(LeafSystem):
    """A constant goal pose on ``walk_command``: walk to (x, y) in m and face ``yaw`` (rad), world frame.

    The command vector (a :class:`~simreg_drake.core.command.WalkCommand`
    in goal mode) is a numeric parameter of the Context (default: the
    constructor's goal), so a trial changes it with :meth:`set_goal`.
    ``x_m``, ``y_m`` and ``yaw_rad`` must be finite.

    .. pydrake_system::

        name: GoalCommand
        output_ports:
        - walk_command
    """

    def __init__(self, x_m: float, y_m: float, yaw_rad: float = 0.0):
        super().__init__()
        self._param_index = self.DeclareNumericParameter(BasicVector(list(self._goal(x_m, y_m, yaw_rad))))
        self.walk_command_output = self.DeclareVectorOutputPort(
            "walk_command", WALK_COMMAND_SIZE, self._calc_walk_command,
            prerequisites_of_calc={self.numeric_parameter_ticket(NumericParameterIndex(self._param_index))})

    @staticmethod
    def _goal(x_m, y_m, yaw_rad) -> WalkCommand:
        try:
            return WalkCommand.goal(x_m, y_m, yaw_rad).validate("goal")
        except (TypeError, ValueError) as e:
            if isinstance(e, ConfigError):
                raise
            raise ConfigError(f"goal: x_m, y_m, yaw_rad must be finite numbers, got {(x_m, y_m, yaw_rad)!r}") from None

    def goal(self, context) -> WalkCommand:
        """The goal command of this context."""
        return WalkCommand(*context.get_numeric_parameter(self._param_index).get_value().tolist())

    def set_goal(self, context, x_m: float, y_m: float, yaw_rad: float = 0.0) -> None:
        """Replaces the goal of this context (m, m, rad; world frame)."""
        context.get_mutable_numeric_parameter(self._param_index).SetFromVector(self._goal(x_m, y_m, yaw_rad))

    def _calc_walk_command(self, context, output):
        output.SetFromVector(context.get_numeric_parameter(self._param_index).get_value())
