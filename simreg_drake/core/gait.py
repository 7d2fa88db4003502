"""The gait state and the support as named vectors (section III).

:class:`GaitState` is the discrete state of the support-state / goal-state
transition and what it publishes on its ``gait_state`` port; :class:`Support`
is the ``support`` port's vector (the feet and which of them are grounded).
Both are ``typing.NamedTuple`` s: read a port's value or a logged row as
``GaitState(*row)`` and its fields by name (``g.phase``, ``g.ref_x``); the
1 kHz blocks read them at tuple speed (Drake's ``namedview`` reads through a
property chain about twice as slow) and build new ones with ``_replace``.
Positions are world x/y in metres.
"""

import functools
from typing import NamedTuple

import numpy as np

from .heading import Pose2, posed_support_region
from .polygon import convex_hull, polygon_edges, sole_polygon

DOUBLE, SINGLE = 0.0, 1.0
"""``GaitState.phase``: double support, single support (a kicking foot in the air)."""
LEFT, RIGHT = 0, 1
"""Foot indices: ``GaitState.pivot`` and every (left, right) pair."""
WALKING, STOPPING, SETTLED = 0.0, 1.0, 2.0
"""``GaitState.stage``: walking; stopping (the last step done, the COM still moving); settled."""
FOOT_NAMES = ("left", "right")


class GaitState(NamedTuple):
    """The state of the coupled support-state / goal-state transition (section III)."""

    phase: float
    """:data:`DOUBLE` or :data:`SINGLE`."""
    pivot: float
    """The pivoting foot, :data:`LEFT` or :data:`RIGHT` (the kicking foot is the other)."""
    left_x: float
    """Where the left foot stands (its last touchdown; in the air, its lift-off spot)."""
    left_y: float
    right_x: float
    """Where the right foot stands."""
    right_y: float
    kick0_x: float
    """p_K0: the kicking foot's position at lift-off (eq. 9-10)."""
    kick0_y: float
    radius: float
    """|x_S - x_K0 + s| (m), the landing radius of eq. (10)."""
    steps_done: float
    """Touchdowns so far."""
    stage: float
    """:data:`WALKING`, :data:`STOPPING` or :data:`SETTLED`."""
    ref_x: float
    """Referential COM of eq. (11) set at the last transition (before any swing blend)."""
    ref_y: float
    liftoff_t: float = 0.0
    """Beyond the paper (adaptive stepping): time of the last lift-off (s)."""
    recovery: float = 0.0
    """Beyond the paper: 1 while the swing under way is a recovery step (not one of the walk's ``steps``)."""
    recovery_steps: float = 0.0
    """Beyond the paper: recovery touchdowns so far (not counted in ``steps_done``)."""
    capture: float = 0.0
    """Beyond the paper: 1 while the swing under way was started by the recovery rule (it goes for the
    capture point and lands once the support covers it)."""
    # --- walk-anywhere (docs/walk_anywhere.md); all 0 in the paper's straight walk ---
    commanded: float = 0.0
    """1 when a ``walk_command`` drives the walk (the realigned rules of walk-anywhere), 0 for the paper."""
    left_yaw: float = 0.0
    """The left sole's yaw (rad, from +x toward +y) where it stands; kept continuous, never wrapped."""
    right_yaw: float = 0.0
    """The right sole's yaw (rad)."""
    kick0_yaw: float = 0.0
    """The kicking sole's yaw at lift-off (rad)."""
    landing_x: float = 0.0
    """Walk-anywhere: the planned landing pose of the swing under way (m, m, rad)."""
    landing_y: float = 0.0
    landing_yaw: float = 0.0
    stride_u: float = 0.0
    """Walk-anywhere: eq. (11)'s s of this step in the pivot's heading frame (m): forward ..."""
    stride_w: float = 0.0
    """... and leftward (the lateral part of a leading side step dropped)."""
    t_touchdown: float = 0.0
    """Walk-anywhere: time of the last touchdown (s)."""
    last_step_s: float = 0.0
    """Walk-anywhere: the last step's duration, touchdown to touchdown (s; 0 before the first)."""
    arrival_t: float = 0.0
    """Beyond the paper (landing by descent): when the swing foot arrived over its landing point
    (theta of eq. 10 reached 1; s), 0 before it arrives and in double support."""

    @property
    def is_single(self) -> bool:
        return self.phase > 0.5

    @property
    def pivot_foot(self) -> int:
        return int(round(self.pivot))

    @property
    def kicking_foot(self) -> int:
        return 1 - self.pivot_foot

    def foot_xy(self, foot: int) -> tuple[float, float]:
        """Standing position (x, y) of foot :data:`LEFT` or :data:`RIGHT`."""
        return (self.left_x, self.left_y) if foot == LEFT else (self.right_x, self.right_y)

    @property
    def kick0_xy(self) -> tuple[float, float]:
        return self.kick0_x, self.kick0_y

    def grounded(self) -> tuple[bool, bool]:
        """(left on the ground, right on the ground)."""
        if not self.is_single:
            return True, True
        p = self.pivot_foot
        return p == LEFT, p == RIGHT

    def support(self) -> "Support":
        """The :class:`Support` of this state."""
        left, right = self.grounded()
        return Support(self.left_x, self.left_y, self.right_x, self.right_y, float(left), float(right),
                       self.left_yaw, self.right_yaw)

    @property
    def is_commanded(self) -> bool:
        return self.commanded > 0.5

    def foot_pose(self, foot: int) -> Pose2:
        """Standing pose (x, y, yaw) of foot :data:`LEFT` or :data:`RIGHT` (m, m, rad)."""
        if foot == LEFT:
            return Pose2(self.left_x, self.left_y, self.left_yaw)
        return Pose2(self.right_x, self.right_y, self.right_yaw)

    @property
    def kick0_pose(self) -> Pose2:
        return Pose2(self.kick0_x, self.kick0_y, self.kick0_yaw)

    @property
    def landing_pose(self) -> Pose2:
        return Pose2(self.landing_x, self.landing_y, self.landing_yaw)

    def with_pose(self, foot: int, pose) -> "GaitState":
        """A copy with foot ``foot`` standing at ``pose`` (x, y, yaw)."""
        if foot == LEFT:
            return self._replace(left_x=pose[0], left_y=pose[1], left_yaw=pose[2])
        return self._replace(right_x=pose[0], right_y=pose[1], right_yaw=pose[2])

    def support_label(self) -> str:
        """'double', 'left' or 'right': the soles on the ground."""
        return FOOT_NAMES[self.pivot_foot] if self.is_single else "double"

    def with_foot(self, foot: int, xy) -> "GaitState":
        """A copy with foot ``foot`` standing at ``xy``."""
        if foot == LEFT:
            return self._replace(left_x=xy[0], left_y=xy[1])
        return self._replace(right_x=xy[0], right_y=xy[1])

    def feet_midpoint(self) -> tuple[float, float]:
        return 0.5 * (self.left_x + self.right_x), 0.5 * (self.left_y + self.right_y)


