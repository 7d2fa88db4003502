"""The constants of a MultibodyPlant's tree for the compiled kernels of :mod:`simreg_drake.core.kinematic_tree`.

:func:`kinematic_tree` reads, once, what Drake's ``MultibodyPlant`` knows of
mighty (joint frames and axes, masses, inertias, the actuators' reflected
inertias, gravity) into a :class:`~simreg_drake.core.kinematic_tree.KinematicTree`;
:func:`tree_frame` locates a frame on it.  The kernels then compute at any q
what the plant's ``Calc*`` calls give (a test compares them at random states).
"""

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

from ..core.kinematic_tree import FLOATING, REVOLUTE, WELD, KinematicTree
from ..errors import ConfigError

_KINDS = {"quaternion_floating": FLOATING, "revolute": REVOLUTE, "weld": WELD}


class TreeIndex:
    """Drake body index -> the tree's body index (parents first), for :func:`tree_frame`."""

    def __init__(self, order):
        self.order = list(order)
        self._of = {int(b): i for i, b in enumerate(self.order)}

    def __getitem__(self, drake_body_index) -> int:
        return self._of[int(drake_body_index)]


def kinematic_tree(plant: MultibodyPlant) -> tuple[KinematicTree, TreeIndex]:
    """(the tree of every body but the world, its body index) of a finalized plant, at its default parameters.

    The plant's joints must be a quaternion floating base, revolute joints
    and welds (mighty's); q and v keep the plant's layout.

    Raises:
        ConfigError: the plant is not finalized, or has another kind of joint.
    """
    if not plant.is_finalized():
        raise ConfigError("kinematic_tree needs a finalized MultibodyPlant")
    world = int(plant.world_body().index())
    inboard = {}
    for i in plant.GetJointIndices():
        joint = plant.get_joint(i)
        if joint.type_name() not in _KINDS:
            raise ConfigError(f"kinematic_tree: joint {joint.name()!r} is a {joint.type_name()} joint; "
                              f"only {tuple(_KINDS)} are supported")
        inboard[int(joint.child_body().index())] = joint
    children = {}
    for child, joint in inboard.items():
        children.setdefault(int(joint.parent_body().index()), []).append(child)
    order, frontier = [], sorted(children.get(world, []))
    while frontier:  # breadth first from the world: parents before children
        b = frontier.pop(0)
        order.append(b)
        frontier += sorted(children.get(b, []))
    index = TreeIndex(order)
    nb = len(order)
    parent = np.full(nb, -1, dtype=np.int64)
    kind = np.zeros(nb, dtype=np.int64)
    q_start = np.full(nb, -1, dtype=np.int64)
    v_start = np.full(nb, -1, dtype=np.int64)
    R_PF, p_PF = np.zeros((nb, 3, 3)), np.zeros((nb, 3))
    R_MC, p_MC = np.zeros((nb, 3, 3)), np.zeros((nb, 3))
    axis = np.zeros((nb, 3))
    mass, com, inertia = np.zeros(nb), np.zeros((nb, 3)), np.zeros((nb, 3, 3))
    for i, b in enumerate(order):
        joint = inboard[b]
        P = int(joint.parent_body().index())
        parent[i] = -1 if P == world else index[P]
        kind[i] = _KINDS[joint.type_name()]
        if kind[i] != WELD:
            q_start[i], v_start[i] = joint.position_start(), joint.velocity_start()
        X_PF = joint.frame_on_parent().GetFixedPoseInBodyFrame()
        X_MC = joint.frame_on_child().GetFixedPoseInBodyFrame().inverse()
        R_PF[i], p_PF[i] = X_PF.rotation().matrix(), X_PF.translation()
        R_MC[i], p_MC[i] = X_MC.rotation().matrix(), X_MC.translation()
        if kind[i] == REVOLUTE:
            axis[i] = joint.revolute_axis()
        elif kind[i] == WELD:
            # A weld's frame M sits at X_FM = X_FJ in F; fold it into the body frame's pose in M.
            X_FM = joint.X_FM()
            X = X_FM.multiply(X_MC)
            R_MC[i], p_MC[i] = X.rotation().matrix(), X.translation()
        body = plant.get_body(joint.child_body().index())
        M = body.default_spatial_inertia()
        mass[i] = M.get_mass()
        if mass[i] > 0.0:
            com[i] = M.get_com()
            inertia[i] = M.Shift(M.get_com()).CalcRotationalInertia().CopyToFullMatrix3()
    reflected = np.zeros(plant.num_velocities())
    for a in plant.GetJointActuatorIndices():
        actuator = plant.get_joint_actuator(a)
        reflected[actuator.joint().velocity_start()] += actuator.default_reflected_inertia()
    tree = KinematicTree(parent, kind, q_start, v_start, R_PF, p_PF, axis, R_MC, p_MC, mass, com, inertia,
                         reflected, np.array(plant.gravity_field().gravity_vector(), dtype=float),
                         int(plant.num_positions()), int(plant.num_velocities()))
    return tree, index


def tree_frame(plant: MultibodyPlant, index: TreeIndex, frame) -> tuple[int, np.ndarray, np.ndarray]:
    """(tree body, R_BF (3, 3), p_BF (3,) m) of a plant frame: its body on the tree and its pose there."""
    X_BF = frame.GetFixedPoseInBodyFrame()
    return index[frame.body().index()], X_BF.rotation().matrix().copy(), X_BF.translation().copy()
