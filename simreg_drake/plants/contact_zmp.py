"""Measured ZMP (centre of pressure) and foot contact from a MultibodyPlant's contact results."""

import math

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
    sums = _PressureSums(ground_z)
    for (px, py, pz), (fx, fy, fz) in zip(np.asarray(points_W, float).tolist(), np.asarray(forces_W, float).tolist()):
        sums.add(px, py, pz, fx, fy, fz)
    return np.array(sums.zmp()), sums.total


class _PressureSums:
    """The running sums of :func:`center_of_pressure` on plain floats (the 1 kHz sensor's form)."""

    __slots__ = ("ground_z", "total", "mx", "my")

    def __init__(self, ground_z: float = 0.0):
        self.ground_z, self.total, self.mx, self.my = ground_z, 0.0, 0.0, 0.0

    def add(self, px, py, pz, fx, fy, fz):
        h = pz - self.ground_z
        self.total += fz
        self.mx += px * fz - h * fx
        self.my += py * fz - h * fy

    def zmp(self):
        if self.total <= 0.0:
            return (math.nan, math.nan)
        return (self.mx / self.total, self.my / self.total)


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
        self._foot_of = {b: k for k in (0, 1) for b in self._feet[k]}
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

    def foot_contacts(self, results: ContactResults):
        """Each point contact on a foot: (foot (0 left, 1 right), point x, y, z (m), force on the robot x, y, z (N)),
        world frame, as plain floats; contacts on no foot are left out."""
        if results.num_hydroelastic_contacts():
            raise SimregError("ContactZmpSensor: hydroelastic contact is not supported; "
                              "use point contact (the sole corner spheres)")
        foot_of = self._foot_of
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            foot = foot_of.get(int(info.bodyB_index()))  # the contact force is the one on body B
            sign = 1.0
            if foot is None:
                foot, sign = foot_of.get(int(info.bodyA_index())), -1.0
                if foot is None:
                    continue
            px, py, pz = info.contact_point().tolist()
            fx, fy, fz = info.contact_force().tolist()
            if sign < 0.0:
                fx, fy, fz = -fx, -fy, -fz
            yield foot, px, py, pz, fx, fy, fz

    def contact_forces(self, results: ContactResults):
        """(points (n, 3), forces on the robot (n, 3), foot index (n,): 0 left, 1 right) of :meth:`foot_contacts`."""
        rows = list(self.foot_contacts(results))
        if not rows:
            return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0, dtype=int)
        a = np.array(rows)
        return a[:, 1:4], a[:, 4:7], a[:, 0].astype(int)

    def _calc_measurement(self, context, value):
        # Plain floats and one pass (numpy's per-call cost exceeds the arithmetic on 4 - 8 contacts).
        sums = _PressureSums()
        loads = [0.0, 0.0]
        for foot, px, py, pz, fx, fy, fz in self.foot_contacts(self.contact_results_input.Eval(context)):
            sums.add(px, py, pz, fx, fy, fz)
            loads[foot] += fz
        zx, zy = sums.zmp()
        value.set_value(np.array([zx, zy, loads[0], loads[1]]))

    def _calc_zmp(self, context, output):
        output.SetFromVector(self.measurement_cache.Eval(context)[0:2])

    def _calc_forces(self, context, output):
        output.SetFromVector(self.measurement_cache.Eval(context)[2:4])

    def _calc_contact(self, context, output):
        m = self.measurement_cache.Eval(context)
        output.SetFromVector([1.0 if m[2] > self._threshold else 0.0, 1.0 if m[3] > self._threshold else 0.0])
