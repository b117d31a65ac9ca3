"""Summary statistics of trial results: mean, sd and a t-distribution 95 % confidence interval.

Why a separate module: experiments, reaction-time benchmarks and plots all summarise lists
of floats the same way, and scipy (heavy) must only be imported when a summary is made.
"""

from __future__ import annotations

import math
from collections.abc import Iterable


def summarize(values: Iterable[float]) -> dict:
    """``{"mean", "sd", "ci95": [lo, hi], "n"}`` of the finite values (sample sd, ddof 1).

    The interval is mean ± t(0.975, n−1)·sd/√n; with fewer than two values it collapses to
    the mean (there is no spread to estimate). Non-finite values are dropped and counted
    out of ``n``, so a failed trial's NaN does not poison the summary.
    """
    xs = [float(v) for v in values if v is not None and math.isfinite(float(v))]
    n = len(xs)
    if n == 0:
        return {"mean": None, "sd": None, "ci95": [None, None], "n": 0}
    mean = math.fsum(xs) / n
    if n < 2:
        return {"mean": _r(mean), "sd": 0.0, "ci95": [_r(mean), _r(mean)], "n": n}
    sd = math.sqrt(math.fsum((x - mean) ** 2 for x in xs) / (n - 1))
    from scipy import stats  # lazy: heavy

    half = float(stats.t.ppf(0.975, n - 1)) * sd / math.sqrt(n)
    return {"mean": _r(mean), "sd": _r(sd), "ci95": [_r(mean - half), _r(mean + half)], "n": n}


def percentile(values: Iterable[float], q: float) -> float:
    """Linear-interpolation percentile (numpy's default) without importing numpy."""
    xs = sorted(float(v) for v in values)
    if not xs:
        return float("nan")
    pos = (len(xs) - 1) * q / 100.0
    lo = math.floor(pos)
    hi = min(lo + 1, len(xs) - 1)
    return xs[lo] + (xs[hi] - xs[lo]) * (pos - lo)


def median(values: Iterable[float]) -> float:
    return percentile(values, 50.0)


def _r(x: float) -> float:
    """Round for JSON: enough digits to be exact for comparisons, stable across runs."""
    return round(x, 9)
