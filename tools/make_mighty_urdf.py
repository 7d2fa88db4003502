#!/usr/bin/env python3
"""Write ``models/mighty.urdf`` from the RoKi model of the small humanoid "mighty".

The source is the authors' model data of mighty, which the repository does
not ship: their RoKi model ``mighty.ztk`` (RoKi's ZTK text format) and
``links-world-aligned.txt`` (the same tree evaluated at the zero pose, read
only to cross-check this tool's kinematics: the tool stops with an error if
the two disagree), in one folder given with ``--data`` (or the environment
variable ``SIMREG_MIGHTY_DATA``).

Regenerate the committed URDF from the repository root::

    python tools/make_mighty_urdf.py --data DATA_DIR              # writes models/mighty.urdf
    python tools/make_mighty_urdf.py --data DATA_DIR -o OUT.urdf
    python tools/make_mighty_urdf.py --data DATA_DIR --check      # exit 1 if the URDF is stale

The tool needs numpy only.

Conventions read from the ZTK file (RoKi):

* ``frame:`` is the 3x4 matrix [R | p] of a link frame relative to its parent's,
  written row by row; a revolute joint turns about its link frame's z axis.
* ``COM:`` and ``inertia:`` are in the link frame, the inertia about the COM
  (RoKi's mass property ``rkMP``); masses in kg, lengths in m.
* ``min:``/``max:`` are joint limits in degrees about the joint's own axis.
* A ``[motor]`` of type ``dc`` gives the motor constant k [N m/A], the
  admittance a = 1/R [1/ohm], the maximum voltage V [V], the gear ratio G,
  and the rotor and gear inertias on the motor side [kg m^2].

The URDF it writes:

* One link per RoKi link. The torso link ``body`` has no joint to the world
  (Drake adds a floating base). A revolute RoKi link ``X`` becomes the joint
  ``X`` and its child link ``X_link``; the fixed RoKi links become the links
  ``left_hand``/``right_hand`` and ``left_sole``/``right_sole`` (RoKi calls the
  latter ``left_foot``/``right_foot``: a frame at the bottom face of the sole,
  directly below the ankle-pitch axis, x forward, z up).
* Every link frame sits at its RoKi joint origin with axes aligned to the world
  at the zero pose (all joints at 0, body frame at the world origin). Joint
  origins therefore have rpy = 0, joint axes are the world-aligned RoKi z axes,
  and a link's inertia about its COM is R I R^T with R the link's RoKi
  attitude in the world at the zero pose.
* Joint limits in radians from ``min``/``max``. Effort limit: the motor's stall
  torque at the output, k V a G (before losses). Velocity limit: the ideal DC
  motor's no-load speed at the output, V / (k G).
* One ``<transmission>`` (SimpleTransmission) per revolute joint, which Drake
  turns into an actuator with the joint's effort limit; ``drake:gear_ratio`` is
  G and ``drake:rotor_inertia`` the motor-side rotor plus gear inertia, so that
  Drake's reflected inertia G^2 (rotor + gear) equals RoKi's motor inertia.
* Visuals: one box per ZTK ``[shape]`` polyhedron, the polyhedron's bounding
  box in the (world-aligned) URDF link frame, colored from its ``[optic]``.
* Collision geometry: only the two sole boxes (the ``left_sole``/``right_sole``
  polyhedra, 0.099 x 0.072 x 0.0092 m, bottom face on the sole frame).
"""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

REPO_ROOT = Path(__file__).resolve().parents[1]
DATA_ENV = "SIMREG_MIGHTY_DATA"
"""Environment variable naming the folder of the authors' model data, when ``--data`` is not given."""
DEFAULT_OUTPUT = REPO_ROOT / "models" / "mighty.urdf"

DRAKE_NS = "http://drake.mit.edu"
ROBOT_NAME = "mighty"
TORSO = "body"
# RoKi's fixed links and the URDF link names the project uses for them.
FIXED_LINK_NAMES = {
    "left_hand": "left_hand",
    "right_hand": "right_hand",
    "left_foot": "left_sole",
    "right_foot": "right_sole",
}
SOLE_SHAPES = ("left_sole", "right_sole")
# What the data's README states about the sole box, checked against the ZTK.
SOLE_SIZE_M = (0.099, 0.072, 0.0092)
SOLE_TOE_M, SOLE_HEEL_M = 0.0564, -0.0426

