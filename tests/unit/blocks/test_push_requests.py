"""simreg_drake.blocks.push_requests: RequestedPushForce, the force of pushes requested at run time."""

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource

from simreg_drake.blocks.push_requests import RequestedPushForce
from simreg_drake.core.push import Push
from tests.helpers.systems import ports


def test_ports():
    """RequestedPushForce reads pushes (abstract) and outputs external_force (2); spatial_forces only with a body."""
    assert ports(RequestedPushForce()) == ([("pushes", 0)], [("external_force", 2)])
    f = RequestedPushForce(body_index=3)
    assert [f.get_output_port(i).get_name() for i in range(f.num_output_ports())] == ["external_force",
                                                                                     "spatial_forces"]


PUSH = Push(0.2, 0.0, 10.0, 0.1)


def _requested(pushes, body_index=None):
    builder = DiagramBuilder()
    src = builder.AddSystem(ConstantValueSource(AbstractValue.Make(tuple(pushes))))
    force = builder.AddSystem(RequestedPushForce(body_index, (0.0, 0.0, 0.1)) if body_index is not None
                              else RequestedPushForce())
    builder.Connect(src.get_output_port(), force.pushes_input)
    diagram = builder.Build()
    return diagram, force, diagram.CreateDefaultContext()


def test_requested_push_force_is_the_sum_of_the_active_pushes():
    """external_force is the push's force within its window and zero outside, from the pushes input."""
    diagram, force, ctx = _requested([PUSH, Push(0.25, 3.0, 0.0, 0.1)])
    sub = diagram.GetSubsystemContext(force, ctx)
    for t, expected in ((0.1, (0.0, 0.0)), (0.2, (0.0, 10.0)), (0.27, (3.0, 10.0)), (0.31, (3.0, 0.0)),
                        (0.4, (0.0, 0.0))):
        ctx.SetTime(t)
        assert force.external_force_output.Eval(sub) == pytest.approx(expected)
    assert force.spatial_forces_output is None


def test_requested_push_force_on_a_body():
    """With a body index, spatial_forces applies the same force at the given point of that body."""
    plant = MultibodyPlant(0.0)
    body = plant.AddRigidBody("torso", SpatialInertia.SolidSphereWithMass(1.0, 0.1))
    plant.Finalize()
    diagram, force, ctx = _requested([PUSH], body.index())
    sub = diagram.GetSubsystemContext(force, ctx)
    ctx.SetTime(0.25)
    (f,) = force.spatial_forces_output.Eval(sub)
    assert f.body_index == body.index()
    assert np.allclose(f.p_BoBq_B, [0.0, 0.0, 0.1])
    assert np.allclose(f.F_Bq_W.translational(), [0.0, 10.0, 0.0]) and np.allclose(f.F_Bq_W.rotational(), 0.0)
