"""Measured ZMP (centre of pressure) and foot contact from a MultibodyPlant's contact results."""

import math

import numpy as np
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import Demultiplexer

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


def foot_of_bodies(left_foot_bodies, right_foot_bodies) -> dict:
    """{body index (int): foot (0 left, 1 right)} of the feet's bodies."""
    return {int(b.index()): k for k, bodies in enumerate((left_foot_bodies, right_foot_bodies)) for b in bodies}


def foot_contacts(results: ContactResults, foot_of: dict):
    """Each point contact of ``results`` on a foot of ``foot_of`` (:func:`foot_of_bodies`): (foot (0 left,
    1 right), point x, y, z (m), force on the robot x, y, z (N)), world frame, as plain floats; contacts on
    no foot are left out.  SimregError for hydroelastic contact."""
    if results.num_hydroelastic_contacts():
        raise SimregError("ContactZmpSensor: hydroelastic contact is not supported; "
                          "use point contact (the sole corner spheres)")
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


def contact_forces(results: ContactResults, foot_of: dict):
    """(points (n, 3), forces on the robot (n, 3), foot index (n,): 0 left, 1 right) of :func:`foot_contacts`."""
    rows = list(foot_contacts(results, foot_of))
    if not rows:
        return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0, dtype=int)
    a = np.array(rows)
    return a[:, 1:4], a[:, 4:7], a[:, 0].astype(int)


class ContactMeasurement(LeafSystem):
    """[ZMP x, y (m), left, right normal force (N), left, right on the ground (1/0)] from contact results.

    One pass over the plant's point contacts a tick (:meth:`foot_contacts`);
    the part of :class:`ContactZmpSensor` in Python (see it for the method).

    .. pydrake_system::

        name: ContactMeasurement
        input_ports:
        - contact_results
        output_ports:
        - measurement
    """

    def __init__(self, plant, left_foot_bodies, right_foot_bodies, contact_threshold_n: float = 2.0):
        super().__init__()
        if contact_threshold_n <= 0:
            raise SimregError(f"contact_threshold_n: must be > 0 N, got {contact_threshold_n}")
        self._foot_of = foot_of_bodies(left_foot_bodies, right_foot_bodies)
        self._threshold = contact_threshold_n
        self.contact_results_input = self.DeclareAbstractInputPort("contact_results",
                                                                   plant.get_contact_results_output_port().Allocate())
        self.measurement_output = self.DeclareVectorOutputPort(
            "measurement", 6, self._calc, prerequisites_of_calc={self.contact_results_input.ticket()})

    @property
    def foot_of(self) -> dict:
        """{body index: foot (0 left, 1 right)} of the feet's bodies (:func:`foot_of_bodies`)."""
        return self._foot_of

    def foot_contacts(self, results: ContactResults):
        """Each point contact on a foot: (foot (0 left, 1 right), point x, y, z (m), force on the robot x, y, z (N)),
        world frame, as plain floats; contacts on no foot are left out (:func:`foot_contacts`)."""
        return foot_contacts(results, self._foot_of)

    def _calc(self, context, output):
        # Plain floats and one pass (numpy's per-call cost exceeds the arithmetic on 4 - 8 contacts).
        sums = _PressureSums()
        loads = [0.0, 0.0]
        for foot, px, py, pz, fx, fy, fz in self.foot_contacts(self.contact_results_input.Eval(context)):
            sums.add(px, py, pz, fx, fy, fz)
            loads[foot] += fz
        zx, zy = sums.zmp()
        t = self._threshold
        output.SetFromVector([zx, zy, loads[0], loads[1], 1.0 if loads[0] > t else 0.0, 1.0 if loads[1] > t else 0.0])


class ContactZmpSensor(Diagram):
    """Measured ZMP (m, world x/y) and per-foot normal forces (N) from contact results.

    Reads the plant's ``contact_results`` (point contact) and sums, per
    foot, the contact forces on the bodies of that foot; the ZMP is their
    centre of pressure on the ground plane (:func:`center_of_pressure`).  A
    foot counts as on the ground when its normal force exceeds
    ``contact_threshold_n``.  With no load (both feet in the air) the
    measured ZMP is NaN; consumers check ``foot_contact``.  One Python
    system (:class:`ContactMeasurement`, one pass a tick) and a C++
    ``Demultiplexer`` for the three outputs.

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
        builder = DiagramBuilder()
        self.measurement = builder.AddNamedSystem("measurement", ContactMeasurement(
            plant, left_foot_bodies, right_foot_bodies, contact_threshold_n))
        split = builder.AddNamedSystem("split", Demultiplexer([2, 2, 2]))
        builder.Connect(self.measurement.measurement_output, split.get_input_port())
        builder.ExportInput(self.measurement.contact_results_input, "contact_results")
        for i, name in enumerate(("measured_zmp", "foot_normal_forces", "foot_contact")):
            builder.ExportOutput(split.get_output_port(i), name)
        builder.BuildInto(self)
        self.contact_results_input = self.GetInputPort("contact_results")
        self.measured_zmp_output = self.GetOutputPort("measured_zmp")
        self.foot_normal_forces_output = self.GetOutputPort("foot_normal_forces")
        self.foot_contact_output = self.GetOutputPort("foot_contact")

    def foot_contacts(self, results: ContactResults):
        """:meth:`ContactMeasurement.foot_contacts`."""
        return self.measurement.foot_contacts(results)

    def contact_forces(self, results: ContactResults):
        """(points (n, 3), forces on the robot (n, 3), foot index (n,): 0 left, 1 right) of :meth:`foot_contacts`."""
        return contact_forces(results, self.measurement.foot_of)
