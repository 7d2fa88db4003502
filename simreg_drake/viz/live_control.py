"""The live control panel of ``walk --meshcat --interactive``: Meshcat sliders, buttons, keys and a gamepad."""

from __future__ import annotations

import math

from pydrake.common.value import AbstractValue
from pydrake.geometry import Meshcat
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from ..core.command import WALK_COMMAND_SIZE, WalkCommand
from ..core.push import Push, push_force_at
from ..errors import ConfigError

PUSH_BUTTONS = (("push_forward", "push forward", "KeyI", 0.0), ("push_backward", "push backward", "KeyK", 180.0),
                ("push_left", "push left", "KeyJ", 90.0), ("push_right", "push right", "KeyL", 270.0))
"""(key, button label, keyboard code, direction in deg from the heading toward its left) of the push buttons."""
STOP_BUTTON = ("stop", "stop", "Space")
GO_BUTTON = ("go", "go to goal", "KeyG")
BUTTONS = tuple(b[:3] for b in PUSH_BUTTONS) + (STOP_BUTTON, GO_BUTTON)
"""(key, label, keyboard code) of every button, in the order of the ``clicks`` state."""
VELOCITY_SLIDERS = (("vx", "walk vx [m/s]", "KeyS", "KeyW"), ("vy", "walk vy [m/s]", "KeyD", "KeyA"),
                    ("wz", "walk wz [deg/s]", "KeyE", "KeyQ"))
"""(key, slider label, decrement key, increment key) of the velocity sliders (W/S, A/D, Q/E)."""
GOAL_SLIDERS = (("goal_x", "goal x [m]"), ("goal_y", "goal y [m]"), ("goal_yaw", "goal yaw [deg]"))

GAMEPAD_BUTTONS = {"go": 0, "stop": 1, "push_forward": 12, "push_backward": 13, "push_left": 14, "push_right": 15}
"""Buttons of the W3C standard gamepad mapping: A go to goal, B stop, the d-pad pushes."""
GAMEPAD_AXES = {"vx": (1, -1.0), "vy": (0, -1.0), "wz": (2, -1.0)}
"""(axis, sign) of the standard mapping: left stick up = forward, left = leftward; right stick left = turn left."""
_N_PAD = 1 + max(GAMEPAD_BUTTONS.values())


