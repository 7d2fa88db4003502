"""simreg_drake.blocks.zmp_saturator: ZmpSaturator, the desired ZMP moved into the support (Fig. 3)."""


import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from simreg_drake.blocks.zmp_saturator import ZmpSaturator
from simreg_drake.config import WalkConfig
from simreg_drake.core.gait import SUPPORT_SIZE, Support, support_region
from simreg_drake.core.polygon import Sole, convex_hull, point_in_polygon
from tests.helpers.geometry import assert_nearest_point
from tests.helpers.systems import feedthrough, fix, ports, simulate_open_loop

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
CFG = WalkConfig().validate()
FY = CFG.foot_y_m
TOE, HEEL, SIDE = CFG.sole_toe_m, CFG.sole_heel_m, CFG.sole_side_m
SAT = ZmpSaturator(CFG.sole)
DOUBLE_SUPPORT = Support(left_x=0.0, left_y=FY, right_x=0.0, right_y=-FY, left_down=1.0, right_down=1.0)
LEFT_ONLY = DOUBLE_SUPPORT._replace(right_down=0.0)
RIGHT_ONLY = DOUBLE_SUPPORT._replace(left_down=0.0)
coord = st.floats(-1.0, 1.0)
far = st.floats(-1e3, 1e3)
half_size = st.floats(0.005, 0.2)
grounded = st.sampled_from([(1.0, 1.0), (1.0, 0.0), (0.0, 1.0)])


def _saturate(sat, zmp, support):
    ctx = sat.CreateDefaultContext()
    fix(sat, ctx, simulated_zmp=zmp, support=support)
    return sat.desired_zmp_output.Eval(ctx).copy()


def test_saturator_ports_and_feedthrough():
    """Saturator: inputs simulated_zmp(2), support, toe_off(2, optional) -> desired_zmp(2), feedthrough from each."""
    assert ports(SAT) == ([("simulated_zmp", 2), ("support", SUPPORT_SIZE), ("toe_off", 2)], [("desired_zmp", 2)])
    assert feedthrough(SAT) == {("simulated_zmp", "desired_zmp"): True, ("support", "desired_zmp"): True,
                                ("toe_off", "desired_zmp"): True}


@pytest.mark.parametrize("zmp,support", [
    ((0.0, 0.0), DOUBLE_SUPPORT),
    ((0.05, -0.07), DOUBLE_SUPPORT),
    ((0.0, 0.05), LEFT_ONLY),
    ((-0.03, -0.02), RIGHT_ONLY),
])
def test_saturator_inside_point_unchanged(zmp, support):
    """A simulated ZMP inside the support polygon passes unchanged."""
    np.testing.assert_array_equal(_saturate(SAT, zmp, support), zmp)


@pytest.mark.parametrize("zmp,support,expected", [
    ((0.1, 0.0), DOUBLE_SUPPORT, (TOE, 0.0)),                    # ahead of both toes
    ((-0.1, 0.02), DOUBLE_SUPPORT, (-HEEL, 0.02)),               # behind the heels
    ((0.0, 0.2), DOUBLE_SUPPORT, (0.0, FY + SIDE)),              # left of the left sole
    ((0.1, 0.1), DOUBLE_SUPPORT, (TOE, FY + SIDE)),              # corner
    ((0.0, 0.0), LEFT_ONLY, (0.0, FY - SIDE)),                   # between feet, left only
    ((0.0, 0.0), RIGHT_ONLY, (0.0, -FY + SIDE)),                 # between feet, right only
    ((0.1, -0.1), LEFT_ONLY, (TOE, FY - SIDE)),                  # corner of the left sole
])
def test_saturator_outside_point_goes_to_nearest(zmp, support, expected):
    """An outside simulated ZMP goes to the nearest point of the grounded soles' hull."""
    np.testing.assert_allclose(_saturate(SAT, zmp, support), expected, atol=1e-15)


def test_saturator_offset_double_support_uses_hull():
    """With offset feet, a point between the soles is inside the hull; one beside the diagonal edge projects on it."""
    support = DOUBLE_SUPPORT._replace(left_x=0.3)
    np.testing.assert_array_equal(_saturate(SAT, (0.15, 0.0), support), (0.15, 0.0))
    # Diagonal hull edge from the right sole's front-outer corner to the left sole's front-inner corner.
    a, b = np.array([TOE, -FY - SIDE]), np.array([0.3 + TOE, FY - SIDE])
    q = np.array([0.2, -0.1])
    t = (q - a) @ (b - a) / ((b - a) @ (b - a))
    assert 0.0 < t < 1.0
    got = _saturate(SAT, q, support)
    np.testing.assert_allclose(got, a + t * (b - a), atol=1e-12)
    assert abs((q - got) @ (b - a)) < 1e-12  # perpendicular foot on the edge


def test_saturator_output_pure_and_region():
    """Evaluating the desired ZMP twice gives the same value; region() is the support's hull."""
    ctx = SAT.CreateDefaultContext()
    fix(SAT, ctx, simulated_zmp=(0.2, 0.3), support=DOUBLE_SUPPORT)
    y1 = SAT.desired_zmp_output.Eval(ctx).copy()
    np.testing.assert_array_equal(SAT.desired_zmp_output.Eval(ctx), y1)
    np.testing.assert_array_equal(SAT.region(DOUBLE_SUPPORT), support_region(DOUBLE_SUPPORT, TOE, HEEL, SIDE))