_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


class DataError(Exception):
    """The reference data is malformed or disagrees with itself."""


# --------------------------------------------------------------------------
# Reading the ZTK file


def read_ztk(path: Path) -> list[tuple[str, list[tuple[str, str]]]]:
    """Split a ZTK file into ``(tag, [(key, value), ...])`` blocks, in order.

    ``%`` starts a comment; a value opened by ``{`` runs until its ``}``,
    over several lines if need be.
    """
    blocks: list[tuple[str, list[tuple[str, str]]]] = []
    pending: tuple[str, str] | None = None
    for number, raw in enumerate(path.read_text().splitlines(), start=1):
        line = raw.split("%", 1)[0].strip()
        if pending is not None:
            key, value = pending
            value = f"{value} {line}"
            pending = (key, value) if value.count("{") > value.count("}") else None
            if pending is None:
                blocks[-1][1].append((key, value))
            continue
        if not line:
            continue
        if line.startswith("[") and line.endswith("]"):
            blocks.append((line[1:-1].strip(), []))
            continue
        key, colon, value = line.partition(":")
        if not colon or not blocks:
            raise DataError(f"{path}:{number}: expected 'key: value' in a [tag] block")
        key, value = key.strip(), value.strip()
        if value.count("{") > value.count("}"):
            pending = (key, value)
        else:
            blocks[-1][1].append((key, value))
    return blocks


def numbers(text: str) -> list[float]:
    """Every number written in ``text``, in order."""
    return [float(x) for x in _NUMBER.findall(text)]


def _first(items: list[tuple[str, str]], key: str, default: str | None = None) -> str:
    for k, v in items:
        if k == key:
            return v
    if default is None:
        raise DataError(f"missing key {key!r}")
    return default


@dataclass(frozen=True)
class Optic:
    """A RoKi material; the URDF color is the brighter of ambient and diffuse."""

    name: str
    rgba: tuple[float, float, float, float]


@dataclass(frozen=True)
class Motor:
    """A geared DC motor of RoKi's ``dc`` model (SI units, motor side)."""

    name: str
    motor_constant: float  # N m / A
    admittance: float  # 1 / ohm
    max_voltage: float  # V
    gear_ratio: float  # motor turns per output turn
    rotor_inertia: float  # kg m^2
    gear_inertia: float  # kg m^2, on the motor side

    @property
    def stall_torque(self) -> float:
        """Output torque at zero speed and full voltage [N m], k V a G."""
        return self.motor_constant * self.max_voltage * self.admittance * self.gear_ratio

    @property
    def no_load_speed(self) -> float:
        """Output speed at zero torque and full voltage [rad/s], V / (k G)."""
        return self.max_voltage / (self.motor_constant * self.gear_ratio)


@dataclass(frozen=True)
class Shape:
    """A polyhedron, its vertices [m] in the frame of the link it is on."""

    name: str
    optic: str
    vertices: np.ndarray


@dataclass
class Link:
    """A RoKi link: its joint, its frame relative to the parent's, its mass."""

    name: str
    joint_type: str  # "float", "revolute" or "fixed"
    parent: str | None
    rotation: np.ndarray  # R of the link frame in the parent frame
    translation: np.ndarray  # p of the link origin in the parent frame [m]
    mass: float = 0.0  # kg
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))  # m, link frame
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))  # about COM
    lower_deg: float = 0.0
    upper_deg: float = 0.0
    motor: str | None = None
    shapes: list[str] = field(default_factory=list)


@dataclass
class Model:
    """Everything the URDF needs from a ZTK file, links in file order."""

    links: list[Link]
    motors: dict[str, Motor]
    shapes: dict[str, Shape]
    optics: dict[str, Optic]

    def link(self, name: str) -> Link:
        """The link called ``name``."""
        return next(link for link in self.links if link.name == name)


