"""The on-line estimators the reproduction uses, after large jumps of J (not smooth tracking)."""

from __future__ import annotations

import numpy as np

import dlsik
from dlsik.singular import InverseIteration


def test_two_value_estimate_after_any_jump_is_right_or_reseeded() -> None:
    robot = dlsik.load_robot("irb2000")
    Js = robot.jacobian(robot.random_configurations(301, seed=1))  # independent configurations: large jumps
    est = InverseIteration(count=2)
    est.reset(Js[0])
    for J in Js[1:]:
        before = est.reseeds
        s = est.update(J)[0]
        true = np.linalg.svd(J, compute_uv=False)[-1]
        assert est.reseeds > before or abs(s - true) <= 1e-6 * true