def test_saturator_short_simulation_keeps_a_sweeping_zmp_inside():
    """A simulated ZMP sweeping across and beyond the feet (0.2 s) is always saturated into the soles' hull."""
    out = simulate_open_loop(ZmpSaturator(CFG.sole), {
        "simulated_zmp": ([0.0, 0.2], [[-0.3, 0.2], [0.3, -0.2]]), "support": LEFT_ONLY}, 0.2)
    _, zmp = out["desired_zmp"]
    region = support_region(LEFT_ONLY, TOE, HEEL, SIDE)
    assert len(zmp) == 201 and all(point_in_polygon(region, p, tol=1e-12) for p in zmp)
    assert np.ptp(zmp[:, 0]) == pytest.approx(TOE + HEEL)  # from heel to toe


@st.composite
def support_case(draw):
    """(toe, heel, side), a support vector with at least one sole down, and a query point."""
    sole = (draw(half_size), draw(half_size), draw(half_size))
    support = np.array(Support(draw(coord), draw(coord), draw(coord), draw(coord), *draw(grounded)))
    return sole, support, (draw(st.floats(-1.5, 1.5)), draw(st.floats(-1.5, 1.5)))


@FAST
@given(support_case())
def test_saturator_output_on_random_soles_is_inside_and_nearest(case):
    """On random soles the output is inside and nearest; the cached polygon follows a support change."""
    (toe, heel, side), support, q = case
    sat = ZmpSaturator(Sole(toe, heel, side))
    ctx = sat.CreateDefaultContext()
    sat.simulated_zmp_input.FixValue(ctx, np.array(q))
    sat.support_input.FixValue(ctx, support)
    assert_nearest_point(support_region(support, toe, heel, side), q, sat.desired_zmp_output.Eval(ctx).copy())
    moved = support.copy()
    moved[0:4] += 0.3
    sat.support_input.FixValue(ctx, moved)
    assert_nearest_point(support_region(moved, toe, heel, side), q, sat.desired_zmp_output.Eval(ctx))


SAT_CTX = SAT.CreateDefaultContext()


@FAST
@given(st.lists(far, min_size=4, max_size=4), grounded, far, far)
def test_saturator_output_finite(feet, down, qx, qy):
    """Finite feet and simulated ZMP (|x| <= 1e3 m) give a finite desired ZMP."""
    SAT.support_input.FixValue(SAT_CTX, np.array(Support(*feet, *down)))
    SAT.simulated_zmp_input.FixValue(SAT_CTX, np.array([qx, qy]))
    assert np.all(np.isfinite(SAT.desired_zmp_output.Eval(SAT_CTX)))


# ----------------------------------------------------------------------------
# Walk-anywhere: turned soles (Support's yaws)

LEFT_TURNED = Support(0.0, FY, 0.0, -FY, 1.0, 0.0, left_yaw=np.pi / 2)  # the left toe points to +y


@pytest.mark.parametrize("zmp, expected", [
    ((0.05, FY), (SIDE, FY)),                       # inside the straight sole, beside the turned one
    ((0.0, FY + 0.1), (0.0, FY + TOE)),             # beyond the turned toe (+y)
    ((0.01, FY - 0.1), (0.01, FY - HEEL)),          # behind the turned heel (-y)
    ((-0.1, FY + 0.1), (-SIDE, FY + TOE)),          # the front-left corner of the turned sole
    ((0.1, FY - 0.06), (SIDE, FY - HEEL)),          # the rear-right corner
])
def test_saturator_projects_onto_a_sole_turned_a_quarter(zmp, expected):
    """A sole turned by 90 deg: an outside simulated ZMP goes to the nearest point of the turned rectangle."""
    np.testing.assert_allclose(_saturate(SAT, zmp, LEFT_TURNED), expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("zmp", [(0.03, FY - 0.038), (0.0, FY + 0.05), (-0.034, FY)])
def test_saturator_inside_a_turned_sole_unchanged(zmp):
    """A point inside the turned sole (here outside the straight one but for the last) passes unchanged."""
    np.testing.assert_array_equal(_saturate(SAT, zmp, LEFT_TURNED), zmp)


def test_saturator_turned_region_is_the_turned_rectangle():
    """region() of the turned support: x in [-side, side], y in [y - heel, y + toe]."""
    region = SAT.region(LEFT_TURNED)
    np.testing.assert_allclose(region.min(axis=0), [-SIDE, FY - HEEL], atol=1e-15)
    np.testing.assert_allclose(region.max(axis=0), [SIDE, FY + TOE], atol=1e-15)
    assert len(region) == 4


def _corners_by_hand(x, y, yaw):
    c, s = np.cos(yaw), np.sin(yaw)
    return [(x + c * a - s * b, y + s * a + c * b)
            for a, b in ((TOE, -SIDE), (TOE, SIDE), (-HEEL, SIDE), (-HEEL, -SIDE))]


@FAST
@given(st.floats(-np.pi, np.pi), st.floats(-np.pi, np.pi), grounded, st.floats(-0.4, 0.4), st.floats(-0.4, 0.4))
def test_saturator_turned_soles_nearest_point_of_their_hull(left_yaw, right_yaw, down, qx, qy):
    """Random yaws: the output is the nearest point of the hull of the grounded turned soles (corners by hand)."""
    support = Support(0.0, FY + 0.02, 0.05, -FY - 0.02, *down, left_yaw=left_yaw, right_yaw=right_yaw)
    corners = []
    if down[0]:
        corners += _corners_by_hand(0.0, FY + 0.02, left_yaw)
    if down[1]:
        corners += _corners_by_hand(0.05, -FY - 0.02, right_yaw)
    assert_nearest_point(convex_hull(np.array(corners)), (qx, qy), _saturate(SAT, (qx, qy), support))
