"""The declared encounter parameter space and its deterministic sampler.

One encounter is drawn from ``numpy.random.default_rng(SeedSequence([seed, index]))``, so a
(seed, index) pair always gives the same encounter on any machine and in any order; both
profiles fly the same encounter for a given index (paired comparison).

Geometry (local NED, m): the obstacle's reference point is at north = east = 0 with its face
normal pointing to -north; the vehicle flies along heading ``approach_angle_deg`` (clockwise
from north) on a line shifted sideways by ``lateral_offset_m``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np

#: bump when the space or the encounter set-up changes (stored in campaign.json, checked on resume)
SPACE_VERSION = 4

OBSTACLE_TYPES = ("box", "cylinder", "wall", "corner", "lattice")
LIDAR_PRESETS = ("rplidar", "benewake")


@dataclass(frozen=True)
class SpaceBounds:
    """Declared ranges (uniform unless stated). Speeds m/s, lengths m, angles deg, rates Hz,
    times s.

    dropout_prob / latency_s act on the OBSTACLE_DISTANCE link between the lidar and the
    avoidance module (LidarParams.dropout_prob / latency_s): each scan lost with that
    probability, the others delivered that long after they were taken.
    """

    speed_m_s: tuple[float, float] = (1.0, 8.0)
    width_m: tuple[float, float] = (0.2, 6.0)
    approach_angle_deg: tuple[float, float] = (-45.0, 45.0)
    lateral_offset_frac: tuple[float, float] = (-0.8, 0.8)
    altitude_agl_m: tuple[float, float] = (1.5, 4.0)
    rplidar_rate_hz: tuple[float, float] = (5.0, 20.0)
    p_benewake: float = 0.3
    noise_std_m: tuple[float, float] = (0.0, 0.05)
    wind_m_s: tuple[float, float] = (0.0, 5.0)
    box_depth_m: tuple[float, float] = (0.5, 4.0)
    lattice_leg_radius_m: tuple[float, float] = (0.03, 0.08)
    dropout_prob: tuple[float, float] = (0.0, 0.5)
    latency_s: tuple[float, float] = (0.0, 0.3)
    obstacle_types: tuple[str, ...] = OBSTACLE_TYPES


DEFAULT_BOUNDS = SpaceBounds()

#: named spaces. "full": the whole declared space. The envelopes were read off the even indices
#: of the full campaign (version 4, seed 2026) for the spec profile, before its odd indices were
#: looked at, and are flown as fresh campaigns to check the spec goal of 0 collisions in 10,000
#: inside the envelope:
#: "envelope": solid obstacles (box, cylinder, wall), the RPLidar-like scanner (5-20 Hz), up to
#: 4 m/s, message latency up to 0.3 s and dropout up to 0.3 (above 0.3 the even-index edge drops
#: to 3.2 m/s; lattice towers and corners are outside, and so is the Benewake stepper, whose
#: edge falls to 1.2-2.3 m/s once dropout exceeds 0.1).
#: "envelope-benewake": the same obstacles and speeds with the Benewake stepper, dropout up to 0.1.
SPACES: dict[str, SpaceBounds] = {
    "full": DEFAULT_BOUNDS,
    "envelope": SpaceBounds(speed_m_s=(1.0, 4.0), obstacle_types=("box", "cylinder", "wall"),
                            p_benewake=0.0, dropout_prob=(0.0, 0.3)),
    "envelope-benewake": SpaceBounds(speed_m_s=(1.0, 4.0),
                                     obstacle_types=("box", "cylinder", "wall"), p_benewake=1.0,
                                     dropout_prob=(0.0, 0.1)),
}


@dataclass(frozen=True)
class Encounter:
    """One sampled encounter (all values fixed by (seed, index)).

    Attributes:
        index: encounter index in the campaign.
        speed_m_s: approach speed (initial speed and xy speed limit MPC_XY_VEL_MAX), m/s.
        obstacle: one of OBSTACLE_TYPES.
        width_m: extent across the approach: box face width, cylinder diameter, lattice base
            width; wall length = 4 + 4 width_m; corner arm length = 4 + 2 width_m, m.
        depth_m: box depth along the approach (box only, else 0), m.
        leg_radius_m: lattice leg radius (lattice only, else 0), m.
        approach_angle_deg: flight heading relative to the obstacle face normal, deg (halved
            for the corner, see encounter.approach_heading_deg).
        lateral_offset_m: east shift of the aim point along the obstacle face from its centre, m.
        altitude_agl_m: flight altitude above ground, m.
        lidar: "rplidar" (40 rays, 6 m) or "benewake" (36-step stepper, 8 m).
        scan_rate_hz: full scans per second, Hz.
        noise_std_m: lidar range noise, m.
        dropout_prob: probability that one scan message is lost on the way to the module.
        latency_s: scan age at delivery to the module, s (rounded to the 1 ms physics step).
        wind_n_m_s / wind_e_m_s: steady wind, NED, m/s (gusts: 10 % of the wind speed).
        sim_seed: seed of the simulator's noise processes.
    """

    index: int
    speed_m_s: float
    obstacle: str
    width_m: float
    depth_m: float
    leg_radius_m: float
    approach_angle_deg: float
    lateral_offset_m: float
    altitude_agl_m: float
    lidar: str
    scan_rate_hz: float
    noise_std_m: float
    dropout_prob: float
    latency_s: float
    wind_n_m_s: float
    wind_e_m_s: float
    sim_seed: int

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)

    @property
    def wind_m_s(self) -> float:
        return math.hypot(self.wind_n_m_s, self.wind_e_m_s)


ENCOUNTER_FIELDS = tuple(f.name for f in fields(Encounter))


def _u(rng: np.random.Generator, lohi: tuple[float, float]) -> float:
    return float(rng.uniform(lohi[0], lohi[1]))


def sample(seed: int, index: int, bounds: SpaceBounds | str = DEFAULT_BOUNDS) -> Encounter:
    """The encounter of (seed, index) in ``bounds`` (a SpaceBounds or a name in SPACES); the
    draw order below is part of SPACE_VERSION."""
    if isinstance(bounds, str):
        if bounds not in SPACES:
            raise ValueError(f"space: {bounds!r} is not one of {', '.join(SPACES)}")
        bounds = SPACES[bounds]
    if index < 0 or seed < 0:
        raise ValueError(f"seed and index must be >= 0, got seed={seed}, index={index}")
    rng = np.random.default_rng(np.random.SeedSequence([seed, index]))
    speed = _u(rng, bounds.speed_m_s)
    obstacle = bounds.obstacle_types[int(rng.integers(len(bounds.obstacle_types)))]
    width = _u(rng, bounds.width_m)
    depth = _u(rng, bounds.box_depth_m)
    leg = _u(rng, bounds.lattice_leg_radius_m)
    angle = _u(rng, bounds.approach_angle_deg)
    frac = _u(rng, bounds.lateral_offset_frac)
    alt = _u(rng, bounds.altitude_agl_m)
    benewake = bool(rng.uniform() < bounds.p_benewake)
    rate = _u(rng, bounds.rplidar_rate_hz)
    noise = _u(rng, bounds.noise_std_m)
    wind = _u(rng, bounds.wind_m_s)
    wind_dir = float(rng.uniform(0.0, 2.0 * math.pi))
    sim_seed = int(rng.integers(0, 2**62))
    # drawn last (space version 4), so the other fields of (seed, index) are those of version 3
    dropout = _u(rng, bounds.dropout_prob)
    latency = round(_u(rng, bounds.latency_s), 3)  # on the 1 ms physics grid, as flown
    # the lateral offset is a fraction of the half extent that the track aims at
    if obstacle in ("wall",):
        half = 0.5 * (4.0 + 4.0 * width)
    elif obstacle == "corner":
        half = 1.0  # aim into the corner, within +-0.8 m of its vertex
    else:
        half = 0.5 * width
    if obstacle == "lattice":
        width = max(width, 1.0)  # a tower base narrower than 1 m is not a lattice tower
    return Encounter(
        index=index, speed_m_s=speed, obstacle=obstacle, width_m=width,
        depth_m=depth if obstacle == "box" else 0.0,
        leg_radius_m=leg if obstacle == "lattice" else 0.0,
        approach_angle_deg=angle, lateral_offset_m=frac * half, altitude_agl_m=alt,
        lidar="benewake" if benewake else "rplidar",
        scan_rate_hz=100.0 / 36.0 if benewake else rate, noise_std_m=noise,
        dropout_prob=dropout, latency_s=latency,
        wind_n_m_s=wind * math.cos(wind_dir), wind_e_m_s=wind * math.sin(wind_dir),
        sim_seed=sim_seed)
