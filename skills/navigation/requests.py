"""The study's proxemic requests and what each does to a person's intimate radius.

Why a module of its own (standard library only): the dialog skill, the action executors,
the behaviour-tree leaves and the experiments' "preferred radius" all apply the same two
changes; written once here, they cannot drift apart, and importing them costs nothing.
"""

from __future__ import annotations

# "move away" grows the intimate radius by 0.2 m, "get close" shrinks it by 0.1 m.
RADIUS_DELTA: dict[str, float] = {"move_away": 0.2, "get_close": -0.1}
MIN_INTIMATE_RADIUS = 0.05  # m: "get close" never shrinks the zone below this


def adjusted_radius(radius: float, kind: str) -> float:
    """The intimate radius after one request of ``kind`` ("move_away" | "get_close")."""
    return max(radius + RADIUS_DELTA[kind], MIN_INTIMATE_RADIUS)
