"""The 7-joint scenario's start: the seed search, --start, and a clear failure (no simulation here)."""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner
from report_checks import report_problems

import dlsik
from dlsik.cli import main
from dlsik.errors import ModelError
from dlsik.experiments import redundant as R


@pytest.fixture(scope="module")
def panda() -> dlsik.Robot:
    return dlsik.load_robot("panda")


def test_a_given_seed_is_used_and_a_hopeless_one_says_so(
    panda: dlsik.Robot, monkeypatch: pytest.MonkeyPatch
) -> None:
    seen = []
    real = R.find_singular

    def spy(robot, seed=None, **kw):
        seen.append(None if seed is None else np.array(seed))
        return real(robot, seed, **kw)

    monkeypatch.setattr(R, "find_singular", spy)
    sc = R.build_redundant_scenario(panda, seed=np.array(R._SEEDS["panda"]))
    assert panda.within_limits(sc.q0) and len(seen) == 1 and np.allclose(seen[0], R._SEEDS["panda"])

    def stall(robot, seed=None, **kw):
        raise ModelError("no singular configuration found from the seed")

    monkeypatch.setattr(R, "find_singular", stall)
    with pytest.raises(ModelError, match=r"no 7-joint scenario from the seed given: no singular"):
        R.build_redundant_scenario(panda, seed=np.zeros(7))
    with pytest.raises(ModelError, match=r"from the arm's seed and 8 more"):
        R.build_redundant_scenario(panda)


def test_the_search_tries_seeds_within_the_limits(panda: dlsik.Robot) -> None:
    seeds = R._seeds(panda, None)
    assert seeds[0] is None and len(seeds) == 1 + R.SEARCH_SEEDS
    assert all(panda.within_limits(s) for s in seeds[1:])


def test_start_is_for_seven_joint_arms(tmp_path) -> None:
    args = ["reproduce", "--out", str(tmp_path / "r"), "--start", *["0"] * 7]
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 2 and "--start is for 7-joint arms; 'irb2000' has 6 joints" in result.output


def _other_seven_joint_arms() -> list:
    """Baxter's left arm and a Panda from example-robot-data's URDFs (not the built-in Panda)."""
    from dlsik.bench.data import erd_robots

    erd = erd_robots()
    if erd is None:
        pytest.skip("example-robot-data is not installed")
    return [
        dlsik.Robot.from_urdf(erd / "baxter_description/urdf/baxter.urdf", base="left_arm_mount", tip="left_gripper"),
        dlsik.Robot.from_urdf(erd / "panda_description/urdf/panda.urdf", base="panda_link0", tip="panda_hand"),
    ]


def test_the_seven_joint_start_comes_from_the_search_every_scenario_uses(
    panda: dlsik.Robot, monkeypatch: pytest.MonkeyPatch
) -> None:
    from dlsik.experiments import scenarios as S

    calls = []
    real = S.search_scenario

    def spy(name, robot, candidates, make, p, eps_band):
        calls.append((name, eps_band))
        return real(name, robot, candidates, make, p, eps_band)

    monkeypatch.setattr(S, "search_scenario", spy)
    sc = R.build_redundant_scenario(panda, eps_band=0.04)
    S.build_scenario("wrist", dlsik.load_robot("irb2000"), eps_band=0.04)
    assert calls == [("redundant", 0.04), ("wrist", 0.04)]
    assert S.check_scenario(sc, 0.04) is None  # inside the limits, enters and leaves the band


def test_a_candidate_whose_start_is_outside_the_limits_is_passed_over(
    panda: dlsik.Robot, monkeypatch: pytest.MonkeyPatch
) -> None:
    real = R._redundant_line
    count = []

    def first_outside(robot, q_c, p):
        q_c, q0, T0, T1 = real(robot, q_c, p)
        count.append(1)
        return (q_c, robot.upper + 1.0, T0, T1) if len(count) == 1 else (q_c, q0, T0, T1)

    monkeypatch.setattr(R, "_redundant_line", first_outside)
    sc = R.build_redundant_scenario(panda, eps_band=0.04)
    assert len(count) == 2 and panda.within_limits(sc.q0)
    monkeypatch.setattr(R, "_redundant_line", lambda robot, q_c, p: (q_c, robot.upper + 1.0) + real(robot, q_c, p)[2:])
    with pytest.raises(ModelError, match=r"no 7-joint scenario from the seed given: scenario 'redundant' on "
                       r"'panda': its start configuration is outside the joint limits \(panda_joint1 = "):
        R.build_redundant_scenario(panda, seed=np.array(R._SEEDS["panda"]))


def test_baxter_and_another_panda_urdf_get_a_valid_start() -> None:
    from dlsik.experiments.scenarios import check_scenario

    for robot in _other_seven_joint_arms():
        sc = R.build_redundant_scenario(robot, eps_band=0.04)
        assert robot.within_limits(sc.q0) and check_scenario(sc, 0.04) is None, robot.name
        s = np.linalg.svd(robot.jacobian(sc.q_crossing), compute_uv=False)
        assert s[-1] < R.SINGULAR_TOL, robot.name


def test_reproduce_takes_a_start_on_seven_joint_arms_only(panda: dlsik.Robot) -> None:
    from dlsik.errors import InputError
    from dlsik.experiments.reproduction import reproduce

    with pytest.raises(InputError, match=r"start: a seed for the 7-joint scenario's search; 'irb2000' has 6"):
        reproduce(dlsik.load_robot("irb2000"), start=np.zeros(7))
    with pytest.raises(InputError, match=r"start: expected 7 finite joint positions \[rad\], got \[0.0, 0.0\]"):
        reproduce(panda, start=np.zeros(2))


@pytest.mark.slow  # two whole 7-joint reproductions (about a minute each): CI runs it
def test_baxter_and_another_panda_urdf_run_from_the_cli(tmp_path) -> None:
    from dlsik.bench.data import erd_robots

    _other_seven_joint_arms()
    erd = erd_robots()
    start = ["--start", *(format(v, "g") for v in R._SEEDS["panda"])]
    for urdf, base, tip, more in (
        ("baxter_description/urdf/baxter.urdf", "left_arm_mount", "left_gripper", []),
        ("panda_description/urdf/panda.urdf", "panda_link0", "panda_hand", start),  # a start given
    ):
        out = tmp_path / tip
        args = ["reproduce", "--quick", "--no-progress", "--no-figures", "--no-recordings", "--out", str(out),
                "--urdf", str(erd / urdf), "--base", base, "--tip", tip, *more]
        run = CliRunner().invoke(main, args)
        assert run.exit_code == 0, run.output + repr(run.exception)
        assert "start pose not solved" not in run.output and (out / "report.md").is_file()
        report = (out / "report.md").read_text()
        assert report_problems(report) == [] and ("--start -1.1 0 -1.57" in report) == bool(more)
