"""The 7-joint scenario's start: the seed search, --start, and a clear failure (no simulation here)."""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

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
