"""simreg_drake.viz.live_control: the live panel driven through Meshcat (its API and the browser's websocket messages)."""

import itertools
import math
import time

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from simreg_drake.plants.push import PushSpatialForce
from simreg_drake.config import WalkConfig
from simreg_drake.core.command import StepLimits, WalkCommand, plan_step
from simreg_drake.core.heading import Pose2
from simreg_drake.errors import ConfigError
from simreg_drake.viz.live_control import BUTTONS, GAMEPAD_BUTTONS, LiveControlPanel
from simreg_drake.viz.recording import make_meshcat
from tests.helpers.meshcat_ws import click_button, send_gamepad, set_slider_from_browser
from tests.helpers.systems import ports

PERIOD = 0.05
_prefixes = (f"t{i} " for i in itertools.count())


@pytest.fixture(scope="module")
def meshcat():
    return make_meshcat()


@pytest.fixture
def panel(meshcat):
    p = LiveControlPanel(meshcat, update_period_s=PERIOD, label_prefix=next(_prefixes))
    yield p
    p.delete()


def _sim(system):
    sim = Simulator(system)
    sim.Initialize()
    return sim


def _tick(sim, n=1):
    """Advances past n more updates (each at a multiple of PERIOD)."""
    t = sim.get_context().get_time()
    sim.AdvanceTo(round(t / PERIOD + n) * PERIOD + 1e-6)


def test_ports_and_controls(meshcat, panel):
    """The panel reads heading (1) and outputs walk_command (8), pushes, external_force (2); its controls exist."""
    ins, outs = ports(panel)
    assert ins == [("heading", 1)]
    assert [n for n, _ in outs] == ["walk_command", "pushes", "external_force"]
    assert outs[0][1] == 8 and outs[2][1] == 2
    for key in ("vx", "vy", "wz", "goal_x", "goal_y", "goal_yaw"):
        assert panel.labels[key] in meshcat.GetSliderNames()
    for key, *_ in BUTTONS:
        assert meshcat.GetButtonClicks(panel.labels[key]) == 0


def test_constructor_refuses_bad_arguments(meshcat):
    """No Meshcat, a non-positive limit or period, or a dead zone outside [0, 1) is refused, naming it."""
    with pytest.raises(ConfigError, match="Meshcat"):
        LiveControlPanel(None)
    with pytest.raises(ConfigError, match=r"^max_vx_mps"):
        LiveControlPanel(meshcat, max_vx_mps=0.0, label_prefix="bad ")
    with pytest.raises(ConfigError, match=r"^update_period_s"):
        LiveControlPanel(meshcat, update_period_s=-1.0, label_prefix="bad ")
    with pytest.raises(ConfigError, match=r"^deadzone"):
        LiveControlPanel(meshcat, deadzone=1.0, label_prefix="bad ")


def test_starts_standing(panel):
    """Before any input the command is the stand command and no push is requested."""
    sim = _sim(panel)
    _tick(sim)
    ctx = sim.get_context()
    assert panel.command(ctx) == WalkCommand.stand()
    assert panel.pushes(ctx) == ()
    assert panel.external_force_output.Eval(ctx) == pytest.approx([0.0, 0.0])


def test_sliders_set_the_velocity_command(meshcat, panel):
    """Moving the velocity sliders gives a velocity command of their values (wz read in deg/s, output in rad/s)."""
    sim = _sim(panel)
    meshcat.SetSliderValue(panel.labels["vx"], 0.2)
    meshcat.SetSliderValue(panel.labels["wz"], 30.0)
    _tick(sim)
    c = WalkCommand(*panel.walk_command_output.Eval(sim.get_context()))
    assert c == pytest.approx(WalkCommand.velocity(0.2, 0.0, math.radians(30.0)))
    assert not c.is_stop


def test_a_slider_moved_in_the_browser_sets_the_command(meshcat, panel):
    """A slider message from the browser (websocket) reaches the command."""
    sim = _sim(panel)
    set_slider_from_browser(meshcat, panel.labels["vy"], 0.05)
    _tick(sim)
    assert panel.command(sim.get_context()) == pytest.approx(WalkCommand.velocity(0.0, 0.05, 0.0))