def _optic(items: list[tuple[str, str]]) -> Optic:
    ambient = numbers(_first(items, "ambient"))
    diffuse = numbers(_first(items, "diffuse"))
    rgb = tuple(max(a, d) for a, d in zip(ambient, diffuse))
    alpha = numbers(_first(items, "alpha", "1"))[0]
    return Optic(_first(items, "name"), (*rgb, alpha))


def _motor(items: list[tuple[str, str]]) -> Motor:
    if _first(items, "type") != "dc":
        raise DataError(f"motor {_first(items, 'name')}: only type 'dc' is supported")

    def value(key: str) -> float:
        return float(_first(items, key))

    return Motor(
        name=_first(items, "name"),
        motor_constant=value("motorconstant"),
        admittance=value("admittance"),
        max_voltage=value("maxvoltage"),
        gear_ratio=value("gearratio"),
        rotor_inertia=value("rotorinertia"),
        gear_inertia=value("gearinertia"),
    )


def _shape(items: list[tuple[str, str]]) -> Shape:
    name = _first(items, "name")
    if _first(items, "type") != "polyhedron":
        raise DataError(f"shape {name}: only polyhedra are supported")
    # "vert: 3 { x, y, z }": the first number is the vertex index.
    vertices = [numbers(v)[1:] for k, v in items if k == "vert"]
    if not vertices or any(len(v) != 3 for v in vertices):
        raise DataError(f"shape {name}: bad vertex list")
    return Shape(name, _first(items, "optic"), np.array(vertices))


def _link(items: list[tuple[str, str]]) -> Link:
    name = _first(items, "name")
    frame = np.array(numbers(_first(items, "frame"))).reshape(3, 4)
    link = Link(
        name=name,
        joint_type=_first(items, "jointtype"),
        parent=_first(items, "parent", "") or None,
        rotation=frame[:, :3],
        translation=frame[:, 3],
        shapes=[v for k, v in items if k == "shape"],
    )
    if not np.allclose(link.rotation @ link.rotation.T, np.eye(3), atol=1e-9):
        raise DataError(f"link {name}: frame attitude is not a rotation")
    keys = {k for k, _ in items}
    if "mass" in keys:
        link.mass = float(_first(items, "mass"))
        link.com = np.array(numbers(_first(items, "COM")))
        link.inertia = np.array(numbers(_first(items, "inertia"))).reshape(3, 3)
    if link.joint_type == "revolute":
        link.lower_deg = float(_first(items, "min"))
        link.upper_deg = float(_first(items, "max"))
        link.motor = _first(items, "motor")
    elif link.joint_type not in ("float", "fixed"):
        raise DataError(f"link {name}: unsupported joint type {link.joint_type!r}")
    return link


def load_model(ztk_path: Path) -> Model:
    """Read the links, motors, shapes and optics of a ZTK robot file."""
    model = Model(links=[], motors={}, shapes={}, optics={})
    for tag, items in read_ztk(ztk_path):
        if tag == "optic":
            optic = _optic(items)
            model.optics[optic.name] = optic
        elif tag == "motor":
            motor = _motor(items)
            model.motors[motor.name] = motor
        elif tag == "shape":
            shape = _shape(items)
            model.shapes[shape.name] = shape
        elif tag == "link":
            model.links.append(_link(items))
    names = {link.name for link in model.links}
    for link in model.links:
        if link.parent is not None and link.parent not in names:
            raise DataError(f"link {link.name}: unknown parent {link.parent}")
        if link.motor is not None and link.motor not in model.motors:
            raise DataError(f"link {link.name}: unknown motor {link.motor}")
        for shape in link.shapes:
            if shape not in model.shapes:
                raise DataError(f"link {link.name}: unknown shape {shape}")
    if [link.name for link in model.links if link.parent is None] != [TORSO]:
        raise DataError(f"expected the single root link {TORSO!r}")
    return model


# --------------------------------------------------------------------------
# Kinematics at the zero pose