GAIT_STATE_SIZE = len(GaitState._fields)


class Support(NamedTuple):
    """The soles and which are on the ground: the ``support`` port (m, world x/y; flags 1 or 0)."""

    left_x: float
    left_y: float
    right_x: float
    right_y: float
    left_down: float
    right_down: float
    left_yaw: float = 0.0
    """The soles' yaws (rad); 0 in the paper's straight walk."""
    right_yaw: float = 0.0

    def foot_pose(self, foot: int) -> Pose2:
        if foot == LEFT:
            return Pose2(self.left_x, self.left_y, self.left_yaw)
        return Pose2(self.right_x, self.right_y, self.right_yaw)

    def foot_xy(self, foot: int) -> tuple[float, float]:
        return (self.left_x, self.left_y) if foot == LEFT else (self.right_x, self.right_y)

    def grounded(self) -> tuple[bool, bool]:
        """(left on the ground, right on the ground)."""
        return self.left_down > 0.5, self.right_down > 0.5


SUPPORT_SIZE = len(Support._fields)


def support_region(support, toe: float, heel: float, side: float, toe_off=(0.0, 0.0),
                   toe_edge: float = 0.0) -> np.ndarray:
    """Convex hull (CCW, (n, 2), m) of the soles on the ground of a ``support`` vector (:class:`Support`).

    Beyond the paper: a grounded foot flagged in ``toe_off`` (left, right; its
    heel lifted) supports only along its toe edge, the segment ``toe_edge``
    ahead of its foot point, ``side`` to each side.
    """
    s = Support(*support)
    if s.left_yaw != 0.0 or s.right_yaw != 0.0:  # turned soles (walk-anywhere); at yaw 0 the paper's code
        return posed_support_region(s.foot_pose(LEFT), s.foot_pose(RIGHT), s.left_down > 0.5, s.right_down > 0.5,
                                    (toe, heel, side))
    corners = []
    for k, down in enumerate((s.left_down, s.right_down)):
        if down <= 0.5:
            continue
        x, y = s.foot_xy(k)
        if toe_off[k] > 0.5:
            corners.append(np.array([[x + toe_edge, y - side], [x + toe_edge, y + side]]))
        else:
            corners.append(sole_polygon((x, y), toe, heel, side))
    if not corners:
        raise ValueError("support: no sole on the ground")
    return convex_hull(np.vstack(corners))


@functools.lru_cache(maxsize=256)
def _support_region_edges(support: tuple, toe: float, heel: float, side: float, toe_off: tuple,
                          toe_edge: float) -> tuple:
    return polygon_edges(support_region(support, toe, heel, side, toe_off, toe_edge))


def support_region_edges(support, toe: float, heel: float, side: float, toe_off=(0.0, 0.0),
                         toe_edge: float = 0.0) -> tuple:
    """:func:`~simreg_drake.core.polygon.polygon_edges` of :func:`support_region`, memoised by value.

    A walk has a few dozen supports, each read at every tick of its phase;
    the memo of this pure function (bounded) rebuilds each hull once.
    ``support`` and ``toe_off`` sequences of floats (a port's ``tolist()``).
    """
    return _support_region_edges(tuple(support), toe, heel, side, tuple(toe_off), toe_edge)
