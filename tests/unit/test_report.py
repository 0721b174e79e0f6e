"""The claims are computed from the numbers: the same code gives 'supports' or 'contradicts'."""

from __future__ import annotations

import copy

from dlsik.experiments.methods import METHOD_NAMES
from dlsik.experiments.metrics import METRIC_KEYS
from dlsik.report import evaluate_claims

DEWEIGHTED = {"wrist": "orientation", "shoulder": "position", "wrist-shoulder": "orientation"}


def _method(**values: float) -> dict:
    m = dict.fromkeys(METRIC_KEYS, 0.0)
    m.update(values)
    return m


def _paper_like() -> dict:
    """Metrics shaped as the paper expects them."""
    base = {name: _method(peak_joint_speed_ratio=0.5, peak_position_error=5e-3, peak_orientation_error=1e-2,
                          rms_position_error_outside_band=1e-8, max_estimator_error=1e-9)
            for name in METHOD_NAMES}
    base["pinv"]["peak_joint_speed_ratio"] = 10.0
    base["dls-constant-small"]["peak_joint_speed_ratio"] = 4.0
    base["dls-constant-large"]["rms_position_error_outside_band"] = 1e-4
    base["dls-band-online-open"].update(final_position_error=1e-2, final_orientation_error=1e-2)
    base["weighted"].update(peak_position_error=1e-4, peak_orientation_error=1e-2)
    base["dls-band-online-1"]["max_estimator_error"] = 1e-2
    s = {name: {"methods": copy.deepcopy(base)} for name in ("wrist", "wrist-shoulder")}
    sh = copy.deepcopy(base)
    sh["weighted"].update(peak_position_error=6e-3, peak_orientation_error=1e-4)
    s["shoulder"] = {"methods": sh}
    return s


def _verdicts(metrics: dict) -> dict:
    return {c.key: c.verdict for c in evaluate_claims(metrics, 0.04, DEWEIGHTED)}


def test_paper_like_numbers_support_every_claim() -> None:
    assert _verdicts(_paper_like()) == dict.fromkeys(("C1", "C2", "C3", "C4"), "supported")
    c3 = next(c for c in evaluate_claims(_paper_like(), 0.04, DEWEIGHTED) if c.key == "C3")
    check = next(c for c in c3.checks if c.scenario == "wrist-shoulder")
    assert "lost the smallest value" in check.evidence and "1.0e+07 x the two-value one, 25% of eps" in check.evidence


def test_contrary_numbers_contradict() -> None:
    m = _paper_like()
    for entry in m.values():
        entry["methods"]["pinv"]["peak_joint_speed_ratio"] = 0.4  # the pseudoinverse never explodes
        entry["methods"]["dls-band-online"]["peak_joint_speed_ratio"] = 2.0
        entry["methods"]["dls-band-online"]["final_position_error"] = 1e-3  # feedback does not recover
        entry["methods"]["dls-band-online-open"].update(final_position_error=0.0, final_orientation_error=0.0)
        entry["methods"]["weighted"].update(peak_position_error=1.0, peak_orientation_error=0.0)
    v = _verdicts(m)
    assert v["C1"] == "contradicted" and v["C4"] == "contradicted"


def test_one_value_estimate_that_does_not_fail_is_only_partial_support() -> None:
    m = _paper_like()
    m["wrist-shoulder"]["methods"]["dls-band-online-1"]["max_estimator_error"] = 1e-9
    claims = {c.key: c for c in evaluate_claims(m, 0.04, DEWEIGHTED)}
    assert claims["C3"].verdict == "partly supported"
    check = next(c for c in claims["C3"].checks if c.scenario == "wrist-shoulder")
    assert check.verdict == "partly" and "did NOT lock" in check.evidence