Frames = dict[str, tuple[np.ndarray, np.ndarray]]
"""RoKi link name -> (R_WL, p_WL): the link frame's attitude and origin in the world."""


def zero_pose_frames(model: Model) -> Frames:
    """Each RoKi link frame's (R_WL, p_WL) at the zero pose, body at the origin."""
    frames: Frames = {}
    for link in model.links:  # ZTK order lists every parent before its children
        if link.parent is None:
            frames[link.name] = (link.rotation, link.translation)
            continue
        R_WP, p_WP = frames[link.parent]
        frames[link.name] = (R_WP @ link.rotation, p_WP + R_WP @ link.translation)
    return frames


def check_against_world_aligned(model: Model, frames: Frames, path: Path) -> None:
    """Compare the zero-pose kinematics with ``links-world-aligned.txt``.

    That file gives, per link, the world-aligned joint axis, the joint origin
    relative to the parent's, the mass, the world COM and the world inertia
    about the COM, rounded; any disagreement beyond the rounding is an error.
    """
    links = {link.name: link for link in model.links}
    seen = set()
    for line in path.read_text().splitlines():
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        name, parent, joint_type = line.split()[:3]
        link = links.get(name)
        if link is None or (link.parent or "None") != parent or link.joint_type != joint_type:
            raise DataError(f"{path.name}: {name} does not match the ZTK tree")
        seen.add(name)
        R_WL, p_WL = frames[name]
        p_WP = frames[link.parent][1] if link.parent else np.zeros(3)
        expected = {
            "axis": (numbers(_field(line, "axis")), R_WL[:, 2], 1e-3),
            "xyz": (numbers(_field(line, "xyz")), p_WL - p_WP, 1e-4),
            "m": (numbers(_field(line, "m")), [link.mass], 1e-4),
            "com": (numbers(_field(line, "com")), p_WL + R_WL @ link.com, 1e-4),
        }
        if "I=" in line:
            I_W = R_WL @ link.inertia @ R_WL.T
            mine = [I_W[0, 0], I_W[1, 1], I_W[2, 2], I_W[0, 1], I_W[0, 2], I_W[1, 2]]
            expected["I"] = (numbers(_field(line, "I")), mine, 1e-3 * np.abs(I_W).max())
        for key, (given, computed, tol) in expected.items():
            if link.joint_type == "fixed" and key in ("axis", "com"):
                continue  # the file prints placeholders for massless fixed links
            if not np.allclose(given, computed, rtol=0, atol=tol):
                raise DataError(f"{path.name}: {name} {key} {given} != {np.round(computed, 6)}")
    if seen != set(links):
        raise DataError(f"{path.name}: links missing: {sorted(set(links) - seen)}")


def _field(line: str, key: str) -> str:
    match = re.search(rf"\b{key}=(\[[^\]]*\]|\([^)]*\)|\S+)", line)
    if match is None:
        raise DataError(f"no {key}= in line: {line}")
    return match.group(1)


def check_inertia(link: Link) -> None:
    """Positive mass, symmetric inertia with positive principal moments
    obeying the triangle inequality."""
    if link.mass <= 0:
        raise DataError(f"link {link.name}: mass must be positive")
    I = link.inertia
    if not np.allclose(I, I.T, rtol=0, atol=1e-12):
        raise DataError(f"link {link.name}: inertia not symmetric")
    moments = np.linalg.eigvalsh(I)
    if moments.min() <= 0 or 2 * moments.max() > moments.sum() * (1 + 1e-9):
        raise DataError(f"link {link.name}: inertia {moments} is not physical")


# --------------------------------------------------------------------------
# Writing the URDF


def fmt(*values: float) -> str:
    """Numbers as URDF text: 8 significant digits, no negative zero."""
    return " ".join(f"{0.0 if abs(v) < 1e-15 else v:.8g}" for v in values)


def _urdf_link_name(link: Link) -> str:
    """The URDF name of a RoKi link: ``body``, ``<joint>_link``, or a fixed-link name."""
    if link.joint_type == "float":
        return link.name
    if link.joint_type == "fixed":
        return FIXED_LINK_NAMES[link.name]
    return f"{link.name}_link"


