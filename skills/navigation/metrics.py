"""Trial metrics of the study, as pure functions over recorded samples.

Why pure functions: every metric can then be checked on a hand-made trajectory whose
answer is known, independently of the simulator. The simulation only records
:class:`Sample` rows at 10 Hz (plus collision onsets) and calls :func:`compute_metrics`.

Definitions (the correct ones, plus the authors' costmap variants):

* tau: navigation time, last minus first sample time;
* d_t: distance travelled, sum of |dp| between consecutive samples;
* d_min: true minimum robot-person distance (centre to centre), with both moving
  linearly between samples (the closest approach inside each interval counts);
* Psi personal / intimate (Euclidean): % of sampled time with the nearest person at a
  distance in [intimate radius, 1.2) / below the intimate radius, where the intimate
  radius is the person's *current* one (it grows or shrinks on dialog requests);
* Psi costmap variant: % of samples with the social-layer cost under the robot centre in
  0 < c < 250 (personal) / c >= 250 (intimate), as the authors' scripts computed it;
* accumulated social cost: running sum of c * dt (a time series and its total);
* time not moving: sampled time during which the robot's speed was below 0.01 m/s;
* path irregularity: total absolute heading change per metre travelled (rad/m);
* collisions: number of contact onsets; success: the navigation's verdict.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Sequence

PERSONAL_RADIUS = 1.2
COSTMAP_INTIMATE = 250
STILL_SPEED = 0.01


@dataclass(slots=True)
class Sample:
    """One 10 Hz record: robot pose, nearest person (position, current intimate radius), social cost."""

    t: float
    x: float
    y: float
    yaw: float
    person_x: float = math.inf
    person_y: float = math.inf
    intimate_radius: float = 0.45
    social_cost: int = 0
    person_id: str | None = None  # which person is the nearest (segments join only the same one)

    @property
    def person_distance(self) -> float:
        if math.isinf(self.person_x):
            return math.inf
        return math.hypot(self.x - self.person_x, self.y - self.person_y)


def navigation_time(samples: Sequence[Sample]) -> float:
    return samples[-1].t - samples[0].t if len(samples) >= 2 else 0.0


def distance_travelled(samples: Sequence[Sample]) -> float:
    return sum(math.hypot(b.x - a.x, b.y - a.y) for a, b in zip(samples, samples[1:]))


def _segment_min(a: Sample, b: Sample) -> float:
    """Closest approach of robot and person moving linearly from sample a to sample b."""
    rx0, ry0 = a.x - a.person_x, a.y - a.person_y
    rx1, ry1 = b.x - b.person_x, b.y - b.person_y
    dx, dy = rx1 - rx0, ry1 - ry0
    den = dx * dx + dy * dy
    s = 0.0 if den == 0.0 else min(max(-(rx0 * dx + ry0 * dy) / den, 0.0), 1.0)
    return math.hypot(rx0 + s * dx, ry0 + s * dy)


def min_distance(samples: Sequence[Sample]) -> float:
    """True minimum centre-to-centre distance (linear motion between samples)."""
    best = min((s.person_distance for s in samples), default=math.inf)
    for a, b in zip(samples, samples[1:]):
        if a.person_id == b.person_id and not (math.isinf(a.person_x) or math.isinf(b.person_x)):
            best = min(best, _segment_min(a, b))
    return best


def _weights(samples: Sequence[Sample]) -> list[float]:
    """Each sample stands for the time until the next one (the last for the mean period)."""
    if len(samples) < 2:
        return [1.0] * len(samples)
    dts = [b.t - a.t for a, b in zip(samples, samples[1:])]
    return dts + [sum(dts) / len(dts)]


def psi_euclidean(samples: Sequence[Sample], personal_radius: float = PERSONAL_RADIUS) -> tuple[float, float]:
    """(% personal, % intimate) of time by distance; intimate uses each sample's current radius."""
    w = _weights(samples)
    total = sum(w)
    if total <= 0:
        return 0.0, 0.0
    personal = sum(wi for wi, s in zip(w, samples) if s.intimate_radius <= s.person_distance < personal_radius)
    intimate = sum(wi for wi, s in zip(w, samples) if s.person_distance < s.intimate_radius)
    return 100.0 * personal / total, 100.0 * intimate / total


def psi_costmap(samples: Sequence[Sample], intimate_cost: int = COSTMAP_INTIMATE) -> tuple[float, float]:
    """(% personal, % intimate) of time by the social-layer cost under the robot (authors' variant)."""
    w = _weights(samples)
    total = sum(w)
    if total <= 0:
        return 0.0, 0.0
    personal = sum(wi for wi, s in zip(w, samples) if 0 < s.social_cost < intimate_cost)
    intimate = sum(wi for wi, s in zip(w, samples) if s.social_cost >= intimate_cost)
    return 100.0 * personal / total, 100.0 * intimate / total


def accumulated_cost_series(samples: Sequence[Sample]) -> list[tuple[float, float]]:
    """(t, sum of c * dt up to t): left Riemann sum of the social cost under the robot."""
    out = []
    acc = 0.0
    for i, s in enumerate(samples):
        if i:
            prev = samples[i - 1]
            acc += prev.social_cost * (s.t - prev.t)
        out.append((s.t, acc))
    return out


def time_not_moving(samples: Sequence[Sample], speed_threshold: float = STILL_SPEED) -> float:
    total = 0.0
    for a, b in zip(samples, samples[1:]):
        dt = b.t - a.t
        if dt > 0 and math.hypot(b.x - a.x, b.y - a.y) / dt < speed_threshold:
            total += dt
    return total


def path_irregularity(samples: Sequence[Sample]) -> float:
    """Sum of |heading change| per metre travelled (0 for a straight line)."""
    d = distance_travelled(samples)
    if d <= 0:
        return 0.0
    turn = 0.0
    for a, b in zip(samples, samples[1:]):
        turn += abs(math.atan2(math.sin(b.yaw - a.yaw), math.cos(b.yaw - a.yaw)))
    return turn / d


@dataclass(slots=True)
class TrialMetrics:
    success: bool
    tau: float
    d_t: float
    d_min: float
    psi_personal: float
    psi_intimate: float
    psi_personal_costmap: float
    psi_intimate_costmap: float
    accumulated_cost: float
    time_not_moving: float
    path_irregularity: float
    collisions: int
    cost_series: list[tuple[float, float]] = field(default_factory=list, repr=False)

    def to_dict(self, series: bool = False) -> dict:
        d = asdict(self)
        if not series:
            d.pop("cost_series")
        return d


def compute_metrics(samples: Sequence[Sample], collisions: int = 0, success: bool = True) -> TrialMetrics:
    pp, pi = psi_euclidean(samples)
    cp, ci = psi_costmap(samples)
    series = accumulated_cost_series(samples)
    return TrialMetrics(
        success=success,
        tau=navigation_time(samples),
        d_t=distance_travelled(samples),
        d_min=min_distance(samples),
        psi_personal=pp,
        psi_intimate=pi,
        psi_personal_costmap=cp,
        psi_intimate_costmap=ci,
        accumulated_cost=series[-1][1] if series else 0.0,
        time_not_moving=time_not_moving(samples),
        path_irregularity=path_irregularity(samples),
        collisions=collisions,
        cost_series=series,
    )
