"""DWB's choice of the cheapest rollout: Σ scale · critic, with exact pruning.

Why a module of its own: the DWB loop never names a critic, so the one place that combines
critics must treat them all alike. Totals are the left fold of the critics' scaled scores in
list order; a rollout with an infinite (or NaN) term is illegal.
"""

from __future__ import annotations

import numpy as np

__all__ = ["choose"]

CANDIDATES = 32  # rollouts whose upper bounds bound the best total (pruning 1)


def _fold(parts: list[np.ndarray]) -> np.ndarray:
    total = parts[0]
    for p in parts[1:]:
        total = total + p
    return total


def _scaled(scale: float, score: np.ndarray) -> np.ndarray:
    return score if scale == 1.0 else scale * score  # x · 1.0 is x: the same numbers, no copy


def _tolerance(bound: float) -> float:
    return 1e-9 * max(1.0, abs(bound))


def choose(critics: list, rollouts, prune: bool = True) -> tuple[int | None, dict[str, float]]:
    """The position in ``rollouts`` of the cheapest legal rollout (None when none is legal)
    and each critic's raw score there, by critic name.

    With ``prune`` critics that have ``bounds`` (and ``minimum``) are scored exactly only
    where they can still matter, in two exact steps: (1) the others' total plus every bounded
    critic's ``minimum`` is a lower bound of a rollout's total; the upper bounds of the
    :data:`CANDIDATES` rollouts with the smallest such bound bound the best total, and
    rollouts whose lower bound exceeds it are dropped; (2) the bounded critics' ``bounds``
    then bound the rest, and rollouts whose lower bound exceeds the smallest upper bound are
    dropped. The survivors are scored exactly, so the choice is the one the full computation
    makes (ties: the lowest position).
    """
    n = len(rollouts)
    bounded = {i for i, c in enumerate(critics) if prune and hasattr(c, "bounds")}
    raw: dict[int, np.ndarray] = {}
    scaled: dict[int, np.ndarray] = {}
    known = None
    for i, c in enumerate(critics):
        if i in bounded:
            continue
        raw[i] = c.score(rollouts)
        scaled[i] = _scaled(c.scale, raw[i])
        known = scaled[i] if known is None else known + scaled[i]
    if known is None:
        known = np.zeros(n)
    finite = np.isfinite(known)
    every = bool(finite.all())
    legal = np.arange(n) if every else np.flatnonzero(finite)
    if not len(legal):
        return None, {}
    if not bounded:
        total = _fold([scaled[i][legal] for i in range(len(critics))]) if critics else known[legal]
        best = int(legal[np.argmin(total)])
        return best, {c.name: float(raw[i][best]) for i, c in enumerate(critics)}

    pool = rollouts if every else rollouts.take(legal)
    base = known if every else known[legal]  # (never written to)

    def exact(sub, at: np.ndarray) -> tuple[np.ndarray, dict[int, np.ndarray]]:
        """Totals of ``sub``, the rollouts at positions ``at`` of ``pool``."""
        here: dict[int, np.ndarray] = {}
        parts = []
        where = legal[at]
        for i, c in enumerate(critics):
            if i in bounded:
                here[i] = c.score(sub)
                parts.append(_scaled(c.scale, here[i]))
            else:
                parts.append(scaled[i][where])
        return _fold(parts), here

    alive = np.arange(len(legal))
    floors = [getattr(critics[i], "minimum", None) for i in bounded]
    if len(legal) > 4 * CANDIDATES and None not in floors:  # pruning 1
        floor = base + sum(critics[i].scale * m for i, m in zip(bounded, floors))
        candidates = np.sort(np.argpartition(floor, CANDIDATES)[:CANDIDATES])
        few = pool.take(candidates)
        upper = base[candidates].copy()
        for i in bounded:
            upper += critics[i].scale * critics[i].bounds(few)[1]
        bound = float(upper.min())
        alive = np.flatnonzero(floor <= bound + _tolerance(bound))
    sub = pool.take(alive)  # pruning 2
    lower = base[alive].copy()
    upper = lower.copy()
    for i in bounded:
        lo, hi = critics[i].bounds(sub)
        lower += critics[i].scale * lo
        upper += critics[i].scale * hi
    best_upper = float(upper.min())
    kept = np.flatnonzero(lower <= best_upper + _tolerance(best_upper))
    keep = alive[kept]
    total, here = exact(sub.take(kept), keep)  # a subset of sub: the bounds' vertices carry over
    j = int(np.argmin(total))
    if not np.isfinite(total[j]):
        return None, {}
    best = int(legal[keep[j]])
    scores = {}
    for i, c in enumerate(critics):
        scores[c.name] = float(here[i][j] if i in bounded else raw[i][best])
    return best, scores