def _box_visual(parent: ET.Element, shape: Shape, R_WL: np.ndarray) -> None:
    """A box around ``shape``: its bounding box in the world-aligned URDF
    link frame (the RoKi link frame's origin, world axes at the zero pose)."""
    vertices = shape.vertices @ R_WL.T
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    visual = ET.SubElement(parent, "visual", name=shape.name)
    ET.SubElement(visual, "origin", xyz=fmt(*(lo + hi) / 2), rpy="0 0 0")
    geometry = ET.SubElement(visual, "geometry")
    ET.SubElement(geometry, "box", size=fmt(*(hi - lo)))
    ET.SubElement(visual, "material", name=shape.optic)


def _sole_collision(parent: ET.Element, shape: Shape, R_WL: np.ndarray) -> None:
    """The sole box as collision geometry, checked against the README."""
    lo, hi = shape.vertices.min(axis=0), shape.vertices.max(axis=0)
    if not (
        np.allclose(R_WL, np.eye(3))
        and np.allclose(hi - lo, SOLE_SIZE_M, atol=1e-6)
        and np.isclose(hi[0], SOLE_TOE_M, atol=1e-6)
        and np.isclose(lo[0], SOLE_HEEL_M, atol=1e-6)
        and np.isclose(lo[2], 0.0, atol=1e-9)
        and np.isclose(lo[1] + hi[1], 0.0, atol=1e-9)
    ):
        raise DataError(f"shape {shape.name}: not the sole box the README describes")
    collision = ET.SubElement(parent, "collision", name=shape.name)
    ET.SubElement(collision, "origin", xyz=fmt(*(lo + hi) / 2), rpy="0 0 0")
    geometry = ET.SubElement(collision, "geometry")
    ET.SubElement(geometry, "box", size=fmt(*(hi - lo)))


def _add_joint(robot: ET.Element, model: Model, link: Link, frames: Frames) -> None:
    """The joint from ``link``'s parent to ``link`` (world-aligned origin, rpy 0)."""
    R_WL, p_WL = frames[link.name]
    p_WP = frames[link.parent][1]
    child = _urdf_link_name(link)
    if link.joint_type == "fixed":
        joint = ET.SubElement(robot, "joint", name=f"{child}_fixed", type="fixed")
    else:
        motor = model.motors[link.motor]
        robot.append(ET.Comment(
            f" {link.name}: {motor.name}, gear {motor.gear_ratio:g}, stall "
            f"{motor.stall_torque:.3f} N m, no-load {motor.no_load_speed:.3f} rad/s "))
        joint = ET.SubElement(robot, "joint", name=link.name, type="revolute")
    ET.SubElement(joint, "parent", link=_urdf_link_name(model.link(link.parent)))
    ET.SubElement(joint, "child", link=child)
    ET.SubElement(joint, "origin", xyz=fmt(*(p_WL - p_WP)), rpy="0 0 0")
    if link.joint_type == "revolute":
        ET.SubElement(joint, "axis", xyz=fmt(*(R_WL[:, 2] / np.linalg.norm(R_WL[:, 2]))))
        ET.SubElement(
            joint, "limit",
            lower=fmt(math.radians(link.lower_deg)),
            upper=fmt(math.radians(link.upper_deg)),
            effort=fmt(motor.stall_torque),
            velocity=fmt(motor.no_load_speed),
        )


def _add_link(robot: ET.Element, model: Model, link: Link, frames: Frames) -> None:
    """``link`` with its inertial (world-aligned, about the COM) and geometry."""
    R_WL, _ = frames[link.name]
    element = ET.SubElement(robot, "link", name=_urdf_link_name(link))
    if link.mass > 0:
        check_inertia(link)
        I_W = R_WL @ link.inertia @ R_WL.T
        inertial = ET.SubElement(element, "inertial")
        ET.SubElement(inertial, "origin", xyz=fmt(*(R_WL @ link.com)), rpy="0 0 0")
        ET.SubElement(inertial, "mass", value=fmt(link.mass))
        ET.SubElement(
            inertial, "inertia",
            ixx=fmt(I_W[0, 0]), ixy=fmt(I_W[0, 1]), ixz=fmt(I_W[0, 2]),
            iyy=fmt(I_W[1, 1]), iyz=fmt(I_W[1, 2]), izz=fmt(I_W[2, 2]),
        )
    for shape_name in link.shapes:
        shape = model.shapes[shape_name]
        _box_visual(element, shape, R_WL)
        if shape_name in SOLE_SHAPES:
            _sole_collision(element, shape, R_WL)


