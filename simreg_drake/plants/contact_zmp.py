"""Measured ZMP (centre of pressure) and foot contact from a MultibodyPlant's contact results."""

import numpy as np
from pydrake.multibody.plant import ContactResults
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, ValueProducer

from ..errors import SimregError


def center_of_pressure(points_W: np.ndarray, forces_W: np.ndarray, ground_z: float = 0.0):
    """ZMP on the ground plane z = ground_z from contact points and the forces on the robot.

    points_W (n, 3) m and forces_W (n, 3) N, world frame.  The ZMP is the
    point of the plane about which the contact forces have no horizontal
    moment: p_x = sum(x_i f_zi - (z_i - z_g) f_xi) / sum f_zi (and y alike).
    Returns (zmp (2,), total normal force N); zmp is NaN without load.
    """
    fz = forces_W[:, 2]
    total = float(fz.sum())
    if total <= 0.0:
        return np.full(2, np.nan), total
    h = points_W[:, 2] - ground_z
    x = float((points_W[:, 0] * fz - h * forces_W[:, 0]).sum()) / total
    y = float((points_W[:, 1] * fz - h * forces_W[:, 1]).sum()) / total
    return np.array([x, y]), total


class ContactZmpSensor(LeafSystem):
    """Measured ZMP (m, world x/y) and per-foot normal forces (N) from contact results.

    Reads the plant's ``contact_results`` (point contact) and sums, per
    foot, the contact forces on the bodies of that foot; the ZMP is their
    centre of pressure on the ground plane (:func:`center_of_pressure`).  A
    foot counts as on the ground when its normal force exceeds
    ``contact_threshold_n``.  With no load (both feet in the air) the
    measured ZMP is NaN; consumers check ``foot_contact``.

    .. pydrake_system::

        name: ContactZmpSensor
        input_ports:
        - contact_results
        output_ports:
        - measured_zmp
        - foot_normal_forces
        - foot_contact
    """

    def __init__(self, plant, left_foot_bodies, right_foot_bodies, contact_threshold_n: float = 2.0):
        super().__init__()
        if contact_threshold_n <= 0:
            raise SimregError(f"contact_threshold_n: must be > 0 N, got {contact_threshold_n}")
        self._feet = [set(int(b.index()) for b in left_foot_bodies), set(int(b.index()) for b in right_foot_bodies)]
        self._threshold = contact_threshold_n
        self.contact_results_input = self.DeclareAbstractInputPort("contact_results",
                                                                   plant.get_contact_results_output_port().Allocate())
        # The three outputs share one pass over the contact results per tick:
        # [zmp x, zmp y, left normal force, right normal force].
        self.measurement_cache = self.DeclareCacheEntry(
            "measurement", ValueProducer(allocate=lambda: AbstractValue.Make(np.zeros(4)), calc=self._calc_measurement),
            prerequisites_of_calc={self.contact_results_input.ticket()})
        ticket = {self.measurement_cache.ticket()}
        self.measured_zmp_output = self.DeclareVectorOutputPort("measured_zmp", 2, self._calc_zmp,
                                                                prerequisites_of_calc=ticket)
        self.foot_normal_forces_output = self.DeclareVectorOutputPort("foot_normal_forces", 2, self._calc_forces,
                                                                      prerequisites_of_calc=ticket)
        self.foot_contact_output = self.DeclareVectorOutputPort("foot_contact", 2, self._calc_contact,
                                                                prerequisites_of_calc=ticket)

    def contact_forces(self, results: ContactResults):
        """(points (n, 3), forces on the robot (n, 3), foot index (n,): 0 left, 1 right, -1 other)."""
        points, forces, feet = [], [], []

        def add(body_a, body_b, point, force_on_b):
            for sign, body in ((1.0, body_b), (-1.0, body_a)):
                foot = 0 if int(body) in self._feet[0] else 1 if int(body) in self._feet[1] else -1
                if foot >= 0:
                    points.append(point)
                    forces.append(sign * np.asarray(force_on_b))
                    feet.append(foot)
                    return
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            add(info.bodyA_index(), info.bodyB_index(), info.contact_point(), info.contact_force())
        if results.num_hydroelastic_contacts():
            raise SimregError("ContactZmpSensor: hydroelastic contact is not supported; "
                              "use point contact (the sole corner spheres)")
        if not points:
            return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0, dtype=int)
        return np.array(points), np.array(forces), np.array(feet)

    def _calc_measurement(self, context, value):
        points, forces, feet = self.contact_forces(self.contact_results_input.Eval(context))
        m = np.zeros(4)
        if len(points):
            m[0:2], _ = center_of_pressure(points, forces)
            for k in (0, 1):
                m[2 + k] = forces[feet == k, 2].sum()
        else:
            m[0:2] = np.nan
        value.set_value(m)

    def _calc_zmp(self, context, output):
        output.SetFromVector(self.measurement_cache.Eval(context)[0:2])

    def _calc_forces(self, context, output):
        output.SetFromVector(self.measurement_cache.Eval(context)[2:4])

    def _calc_contact(self, context, output):
        m = self.measurement_cache.Eval(context)
        output.SetFromVector([1.0 if m[2] > self._threshold else 0.0, 1.0 if m[3] > self._threshold else 0.0])
