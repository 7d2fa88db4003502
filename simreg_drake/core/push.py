"""Pushes: constant horizontal forces at the COM for a while (push recovery).

A :class:`Push` is a constant horizontal force (N, world x/y) applied from
``t_s`` for ``duration_s`` seconds.  :func:`push_force_at` sums the pushes
active at a time.  The Drake systems that apply them to a plant are in
:mod:`simreg_drake.plants.push`.
"""

import math
from dataclasses import dataclass

from ..errors import ConfigError

MAX_PUSH_FORCE_N = 1.0e4
"""Largest accepted force magnitude (N) of one push: beyond it a pendulum of a few kg is thrown
kilometres per second, which says a unit is wrong."""
MAX_PUSH_DURATION_S = 60.0
"""Longest accepted push (s)."""
TIME_EPS_S = 1e-9
"""Push windows are [t_s - eps, t_s + duration - eps): both ends move together, so a push that
starts and ends on the integrator's step grid is integrated with its exact impulse whatever the
rounding of the simulator's time."""


@dataclass(frozen=True)
class Push:
    """A constant horizontal force ``(fx_n, fy_n)`` (N, world frame) at the COM from ``t_s`` for ``duration_s`` (s)."""

    t_s: float
    fx_n: float
    fy_n: float
    duration_s: float

    def validate(self, name: str = "push") -> "Push":
        """Raises ConfigError naming the bad field and its accepted range."""
        for field, v in (("T", self.t_s), ("FX", self.fx_n), ("FY", self.fy_n), ("DURATION", self.duration_s)):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ConfigError(f"{name} {field}: must be a finite number, got {v!r}")
        if self.t_s < 0:
            raise ConfigError(f"{name} T: must be >= 0 s, got {self.t_s:g}")
        if not 0 < self.duration_s <= MAX_PUSH_DURATION_S:
            raise ConfigError(f"{name} DURATION: must be > 0 s and at most {MAX_PUSH_DURATION_S:g} s, "
                              f"got {self.duration_s:g}")
        if math.hypot(self.fx_n, self.fy_n) > MAX_PUSH_FORCE_N:
            raise ConfigError(f"{name} FX,FY: the force must be at most {MAX_PUSH_FORCE_N:g} N, got "
                              f"{math.hypot(self.fx_n, self.fy_n):g} N")
        return self

    @property
    def t_end_s(self) -> float:
        return self.t_s + self.duration_s

    @property
    def impulse_ns(self) -> float:
        """|F| * duration (N s)."""
        return math.hypot(self.fx_n, self.fy_n) * self.duration_s

    @property
    def direction_deg(self) -> float:
        """Direction of the force, degrees from +x (forward) toward +y (left), in [0, 360)."""
        return math.degrees(math.atan2(self.fy_n, self.fx_n)) % 360.0

    @classmethod
    def from_impulse(cls, t_s: float, impulse_ns: float, direction_deg: float, duration_s: float) -> "Push":
        """The push of ``impulse_ns`` (N s) in ``direction_deg`` (from +x toward +y) lasting ``duration_s``."""
        f = impulse_ns / duration_s
        a = math.radians(direction_deg)
        return cls(float(t_s), f * math.cos(a), f * math.sin(a), float(duration_s)).validate()


def parse_push(text: str) -> Push:
    """``"T,FX,FY,DURATION"`` (s, N, N, s) -> a validated :class:`Push`.

    Raises ConfigError (message starting ``--push``) naming the bad field.
    """
    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) != 4:
        raise ConfigError(f"--push: needs T,FX,FY,DURATION (s, N, N, s), 4 numbers, got {text!r}")
    values = []
    for field, p in zip(("T", "FX", "FY", "DURATION"), parts):
        try:
            values.append(float(p))
        except ValueError:
            raise ConfigError(f"--push {field}: must be a number, got {p!r} in {text!r}") from None
    return Push(*values).validate(name="--push")


def validate_pushes(pushes) -> tuple:
    """A tuple of validated pushes (any iterable of :class:`Push`)."""
    out = []
    for i, p in enumerate(pushes):
        if not isinstance(p, Push):
            raise ConfigError(f"pushes[{i}]: must be a Push, got {p!r}")
        out.append(p.validate(name=f"pushes[{i}]"))
    return tuple(out)


def push_force_at(pushes, t: float) -> tuple[float, float]:
    """Sum (N, N) of the forces of the pushes active at time ``t`` (s): t_s <= t < t_s + duration."""
    fx = fy = 0.0
    for p in pushes:
        if p.t_s - TIME_EPS_S <= t < p.t_s + p.duration_s - TIME_EPS_S:
            fx += p.fx_n
            fy += p.fy_n
    return fx, fy


