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


def paired(a: Iterable[float], b: Iterable[float]) -> dict:
    """Per-pair differences a − b: ``{"mean", "sd", "ci95", "n", "t_p", "wilcoxon_p"}``.

    Pairs with a non-finite side are dropped. ``t_p`` is the two-sided paired t-test's
    p-value (scipy ``ttest_rel``), ``wilcoxon_p`` the signed-rank test's (None when every
    difference is zero or there are fewer than two pairs).
    """
    pairs = [
        (float(x), float(y))
        for x, y in zip(a, b)
        if x is not None and y is not None and math.isfinite(float(x)) and math.isfinite(float(y))
    ]
    diffs = [x - y for x, y in pairs]
    out = summarize(diffs)
    out["t_p"] = out["wilcoxon_p"] = None
    if len(diffs) >= 2 and any(d != 0.0 for d in diffs):
        import warnings

        from scipy import stats  # lazy: heavy

        xs, ys = zip(*pairs)
        with warnings.catch_warnings():  # constant differences: scipy warns, the p-value is still defined
            warnings.simplefilter("ignore", RuntimeWarning)
            warnings.simplefilter("ignore", UserWarning)
            t = stats.ttest_rel(xs, ys)
            w = stats.wilcoxon(diffs)
        out["t_p"] = _r(float(t.pvalue)) if math.isfinite(float(t.pvalue)) else None
        out["wilcoxon_p"] = _r(float(w.pvalue)) if math.isfinite(float(w.pvalue)) else None
    return out
