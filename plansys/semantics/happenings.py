"""What a happening is, for both of the validator's walks: times on a grid of 1e-9 s.

Times within half a grid step of one grid point are the same happening (plan files round
times; sums of durations carry float noise). A time's happening is the nearest grid point,
``floor(t * TICKS_PER_S + 0.5)``: an int, compared and sorted exactly. Why not
``round(t, 9)``: the same grid, but 235 ns per call against 34 ns here, and a 237-action
plan has 474 events (measured: 0.1 ms of a 0.55 ms validation).
"""

from __future__ import annotations

TIME_DIGITS = 9
TICKS_PER_S = 1e9
EPS = 10**-TIME_DIGITS  # an over-all condition holds up to (not including) its end's happening
DURATION_TOLERANCE = 1e-6  # a duration matches its constraint within this (plan files round times)