def test_the_commanded_step_goes_the_commanded_way(meshcat, panel):
    """The panel's command, planned from the paper's initial stance, steps forward, leftward or turns as commanded."""
    cfg = WalkConfig().validate()
    limits = StepLimits.for_walk(cfg.stride_m, cfg.foot_y_m).validate(cfg.sole)
    left, right = Pose2(0.0, cfg.foot_y_m, 0.0), Pose2(0.0, -cfg.foot_y_m, 0.0)
    sim = _sim(panel)
    meshcat.SetSliderValue(panel.labels["vx"], 0.25)
    _tick(sim)
    plan = plan_step(left, right, False, panel.command(sim.get_context()), 0.4, limits, cfg.sole)
    assert plan.step == 1.0 and plan.landing_u_m == pytest.approx(0.1) and plan.stride_u_m == pytest.approx(0.1)
    meshcat.SetSliderValue(panel.labels["vx"], 0.0)
    meshcat.SetSliderValue(panel.labels["vy"], 0.05)
    _tick(sim)
    plan = plan_step(right, left, True, panel.command(sim.get_context()), 0.4, limits, cfg.sole)
    assert plan.landing_w_m > limits.stance_width_m and plan.stride_w_m > 0.0
    meshcat.SetSliderValue(panel.labels["vy"], 0.0)
    meshcat.SetSliderValue(panel.labels["wz"], 20.0)
    _tick(sim)
    plan = plan_step(right, left, True, panel.command(sim.get_context()), 0.4, limits, cfg.sole)
    assert plan.landing_yaw_rad == pytest.approx(math.radians(8.0))


def test_a_push_button_press_requests_a_push(meshcat, panel):
    """A click of 'push left' (websocket) becomes a 1 N s push of 0.1 s to +y from the update that sees it."""
    sim = _sim(panel)
    _tick(sim, 2)
    click_button(meshcat, panel.labels["push_left"])
    t_press = sim.get_context().get_time()
    _tick(sim)
    ctx = sim.get_context()
    (push,) = panel.pushes(ctx)
    assert push.t_s == pytest.approx(math.ceil(t_press / PERIOD) * PERIOD)
    assert (push.fx_n, push.fy_n, push.duration_s) == pytest.approx((0.0, 10.0, 0.1), abs=1e-12)
    assert panel.command(ctx) == WalkCommand.stand()
    ctx.SetTime(push.t_s + 0.05)
    assert panel.external_force_output.Eval(ctx) == pytest.approx([0.0, 10.0], abs=1e-12)
    ctx.SetTime(push.t_s + 0.15)
    assert panel.external_force_output.Eval(ctx) == pytest.approx([0.0, 0.0])


def test_pushes_turn_with_the_heading_and_reach_the_plant_port(meshcat):
    """With the heading input at 90 deg, 'push forward' pushes to +y; a PushSpatialForce's requested_pushes adds it."""
    builder = DiagramBuilder()
    panel = builder.AddSystem(LiveControlPanel(meshcat, update_period_s=PERIOD, label_prefix="heading "))
    heading = builder.AddSystem(ConstantVectorSource([math.pi / 2]))
    force = builder.AddSystem(PushSpatialForce(body_index=None))
    builder.Connect(heading.get_output_port(), panel.heading_input)
    builder.Connect(panel.pushes_output, force.requested_pushes_input)
    diagram = builder.Build()
    try:
        sim = _sim(diagram)
        click_button(meshcat, panel.labels["push_forward"])
        _tick(sim)
        ctx = sim.get_context()
        (push,) = panel.pushes(diagram.GetSubsystemContext(panel, ctx))
        assert (push.fx_n, push.fy_n) == pytest.approx((0.0, 10.0), abs=1e-12)
        ctx.SetTime(push.t_s + 0.01)
        assert force.external_force_output.Eval(diagram.GetSubsystemContext(force, ctx)) == pytest.approx(
            [0.0, 10.0], abs=1e-12)
    finally:
        panel.delete()


def test_stop_button_zeroes_the_sliders_and_stands(meshcat, panel):
    """After walking, 'stop' (websocket) sets the velocity sliders to 0 and the command to stand."""
    sim = _sim(panel)
    meshcat.SetSliderValue(panel.labels["vx"], 0.2)
    _tick(sim)
    assert not panel.command(sim.get_context()).is_stop
    click_button(meshcat, panel.labels["stop"])
    _tick(sim)
    assert panel.command(sim.get_context()) == WalkCommand.stand()
    assert meshcat.GetSliderValue(panel.labels["vx"]) == 0.0


def test_go_button_sends_the_goal_of_the_goal_sliders(meshcat, panel):
    """'go to goal' gives goal mode at the goal sliders (yaw in rad); a velocity slider moved afterwards takes over."""
    sim = _sim(panel)
    meshcat.SetSliderValue(panel.labels["goal_x"], 0.6)
    meshcat.SetSliderValue(panel.labels["goal_y"], -0.4)
    meshcat.SetSliderValue(panel.labels["goal_yaw"], 90.0)
    _tick(sim)
    assert panel.command(sim.get_context()).is_stop  # the goal sliders alone send nothing
    click_button(meshcat, panel.labels["go"])
    _tick(sim)
    assert panel.command(sim.get_context()) == pytest.approx(WalkCommand.goal(0.6, -0.4, math.pi / 2))
    meshcat.SetSliderValue(panel.labels["vx"], 0.1)
    _tick(sim)
    assert panel.command(sim.get_context()) == pytest.approx(WalkCommand.velocity(0.1))