class LiveControlPanel(LeafSystem):
    """Walk commands and pushes from a Meshcat panel, its keyboard keys and the browser's gamepad.

    The constructor adds to ``meshcat`` (the caller's; its labels prefixed
    by ``label_prefix``):

    * sliders ``walk vx [m/s]`` (keys W / S), ``walk vy [m/s]`` (A / D) and
      ``walk wz [deg/s]`` (Q / E), within +-``max_vx_mps``, +-``max_vy_mps``
      and +-``max_wz_degps``;
    * sliders ``goal x [m]``, ``goal y [m]`` (+-``goal_range_m``) and ``goal yaw
      [deg]`` (+-180) and a button ``go to goal`` (key G);
    * buttons ``push forward`` / ``push backward`` / ``push left`` /
      ``push right`` (keys I / K / J / L) and ``stop`` (space).

    A periodic unrestricted update every ``update_period_s`` reads them
    (``GetSliderValue``, ``GetButtonClicks``, ``GetGamepad``) into the
    Context's state:

    * a velocity slider moved: velocity mode with the sliders' values;
    * ``go to goal``: goal mode at the goal sliders' pose (yaw in rad);
    * ``stop``: the velocity sliders set to 0 (``SetSliderValue``), the
      stand command;
    * each click of a push button: a :class:`~simreg_drake.core.push.Push`
      of ``push_impulse_ns`` (N s) over ``push_duration_s`` from the time of
      the update that sees it, in the button's direction relative to the
      optional ``heading`` input (rad; unconnected: the world's +x);
    * a gamepad (W3C standard mapping, when the browser reports one):
      while a stick is out of ``deadzone`` (a fraction of its travel) it
      commands the velocity (left stick forward / leftward, right stick
      yaw; the sliders follow it), and once released stops; A is ``go to
      goal``, B ``stop``, the d-pad pushes.

    Outputs: ``walk_command`` (a :class:`~simreg_drake.core.command.WalkCommand`,
    :data:`~simreg_drake.core.command.WALK_COMMAND_SIZE` floats, from the
    state), ``pushes`` (the tuple of the pushes requested so far, abstract;
    for the ``requested_pushes`` input of :class:`~simreg_drake.plants.push.PushForce` and
    :class:`~simreg_drake.plants.push.PushSpatialForce`) and
    ``external_force`` (N, world x/y: their sum at the Context's time).

    State (all in the Context): the command, the click counts seen, the
    velocity sliders' values seen, the gamepad's buttons seen and whether
    its sticks were out of the dead zone (discrete), the pushes (abstract).
    Meshcat calls must come from the thread that created the Meshcat (the
    simulation's).

    .. pydrake_system::

        name: LiveControlPanel
        input_ports:
        - heading (optional)
        output_ports:
        - walk_command
        - pushes
        - external_force
    """

    def __init__(self, meshcat: Meshcat, *, max_vx_mps: float = 0.3, max_vy_mps: float = 0.1,
                 max_wz_degps: float = 45.0, goal_range_m: float = 2.0, push_impulse_ns: float = 1.0,
                 push_duration_s: float = 0.1, update_period_s: float = 0.05, deadzone: float = 0.15,
                 label_prefix: str = ""):
        super().__init__()
        if meshcat is None:
            raise ConfigError("LiveControlPanel needs a pydrake.geometry.Meshcat")
        for name, v in (("max_vx_mps", max_vx_mps), ("max_vy_mps", max_vy_mps), ("max_wz_degps", max_wz_degps),
                        ("goal_range_m", goal_range_m), ("push_duration_s", push_duration_s),
                        ("update_period_s", update_period_s)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ConfigError(f"{name}: must be > 0, got {v!r}")
        if not (isinstance(push_impulse_ns, (int, float)) and math.isfinite(push_impulse_ns) and push_impulse_ns >= 0):
            raise ConfigError(f"push_impulse_ns: must be >= 0 N s, got {push_impulse_ns!r}")
        if not (isinstance(deadzone, (int, float)) and 0.0 <= deadzone < 1.0):
            raise ConfigError(f"deadzone: must be in [0, 1), got {deadzone!r}")
        Push.from_impulse(0.0, push_impulse_ns, 0.0, push_duration_s)  # the push must be valid (ConfigError)
        self._meshcat = meshcat
        self._limits = {"vx": float(max_vx_mps), "vy": float(max_vy_mps), "wz": float(max_wz_degps)}
        self._impulse, self._duration = float(push_impulse_ns), float(push_duration_s)
        self._deadzone = float(deadzone)
        self.labels = {key: f"{label_prefix}{label}" for key, label, *_ in VELOCITY_SLIDERS + GOAL_SLIDERS}
        self.labels.update({key: f"{label_prefix}{label}" for key, label, _ in BUTTONS})
        """Meshcat label of each control by key (``vx``, ``goal_x``, ``push_left``, ``stop``, ``go``, ...)."""
        steps = {"vx": 0.01, "vy": 0.01, "wz": 1.0}
        for key, _, dec, inc in VELOCITY_SLIDERS:
            lim = self._limits[key]
            meshcat.AddSlider(self.labels[key], -lim, lim, steps[key], 0.0, dec, inc)
        meshcat.AddSlider(self.labels["goal_x"], -goal_range_m, goal_range_m, 0.01, 0.0)
        meshcat.AddSlider(self.labels["goal_y"], -goal_range_m, goal_range_m, 0.01, 0.0)
        meshcat.AddSlider(self.labels["goal_yaw"], -180.0, 180.0, 1.0, 0.0)
        for key, _, code in BUTTONS:
            meshcat.AddButton(self.labels[key], code)

        self.heading_input = self.DeclareVectorInputPort("heading", 1)
        self._command_index = self.DeclareDiscreteState(BasicVector(list(WalkCommand.stand())))
        self._clicks_index = self.DeclareDiscreteState(len(BUTTONS))
        self._sliders_index = self.DeclareDiscreteState(len(VELOCITY_SLIDERS))
        self._pad_index = self.DeclareDiscreteState(1 + _N_PAD)
        self._pushes_index = self.DeclareAbstractState(AbstractValue.Make(()))
        self.walk_command_output = self.DeclareStateOutputPort("walk_command", self._command_index)
        self.pushes_output = self.DeclareStateOutputPort("pushes", self._pushes_index)
        self.external_force_output = self.DeclareVectorOutputPort(
            "external_force", 2, self._calc_external_force,
            prerequisites_of_calc={self.time_ticket(), self.abstract_state_ticket(self._pushes_index)})
        self.DeclarePeriodicUnrestrictedUpdateEvent(update_period_s, 0.0, self._update)
        assert self.walk_command_output.size() == WALK_COMMAND_SIZE

    # ---------------------------------------------------------------- access
    def command(self, context) -> WalkCommand:
        """The command in this context's state."""
        return WalkCommand(*context.get_discrete_state(self._command_index).get_value().tolist())

    def pushes(self, context) -> tuple:
        """The pushes requested so far in this context."""
        return context.get_abstract_state(self._pushes_index).get_value()

    def delete(self) -> None:
        """Removes the panel's sliders and buttons from the Meshcat."""
        for key, *_ in VELOCITY_SLIDERS + GOAL_SLIDERS:
            self._meshcat.DeleteSlider(self.labels[key])
        for key, *_ in BUTTONS:
            self._meshcat.DeleteButton(self.labels[key])

    def _calc_external_force(self, context, output):
        output.SetFromVector(push_force_at(self.pushes(context), context.get_time()))

    # ---------------------------------------------------------------- update
    def _gamepad(self, pad_state):
        """(sticks (vx, vy, wz in m/s, m/s, deg/s) or None, buttons pressed since the last update, state)."""
        pad = self._meshcat.GetGamepad()
        was_active, old_buttons = pad_state[0] > 0.5, pad_state[1:]
        if pad.index is None:
            return None, set(), pad_state
        buttons = [float(v) for v in list(pad.button_values)[:_N_PAD]]
        buttons += [0.0] * (_N_PAD - len(buttons))
        pressed = {key for key, i in GAMEPAD_BUTTONS.items() if buttons[i] > 0.5 and not old_buttons[i] > 0.5}
        axes = list(pad.axes)
        sticks = {}
        for key, (i, sign) in GAMEPAD_AXES.items():
            a = sign * float(axes[i]) if i < len(axes) and math.isfinite(axes[i]) else 0.0
            sticks[key] = 0.0 if abs(a) < self._deadzone else max(-1.0, min(1.0, a)) * self._limits[key]
        active = any(v != 0.0 for v in sticks.values())
        out = (sticks["vx"], sticks["vy"], sticks["wz"]) if active or was_active else None
        return out, pressed, [1.0 if active else 0.0] + buttons

    def _update(self, context, state):
        m, L = self._meshcat, self.labels
        t = context.get_time()
        command = self.command(context)
        old_clicks = context.get_discrete_state(self._clicks_index).get_value().tolist()
        clicks = [float(m.GetButtonClicks(L[key])) for key, *_ in BUTTONS]
        new = {key: max(0, int(round(c - o))) for (key, *_), c, o in zip(BUTTONS, clicks, old_clicks)}
        seen = context.get_discrete_state(self._sliders_index).get_value().tolist()
        sliders = [m.GetSliderValue(L[key]) for key, *_ in VELOCITY_SLIDERS]
        sticks, pad_pressed, pad_state = self._gamepad(
            context.get_discrete_state(self._pad_index).get_value().tolist())
        for key in pad_pressed:
            new[key] = new.get(key, 0) + 1

        heading = 0.0
        if self.heading_input.HasValue(context):
            heading = math.degrees(float(self.heading_input.Eval(context)[0]))
        pushes = list(self.pushes(context))
        if self._impulse > 0.0:
            for key, _, _, direction in PUSH_BUTTONS:
                pushes.extend(Push.from_impulse(t, self._impulse, direction + heading, self._duration)
                              for _ in range(new[key]))

        if new["stop"]:
            for key, *_ in VELOCITY_SLIDERS:
                m.SetSliderValue(L[key], 0.0)
            sliders = [m.GetSliderValue(L[key]) for key, *_ in VELOCITY_SLIDERS]
            command = WalkCommand.stand()
        elif new["go"]:
            command = WalkCommand.goal(m.GetSliderValue(L["goal_x"]), m.GetSliderValue(L["goal_y"]),
                                       math.radians(m.GetSliderValue(L["goal_yaw"])))
        elif sticks is not None:
            for (key, *_), v in zip(VELOCITY_SLIDERS, sticks):
                m.SetSliderValue(L[key], v)
            sliders = [m.GetSliderValue(L[key]) for key, *_ in VELOCITY_SLIDERS]
            command = WalkCommand.velocity(sliders[0], sliders[1], math.radians(sliders[2]))
        elif sliders != seen:
            command = WalkCommand.velocity(sliders[0], sliders[1], math.radians(sliders[2]))

        state.get_mutable_discrete_state(self._command_index).SetFromVector(list(command))
        state.get_mutable_discrete_state(self._clicks_index).SetFromVector(clicks)
        state.get_mutable_discrete_state(self._sliders_index).SetFromVector(sliders)
        state.get_mutable_discrete_state(self._pad_index).SetFromVector(pad_state)
        state.get_mutable_abstract_state(self._pushes_index).set_value(tuple(pushes))
        return EventStatus.Succeeded()
