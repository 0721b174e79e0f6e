"""Scenarios, the methods table and the metrics (fast checks; the full quick run is in test_reproduce)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import dlsik
from dlsik import DlsikError, ModelError, UnknownNameError
from dlsik.experiments.methods import BASE_NAMES, METHOD_NAMES, Parameters, get_method, get_run
from dlsik.experiments.metrics import METRIC_KEYS, band_masks, run_metrics
from dlsik.experiments.runner import run_method
from dlsik.experiments.scenarios import ALL_SCENARIOS, SCENARIOS, build_scenario, shoulder_radius, solve_pose

IRB2000_SCENARIOS = ("wrist", "shoulder", "wrist-shoulder", "wrist-end", "wrist-stay")


@pytest.fixture(scope="module")
def scenarios() -> dict:
    robot = dlsik.load_robot("irb2000")
    return {name: build_scenario(name, robot) for name in IRB2000_SCENARIOS}


def test_names() -> None:
    assert SCENARIOS == ("wrist", "shoulder", "wrist-shoulder", "elbow")
    assert ALL_SCENARIOS == SCENARIOS + ("wrist-end", "wrist-stay")
    assert BASE_NAMES == (
        "pinv",
        "dls-constant-small",
        "dls-constant-large",
        "dls-band-exact",
        "dls-band-online",
        "dls-band-online-1",
        "dls-band-isvd",
        "filtered",
        "filtered-1",
        "weighted",
        "velocity-bound",
    )
    assert len(METHOD_NAMES) == 4 * len(BASE_NAMES)
    run = get_run("pinv-open-limited")
    assert (run.method.name, run.feedback, run.limited, run.name) == (
        "pinv",
        False,
        True,
        "pinv-open-limited",
    )
    assert get_run("dls-band-online-1").feedback and not get_run("dls-band-online-1").limited


@pytest.mark.parametrize("name", IRB2000_SCENARIOS)
def test_start_configuration_solves_the_start_pose(scenarios: dict, name: str) -> None:
    sc = scenarios[name]
    T = sc.robot.fk(sc.q0)
    np.testing.assert_allclose(T, sc.trajectory.pose(0.0), atol=1e-12)
    assert sc.robot.within_limits(sc.q0)


def test_crossing_configurations_are_singular(scenarios: dict) -> None:
    def sv(name: str) -> np.ndarray:
        sc = scenarios[name]
        return np.linalg.svd(sc.robot.jacobian(sc.q_crossing), compute_uv=False)

    assert scenarios["wrist"].q_crossing[4] == 0.0 and sv("wrist")[-1] < 1e-12
    assert abs(shoulder_radius(scenarios["shoulder"].q_crossing)) < 1e-12 and sv("shoulder")[-1] < 1e-12
    ws = scenarios["wrist-shoulder"]
    s = sv("wrist-shoulder")  # shifted off the rank-4 point (q4 != 90 deg, q5 != 0): only r = 0
    assert abs(shoulder_radius(ws.q_crossing)) < 1e-12 and s[-1] < 1e-12 and 0.01 < s[-2] < 0.1
    unshifted = build_scenario("wrist-shoulder", ws.robot, q5_mid=0.0, q4_shift=0.0)
    s = np.linalg.svd(ws.robot.jacobian(unshifted.q_crossing), compute_uv=False)
    assert s[-1] < 1e-12 and s[-2] < 1e-12 and s[-3] > 0.1  # rank 4: both losses at once


def _crossing(rec: dlsik.Recording, eps: float) -> tuple[float, float]:
    """Smallest gap s5 - s6 along a run among the samples with both values below eps, and s6 there."""
    s5, s6 = rec.singular_values[:, -2], rec.singular_values[:, -1]
    both = np.flatnonzero(s5 < eps)
    k = both[np.argmin((s5 - s6)[both])]
    return float(s5[k] - s6[k]), float(s6[k])


def test_wrist_shoulder_values_cross_and_the_one_value_estimate_locks_on_the_wrong_one(
    scenarios: dict,
) -> None:
    sc, p = scenarios["wrist-shoulder"], Parameters()
    two = run_method(sc, "dls-band-online", p)
    gap, s = _crossing(two, p.eps_band)
    assert gap < 1e-2 * s and s < 0.5 * p.eps_band  # a genuine crossing (gap < 1 % of s) while both are small
    inverse = get_method("dls-band-online-1").build(p, sc)  # the estimator's state is read after the run
    one = dlsik.track(sc.robot, sc.trajectory, sc.q0, inverse=inverse, gain=(p.k_p, p.k_o), dt=p.dt,
                      limits=None)
    e1 = np.abs(one.sigma_min_est - one.sigma_min)
    e2 = np.abs(two.sigma_min_est - two.sigma_min)
    k = int(np.argmax(e1))
    assert e1[k] > 0.5 * one.sigma_min[k] and e1[k] > 1e4 * e2.max()  # stuck on the larger value
    assert one.sigma_min_est[k] == pytest.approx(one.singular_values[k, -2], rel=0.2)
    assert inverse.reseeds == 0  # a converged wrong eigenvector passes the residual self-check
    # the same line through the rank-4 configuration only meets an avoided crossing
    plain = build_scenario("wrist-shoulder", sc.robot, q5_mid=0.0, q4_shift=0.0)
    gap, s = _crossing(run_method(plain, "dls-band-online", p), p.eps_band)
    assert gap > 0.3 * s


def test_the_path_passes_the_singular_pose_at_the_miss(scenarios: dict) -> None:
    sc = scenarios["shoulder"]
    mid = sc.trajectory.pose(0.5 * sc.parameters["duration"])
    T_c = sc.robot.fk(sc.q_crossing)
    lateral = np.linalg.norm(mid[:3, 3] - T_c[:3, 3])
    assert abs(lateral - sc.parameters["miss"]) < 1e-12


def test_unknown_names_are_rejected() -> None:
    with pytest.raises(
        UnknownNameError,
        match=r"unknown scenario 'knee'; expected one of: wrist, shoulder, "
        r"wrist-shoulder, elbow, wrist-end, wrist-stay",
    ):
        build_scenario("knee")
    with pytest.raises(
        UnknownNameError, match=r"unknown method 'ik'; expected one of: pinv, dls-constant-small,"
    ):
        get_method("ik")
    with pytest.raises(UnknownNameError, match=r"unknown method 'pinv-closed'; expected one of: pinv, "):
        get_run("pinv-closed")
    with pytest.raises(ModelError, match=r"elbow singularity .* lies outside q3's range \[-60, 60\] deg"):
        build_scenario("elbow")
    with pytest.raises(
        UnknownNameError, match=r"unknown wrist parameter 'travel'; expected one of: sweep, miss"
    ):
        build_scenario("wrist", travel=0.1)


def test_metrics_and_band_masks(scenarios: dict) -> None:
    p = Parameters()
    rec = run_method(scenarios["wrist"], "dls-band-online", p)
    m = run_metrics(rec, p.eps_band, p.settle_time)
    assert tuple(m) == METRIC_KEYS
    inside, outside = band_masks(rec, p.eps_band, p.settle_time)
    assert not np.any(inside & outside)
    assert m["time_in_band"] == pytest.approx(inside.sum() * p.dt)
    assert m["min_sigma"] == pytest.approx(rec.sigma_min.min())
    assert m["peak_joint_speed"] == pytest.approx(np.abs(rec.dq).max())
    settling = ~inside & ~outside
    assert settling.sum() == int(round(p.settle_time / p.dt)) * np.count_nonzero(inside[:-1] & ~inside[1:])
    exact = run_metrics(rec, p.eps_band, p.settle_time, exact_estimator=True)
    assert exact["max_estimator_error"] is None
    # the damped path passes through the singularity itself: q5 changes sign
    assert rec.q[:, 4].min() < 0.0 < rec.q[:, 4].max()


def test_pinv_flips_the_wrist_instead(scenarios: dict) -> None:
    rec = run_method(scenarios["wrist"], "pinv", Parameters())
    assert rec.q[:, 4].min() > 0.0  # q5 never reaches 0 ...
    assert np.ptp(rec.q[:, 3]) > 2.5  # ... because q4 turns by about pi


def test_shoulder_band_damping_goes_over_the_top(scenarios: dict) -> None:
    rec = run_method(scenarios["shoulder"], "dls-band-online", Parameters())
    r = shoulder_radius(rec.q)
    assert r.min() < 0.0 < r.max()
    pinv = run_method(scenarios["shoulder"], "pinv", Parameters())
    assert shoulder_radius(pinv.q).min() > 0.0 and np.ptp(pinv.q[:, 0]) > 2.5  # q1 flips instead


def test_unsolved_start_pose_and_diverged_runs_raise(scenarios: dict) -> None:
    sc = scenarios["wrist"]
    with pytest.raises(ModelError, match=r"scenario start pose not solved from \[.*\]: residual"):
        solve_pose(sc.robot, sc.trajectory.pose(0.0), sc.q0 + 0.3, iterations=1)
    rec = run_method(sc, "dls-band-online", Parameters())
    bad = dataclasses.replace(rec, dq=np.full_like(rec.dq, np.nan))
    with pytest.raises(DlsikError, match=r"metric peak_joint_speed is not finite \(nan\): the run diverged"):
        run_metrics(bad, 0.04, 0.15)
