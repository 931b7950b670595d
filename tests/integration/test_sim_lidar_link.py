"""The lidar -> avoidance link of the simulator: message dropout and latency."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from bambi_fw.sim import (
    Box,
    Cylinder,
    EnvironmentParams,
    FcuParams,
    LidarParams,
    SimConfigError,
    SimParams,
    Setpoint,
    Simulator,
    World,
    avoidance_params_for,
)
from bambi_fw.sim._simcore import lib

# the south face of a wide wall is the plane north = 3 m
NEAR_WALL = World(boxes=(Box((3.5, 0.0, -5.0), (0.5, 50.0, 5.0)),), ground=False)
# the same wall 12 m ahead (outside the 6 m range at the start)
FAR_WALL = World(boxes=(Box((12.5, 0.0, -5.0), (0.5, 50.0, 5.0)),), ground=False)
EMPTY = World(ground=False)


def _params(lidar: LidarParams, seed: int = 7, gusts: bool = False) -> SimParams:
    env = EnvironmentParams(seed=seed, gust_std_m_s=0.5 if gusts else 0.0,
                            pos_noise_std_m=0.1 if gusts else 0.0)
    return SimParams(lidar=lidar, env=env, fcu=FcuParams(xy_vel_max_m_s=3.0))


def _spec_lidar(**kw: float) -> LidarParams:
    return replace(LidarParams.rplidar_thesis("spec"), **kw)


def _avoid(p: SimParams):  # type: ignore[no-untyped-def]
    return avoidance_params_for(p.fcu, p.vehicle, profile="spec", gain=1.5, approach_gain=1.0)


def test_dropout_one_means_the_module_never_ingests() -> None:
    # GIVEN a wall 2.6 m away (well inside the 6 m range), the spec module in the loop
    out = {}
    for drop in (0.0, 1.0):
        p = _params(_spec_lidar(dropout_prob=drop))
        sim = Simulator(p, NEAR_WALL, _avoid(p), start_pos_ned_m=(0.0, 0.0, -2.0))
        r = sim.run(None, 3.0, log_rate_hz=250.0)
        out[drop] = (r, sim.fcu_state(), sim.avoidance_report())
    r0, f0, rep0 = out[0.0]
    r1, f1, rep1 = out[1.0]
    # THEN with every message lost the sensor still scans, nothing reaches the module, the module
    # reports no data and adds no thrust, while without dropout it pushes away from the wall
    assert f1["lidar_scans"] == f0["lidar_scans"] == 60
    assert f1["lidar_lost"] == 60 and f1["lidar_delivered"] == 0
    assert f0["lidar_lost"] == 0 and f0["lidar_delivered"] == 60
    assert rep1["flags"] & lib.BF_AVOIDANCE_FLAG_NO_DATA
    assert np.all(r1.log["avoid_n"] == 0.0) and np.all(r1.log["avoid_e"] == 0.0)
    assert not rep0["flags"] & lib.BF_AVOIDANCE_FLAG_NO_DATA
    assert np.nanmin(r0.log["avoid_n"]) < -0.05  # pushed south, away from the wall


def test_long_dropout_runs_make_the_data_stale() -> None:
    # GIVEN 90 % dropout at 20 Hz: ten lost scans in a row (p = 0.35 per window) exceed the
    # module's 500 ms timeout
    p = _params(_spec_lidar(dropout_prob=0.9), seed=3)
    sim = Simulator(p, NEAR_WALL, _avoid(p), start_pos_ned_m=(0.0, 0.0, -2.0))
    flags = []
    for _ in range(400):
        sim.step(0.02)
        flags.append(int(sim.avoidance_report()["flags"]))
    f = sim.fcu_state()
    # THEN the module flags stale data some of the time and fresh data some of the time
    stale = [bool(x & lib.BF_AVOIDANCE_FLAG_STALE) for x in flags]
    assert 0 < sum(stale) < len(stale)
    assert f["lidar_lost"] + f["lidar_delivered"] == f["lidar_scans"]


@pytest.mark.parametrize("prob", [0.1, 0.3, 0.5])
def test_dropout_loses_about_p_of_the_scans(prob: float) -> None:
    # GIVEN a 100 Hz scanner for 30 s (3000 scans), independent losses with probability p
    lidar = _spec_lidar(scan_rate_hz=100.0, dropout_prob=prob)
    p = _params(lidar, seed=11)
    sim = Simulator(p, EMPTY, _avoid(p))
    sim.run(None, 30.0, log_rate_hz=1.0)
    f = sim.fcu_state()
    n, k = f["lidar_scans"], f["lidar_lost"]
    # THEN the loss count lies within 4 binomial standard deviations of n p
    assert n == 3000 and k + f["lidar_delivered"] == n
    assert abs(k - n * prob) <= 4.0 * math.sqrt(n * prob * (1.0 - prob)), (k, n * prob)
    # and it is a function of the seed
    again = Simulator(p, EMPTY, _avoid(p))
    again.run(None, 30.0, log_rate_hz=1.0)
    assert again.fcu_state()["lidar_lost"] == k


def test_dropout_does_not_change_the_noise_of_a_seed() -> None:
    # GIVEN gusts and estimator noise, and no obstacle (the module adds nothing either way)
    runs = []
    for drop in (0.0, 0.4):
        p = _params(_spec_lidar(dropout_prob=drop), seed=5, gusts=True)
        sim = Simulator(p, EMPTY, _avoid(p))
        runs.append(sim.run(None, 5.0))
    # THEN the dropout draws come from their own stream: the flights are identical
    assert np.array_equal(runs[0].vec("pos"), runs[1].vec("pos"))
    assert np.array_equal(runs[0].vec("wind"), runs[1].vec("wind"))


def _first_reaction(latency_s: float) -> tuple[float, np.ndarray, np.ndarray]:
    p = _params(_spec_lidar(latency_s=latency_s), seed=2)
    sim = Simulator(p, FAR_WALL, _avoid(p), start_pos_ned_m=(0.0, 0.0, -2.0),
                    start_vel_ned_m_s=(3.0, 0.0, 0.0))
    sim.set_setpoint(Setpoint(pos_ned_m=(30.0, 0.0, -2.0), yaw_rad=0.0))
    r = sim.run(None, 6.0, log_rate_hz=250.0)
    hit = np.flatnonzero(np.hypot(r.log["avoid_n"], r.log["avoid_e"]) > 0.0)
    assert hit.size, "the module never reacted"
    return float(r.t_s[hit[0]]), r.t_s, r.vec("pos")


@pytest.mark.parametrize("latency_s", [0.06, 0.2])
def test_latency_delays_the_first_reaction_by_the_latency(latency_s: float) -> None:
    # GIVEN the same seed and approach at 3 m/s towards a wall, with and without latency
    t0, t, pos0 = _first_reaction(0.0)
    tl, _, posl = _first_reaction(latency_s)
    # THEN the first avoidance thrust comes exactly the latency later (FCU ticks are 4 ms and the
    # latency is a multiple of them), and the flights are identical until the first reaction
    assert tl - t0 == pytest.approx(latency_s, abs=1e-9)
    before = t < t0
    assert before.sum() > 100
    assert np.array_equal(pos0[before], posl[before])


def _bearing_error(latency_s: float) -> float:
    # hover with a pole due north, 3 m away, while the yaw turns through 90 degrees
    pole = World(cylinders=(Cylinder((3.3, 0.0, 0.0), 0.3, 8.0),), ground=False)
    p = _params(_spec_lidar(latency_s=latency_s), seed=4)
    sim = Simulator(p, pole, _avoid(p), start_pos_ned_m=(0.0, 0.0, -2.0))
    sim.set_setpoint(Setpoint(pos_ned_m=(0.0, 0.0, -2.0), yaw_rad=math.pi / 2))
    worst = 0.0
    for _ in range(60):
        sim.step(0.01)
        rep = sim.avoidance_report()
        if rep["flags"] & lib.BF_AVOIDANCE_FLAG_BEARING_VALID:
            s = sim.state
            true = math.atan2(-s.pos_ned_m[1], 3.3 - s.pos_ned_m[0])
            err = math.remainder(rep["obstacle_bearing_rad"] - true, 2 * math.pi)
            worst = max(worst, abs(err))
    return worst


def test_latency_scans_are_rotated_with_the_yaw_at_delivery() -> None:
    # GIVEN a pole due north and the vehicle yawing at up to ~200 deg/s
    # THEN without latency the module's obstacle bearing stays within the 9.2 deg beam spacing,
    # with 0.15 s of latency the scan is rotated by the later yaw and the bearing is off by tens
    # of degrees (the yaw turned while the scan was in flight)
    assert math.degrees(_bearing_error(0.0)) < 10.0
    assert math.degrees(_bearing_error(0.15)) > 20.0


@pytest.mark.parametrize(
    "make, field",
    [
        (lambda: LidarParams(dropout_prob=1.5), "dropout_prob"),
        (lambda: LidarParams(dropout_prob=-0.1), "dropout_prob"),
        (lambda: LidarParams(dropout_prob=math.nan), "dropout_prob"),
        (lambda: LidarParams(latency_s=-0.01), "latency_s"),
        (lambda: LidarParams(latency_s=math.inf), "latency_s"),
        (lambda: LidarParams(latency_s=0.9), "latency_s"),  # 18 scans at 20 Hz, queue 16
    ],
)
def test_bad_link_values_name_the_field(make, field) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(SimConfigError, match=field):
        make()


def test_the_c_core_rejects_what_the_python_check_lets_through() -> None:
    # 16 scan periods exactly passes the Python bound, but one physics step more than the queue
    # holds once rounded onto the grid: the C check refuses it and the error names the field
    edge = LidarParams(latency_s=16 / 20.0)
    with pytest.raises(SimConfigError, match="latency_s"):
        Simulator(SimParams(lidar=edge), EMPTY, None)
    Simulator(SimParams(lidar=LidarParams(latency_s=16 / 20.0 - 0.001)), EMPTY, None)
    # a dropout probability smuggled past the dataclass check is refused by the C core
    bad = LidarParams()
    object.__setattr__(bad, "dropout_prob", 2.0)
    with pytest.raises(SimConfigError, match="dropout_prob"):
        Simulator(SimParams(lidar=bad), EMPTY, None)
