"""Coulomb friction in mighty's joints, which Drake's discrete MultibodyPlant does not model.

Drake's joints have viscous damping (``RevoluteJoint`` damping, implicit in
the SAP solver: ``full_body.joint_damping_nms_per_rad``) but no dry
friction.  :class:`JointFriction` adds it as a generalized force through the
plant's ``applied_generalized_force`` input, regularised by a tanh.
"""

import math

import numpy as np
from pydrake.systems.framework import LeafSystem

from ..errors import ConfigError


def coulomb_friction_torque(v, tau_c, speed_radps: float):
    """-tau_c tanh(v / speed_radps) (N m), elementwise: the regularised Coulomb friction at joint rates v (rad/s)."""
    return -np.asarray(tau_c, dtype=float) * np.tanh(np.asarray(v, dtype=float) / speed_radps)


class JointFriction(LeafSystem):
    """Coulomb friction torques of a model instance's revolute joints as the plant's generalized forces.

    Input ``plant_state`` (the instance's [q, v]); output
    ``generalized_force`` (the whole plant's nv, N m and N), zero but at
    each joint of ``joints``, where it is
    :func:`coulomb_friction_torque` of that joint's rate with the joint's
    ``tau_c`` (N m).  A pure function of the state (direct feedthrough):
    the plant reads it at the start of its step, so the friction is
    explicit in the time step (stable while tau_c / ``speed_radps`` is
    below the joints' implicit damping plus 2 (joint inertia) / time step;
    with mighty's servos, 2 N m s/rad, and its reflected rotor inertia it
    is for tau_c / speed up to about 10 N m s/rad).

    .. pydrake_system::

        name: JointFriction
        input_ports:
        - plant_state
        output_ports:
        - generalized_force
    """

    def __init__(self, plant, model_instance, joints, tau_c, speed_radps: float):
        super().__init__()
        if not (math.isfinite(speed_radps) and speed_radps > 0):
            raise ConfigError(f"JointFriction speed_radps: must be > 0 rad/s, got {speed_radps}")
        tau_c = np.asarray(tau_c, dtype=float)
        if tau_c.shape != (len(joints),) or not np.all(np.isfinite(tau_c)) or np.any(tau_c < 0):
            raise ConfigError(f"JointFriction tau_c: needs {len(joints)} values >= 0 N m, got {tau_c.tolist()}")
        nq = plant.num_positions(model_instance)
        # Index of each joint's rate in the instance's state [q, v], and in the plant's v.
        v_start = min(plant.get_joint(j).velocity_start() for j in plant.GetJointIndices(model_instance)
                      if plant.get_joint(j).num_velocities() > 0)
        self._rows = np.array([nq + j.velocity_start() - v_start for j in joints])
        self._cols = np.array([j.velocity_start() for j in joints])
        self._tau_c = tau_c
        self._speed = float(speed_radps)
        self._nv = plant.num_velocities()
        self.plant_state_input = self.DeclareVectorInputPort(
            "plant_state", plant.num_positions(model_instance) + plant.num_velocities(model_instance))
        self.generalized_force_output = self.DeclareVectorOutputPort(
            "generalized_force", self._nv, self._calc, prerequisites_of_calc={self.plant_state_input.ticket()})

    @property
    def tau_c(self) -> np.ndarray:
        """Each joint's Coulomb friction torque (N m)."""
        return self._tau_c.copy()

    def _calc(self, context, output):
        x = self.plant_state_input.Eval(context)
        tau = np.zeros(self._nv)
        tau[self._cols] = coulomb_friction_torque(x[self._rows], self._tau_c, self._speed)
        output.SetFromVector(tau)