def _add_transmission(robot: ET.Element, model: Model, link: Link) -> None:
    """A SimpleTransmission: Drake's actuator ``<joint>_motor`` for the joint."""
    motor = model.motors[link.motor]
    transmission = ET.SubElement(robot, "transmission", name=f"{link.name}_transmission")
    ET.SubElement(transmission, "type").text = "transmission_interface/SimpleTransmission"
    joint = ET.SubElement(transmission, "joint", name=link.name)
    ET.SubElement(joint, "hardwareInterface").text = "hardware_interface/EffortJointInterface"
    actuator = ET.SubElement(transmission, "actuator", name=f"{link.name}_motor")
    ET.SubElement(actuator, f"{{{DRAKE_NS}}}gear_ratio", value=fmt(motor.gear_ratio))
    ET.SubElement(
        actuator, f"{{{DRAKE_NS}}}rotor_inertia",
        value=fmt(motor.rotor_inertia + motor.gear_inertia),
    )


def build_urdf(model: Model, source_note: str) -> ET.Element:
    """The URDF ``<robot>`` element of ``model`` (see the module docstring)."""
    ET.register_namespace("drake", DRAKE_NS)
    frames = zero_pose_frames(model)
    robot = ET.Element("robot", name=ROBOT_NAME)
    robot.append(ET.Comment(f" Generated by tools/make_mighty_urdf.py from {source_note}; do not edit. "))
    for optic in model.optics.values():
        material = ET.SubElement(robot, "material", name=optic.name)
        ET.SubElement(material, "color", rgba=fmt(*optic.rgba))
    for link in model.links:  # parents come first in the ZTK order
        if link.parent is not None:
            _add_joint(robot, model, link, frames)
        _add_link(robot, model, link, frames)
    for link in model.links:
        if link.joint_type == "revolute":
            _add_transmission(robot, model, link)
    return robot


def urdf_text(data_dir: Path) -> str:
    """The URDF text generated from the reference data in ``data_dir``."""
    model = load_model(data_dir / "mighty.ztk")
    check_against_world_aligned(model, zero_pose_frames(model), data_dir / "links-world-aligned.txt")
    robot = build_urdf(model, "mighty.ztk (RoKi example model of the humanoid mighty)")
    ET.indent(robot, space="  ")
    return '<?xml version="1.0"?>\n' + ET.tostring(robot, encoding="unicode") + "\n"


def main(argv: list[str] | None = None) -> int:
    """Command line entry point; see the module docstring."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", dest="data_dir", type=Path, default=os.environ.get(DATA_ENV) or None,
                        help="folder with the authors' mighty.ztk and links-world-aligned.txt "
                             f"(default: the environment variable {DATA_ENV})")
    parser.add_argument("-o", "--output", type=Path, default=DEFAULT_OUTPUT,
                        help="URDF to write (default: models/mighty.urdf)")
    parser.add_argument("--check", action="store_true",
                        help="write nothing; exit 1 if the output differs from what would be written")
    args = parser.parse_args(argv)
    if args.data_dir is None:
        parser.error(f"--data: give the folder of the authors' model data of mighty (mighty.ztk), or set {DATA_ENV}")
    try:
        text = urdf_text(Path(args.data_dir))
    except (OSError, DataError) as error:
        print(f"make_mighty_urdf: {error}", file=sys.stderr)
        return 2
    if args.check:
        current = args.output.read_text() if args.output.exists() else None
        if current != text:
            print(f"make_mighty_urdf: {args.output} is out of date", file=sys.stderr)
            return 1
        return 0
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(text)
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