def test_gamepad_sticks_command_and_release_stops(meshcat, panel):
    """A gamepad's left stick up commands forward (sliders follow); released, it stops; its d-pad pushes."""
    sim = _sim(panel)
    buttons = [0.0] * 16
    send_gamepad(meshcat, 0, buttons, [0.0, -0.5, 0.0, 0.0])
    _tick(sim)
    assert panel.command(sim.get_context()) == pytest.approx(WalkCommand.velocity(0.15))
    assert meshcat.GetSliderValue(panel.labels["vx"]) == pytest.approx(0.15)
    send_gamepad(meshcat, 0, buttons, [0.05, 0.0, 0.0, 0.0])  # inside the dead zone
    _tick(sim)
    assert panel.command(sim.get_context()) == WalkCommand.stand()
    pressed = list(buttons)
    pressed[GAMEPAD_BUTTONS["push_right"]] = 1.0
    send_gamepad(meshcat, 0, pressed, [0.0, 0.0, 0.0, 0.0])
    _tick(sim, 2)  # held over two updates: one push
    (push,) = panel.pushes(sim.get_context())
    assert (push.fx_n, push.fy_n) == pytest.approx((0.0, -10.0), abs=1e-12)
    send_gamepad(meshcat, 0, buttons, [0.0, 0.0, 0.0, 0.0])
    _tick(sim)
    assert len(panel.pushes(sim.get_context())) == 1


def test_state_lives_in_the_context(meshcat, panel):
    """Two contexts of one panel keep their own commands and pushes (nothing is kept in the system)."""
    sim = _sim(panel)
    meshcat.SetSliderValue(panel.labels["vx"], 0.2)
    _tick(sim)
    fresh = panel.CreateDefaultContext()
    assert panel.command(fresh) == WalkCommand.stand() and panel.pushes(fresh) == ()
    assert np.asarray(panel.walk_command_output.Eval(sim.get_context()))[1] == pytest.approx(0.2)


_CENTRE_OF = """(() => {{ const el = [...document.querySelectorAll({selector})].find(e => e.textContent.trim() === {text!r});
  if (!el) return null; const r = el.getBoundingClientRect(); return [r.x + r.width / 2, r.y + r.height / 2]; }})()"""
SLIDER_BLUE = (47, 161, 214)
"""dat.gui's slider bar colour (#2fa1d6), the controls panel of the Meshcat page."""


@pytest.mark.slow
def test_the_panel_in_a_browser(tmp_path):
    """In headless Chromium the live page shows the panel; a mouse click on 'push left' and the keys I and W reach it."""
    from PIL import Image

    from tests.helpers.devtools import Browser

    meshcat = make_meshcat()
    panel = LiveControlPanel(meshcat, update_period_s=PERIOD)
    sim = _sim(panel)
    with Browser(tmp_path / "profile") as browser:
        browser.open(meshcat.web_url())
        browser.wait_for("document.querySelectorAll('li.function').length >= 6")
        browser.click_at(*browser.wait_for(_CENTRE_OF.format(selector="'.close-button'", text="Open Controls")))
        browser.click_at(*browser.wait_for(_CENTRE_OF.format(selector="'li.function'", text=panel.labels["push_left"])))
        browser.press_key("KeyI", "i", 73)
        browser.press_key("KeyW", "w", 87)
        deadline = time.monotonic() + 30.0  # the page's messages reach Meshcat's thread asynchronously
        while not (meshcat.GetButtonClicks(panel.labels["push_left"]) == 1
                   and meshcat.GetButtonClicks(panel.labels["push_forward"]) == 1
                   and meshcat.GetSliderValue(panel.labels["vx"]) > 0.0) and time.monotonic() < deadline:
            time.sleep(0.05)
        png = browser.screenshot(tmp_path / "panel.png")
    _tick(sim)
    ctx = sim.get_context()
    directions = sorted(round(p.direction_deg) % 360 for p in panel.pushes(ctx))
    assert directions == [0, 90]
    assert panel.command(ctx) == pytest.approx(WalkCommand.velocity(0.01))
    image = np.asarray(Image.open(png).convert("RGB")).astype(int)
    blue = np.all(np.abs(image - np.array(SLIDER_BLUE)) < 12, axis=2)
    assert blue[:, image.shape[1] // 2:].sum() > 1000  # the sliders' bars, on the right half of the page
