"""Layout of the gait-state vector shared by the transition, planner and swing blocks.

The support-state/goal-state transition (section III) keeps this vector as
its discrete state and publishes it on its ``gait_state`` port; the other
blocks read it by these indices.  Positions are world x/y in metres.
"""

import numpy as np

PHASE = 0
"""0: double support, 1: single support (a kicking foot in the air)."""
PIVOT = 1
"""0: left foot pivots, 1: right foot pivots (the kicking foot is the other)."""
LEFT_X, LEFT_Y, RIGHT_X, RIGHT_Y = 2, 3, 4, 5
"""Where each foot stands (its last touchdown); the swing foot's lift-off spot."""
KICK0_X, KICK0_Y = 6, 7
"""p_K0: the kicking foot's position at lift-off (eq. 9-10)."""
RADIUS = 8
"""|x_S - x_K0 + s| (m), the landing radius of eq. (10)."""
STEPS_DONE = 9
"""Touchdowns so far."""
STAGE = 10
"""0: walking, 1: stopping (last step done, COM still moving), 2: settled."""
REF_X, REF_Y = 11, 12
"""Referential COM of eq. (11) set at the last transition (before any swing blend)."""
SIZE = 13

DOUBLE, SINGLE = 0.0, 1.0
LEFT, RIGHT = 0, 1
WALKING, STOPPING, SETTLED = 0.0, 1.0, 2.0
FOOT_NAMES = ("left", "right")


def foot_xy(g: np.ndarray, foot: int) -> np.ndarray:
    """Standing position (x, y) of foot LEFT or RIGHT."""
    i = LEFT_X if foot == LEFT else RIGHT_X
    return g[i:i + 2]


def pivot(g: np.ndarray) -> int:
    return int(round(g[PIVOT]))


def kicking(g: np.ndarray) -> int:
    return 1 - pivot(g)


def is_single(g: np.ndarray) -> bool:
    return g[PHASE] > 0.5


def grounded(g: np.ndarray) -> tuple[bool, bool]:
    """(left on the ground, right on the ground)."""
    if not is_single(g):
        return True, True
    return (pivot(g) == LEFT, pivot(g) == RIGHT)


def support_label(g: np.ndarray) -> str:
    """'double', 'left' or 'right': the soles on the ground."""
    if not is_single(g):
        return "double"
    return FOOT_NAMES[pivot(g)]
