"""The on-line estimators after large jumps of J (not smooth tracking): right, or re-seeded."""

from __future__ import annotations

import numpy as np
import pytest

import dlsik
from dlsik.inverse import DampedInverse
from dlsik.singular import InverseIteration


def _jumps(name: str, count: int, seed: int) -> np.ndarray:
    robot = dlsik.load_robot(name)
    return robot.jacobian(robot.random_configurations(count, seed=seed))  # independent: large jumps


@pytest.mark.parametrize("count", [1, 2])
@pytest.mark.parametrize("name", ["irb2000", "ur5", "panda"])
def test_estimate_after_any_jump_is_right_or_reseeded(name: str, count: int) -> None:
    Js = _jumps(name, 301, seed=1)
    est = InverseIteration(count=count)
    est.reset(Js[0])
    for J in Js[1:]:
        before = est.reseeds
        s = est.update(J)[0]
        true = np.linalg.svd(J, compute_uv=False)[-1]
        assert est.reseeds > before or abs(s - true) <= 1e-6 * true


def test_the_damped_solve_certifies_its_estimate_too() -> None:
    Js = _jumps("irb2000", 101, seed=2)
    est = InverseIteration(count=1)
    inv = DampedInverse(estimator=est)
    v = np.ones(6)
    for J in Js:
        before = est.reseeds
        step = inv.solve(J, v)
        true = np.linalg.svd(J, compute_uv=False)[-1]
        assert est.reseeds > before or abs(step.sigma_min_est - true) <= 1e-6 * true


def test_without_the_certificate_the_one_value_estimate_goes_wrong_unseen() -> None:
    # the uncertified scheme: what the certificate is for (a failure must exist for the test above to mean much)
    Js = _jumps("irb2000", 301, seed=1)
    est = InverseIteration(count=1, certify=0.0)
    est.reset(Js[0])
    wrong_unseen = 0
    for J in Js[1:]:
        before = est.reseeds
        s = est.update(J)[0]
        true = np.linalg.svd(J, compute_uv=False)[-1]
        wrong_unseen += est.reseeds == before and abs(s - true) > 1e-6 * true
    assert wrong_unseen > 0


def test_certify_is_validated() -> None:
    with pytest.raises(dlsik.InputError, match="certify"):
        InverseIteration(certify=-1e-6)
