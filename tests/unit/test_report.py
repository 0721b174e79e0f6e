"""The verdicts are computed from the numbers: constructed metrics give each verdict of each claim."""

from __future__ import annotations

import copy

import pytest

from dlsik.experiments.methods import METHOD_NAMES
from dlsik.experiments.metrics import METRIC_KEYS
from dlsik.report import evaluate_claims, evaluate_premise
from dlsik.report.claims import combine

DEWEIGHTED = {"wrist": "orientation", "shoulder": "position", "wrist-shoulder": "orientation"}
LAMS = (1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3)


def _method(**values: float) -> dict:
    m = dict.fromkeys(METRIC_KEYS, 0.0)
    m.update(estimator_reseed_fraction=0.0)
    m.update(values)
    return m


def _paper_like() -> dict:
    """A metrics document shaped as the paper expects it."""
    base = {
        name: _method(
            peak_joint_speed_ratio=0.5,
            peak_position_error=5e-3,
            peak_orientation_error=1e-2,
            rms_position_error_outside_band=1e-9,
            max_estimator_error=1e-9,
        )
        for name in METHOD_NAMES
    }
    base["pinv"]["peak_joint_speed_ratio"] = 10.0
    base["dls-band-online-open"].update(final_position_error=1e-2, final_orientation_error=1e-2)
    base["dls-band-online-1"]["max_estimator_error"] = 1e-2
    # constants: the small ones too fast, the large ones inaccurate off the band
    sweep = [
        {"lam": lam, "peak_joint_speed_ratio": 0.02 / lam, "rms_position_error_outside_band": lam * 1e-3}
        for lam in LAMS
    ]
    scenarios = {}
    for name, dew in DEWEIGHTED.items():
        m = copy.deepcopy(base)
        if dew == "orientation":
            m["weighted"].update(peak_position_error=1e-4, peak_orientation_error=2e-2)
        else:
            m["weighted"].update(peak_position_error=6e-3, peak_orientation_error=1e-4)
        scenarios[name] = {
            "kind": "crossing",
            "deweighted": dew,
            "methods": m,
            "constant_sweep": copy.deepcopy(sweep),
        }
    return {
        "parameters": {"eps_band": 0.04},
        "scenarios": scenarios,
        "rates": {
            "measured": {"position": 105.36, "orientation": 51.29},
            "theory": {"position": 105.36, "orientation": 51.29},
        },
    }


def _verdicts(doc: dict) -> dict:
    return {"P0": evaluate_premise(doc).verdict, **{c.key: c.verdict for c in evaluate_claims(doc)}}


def _all(doc: dict, method: str, **values: float) -> dict:
    for entry in doc["scenarios"].values():
        entry["methods"][method].update(values)
    return doc


def test_combine_rule() -> None:
    assert combine(["supported", "supported"]) == "supported"
    assert combine(["supported", "not supported"]) == "partly"
    assert combine(["partly", "partly"]) == "partly"
    assert combine(["not supported", "not supported"]) == "not supported"


def test_paper_like_numbers_support_the_premise_and_every_claim() -> None:
    assert _verdicts(_paper_like()) == dict.fromkeys(("P0", "C1", "C2", "C3", "C4"), "supported")


def test_premise_partly_and_not_supported() -> None:
    doc = _paper_like()
    doc["scenarios"]["wrist"]["methods"]["pinv"]["peak_joint_speed_ratio"] = 0.4
    assert _verdicts(doc)["P0"] == "partly"
    assert _verdicts(_all(doc, "pinv", peak_joint_speed_ratio=0.4))["P0"] == "not supported"


def test_c1_partly_when_a_constant_is_both_feasible_and_accurate() -> None:
    doc = _paper_like()
    for entry in doc["scenarios"].values():
        entry["constant_sweep"][3].update(peak_joint_speed_ratio=0.7, rms_position_error_outside_band=1e-8)
    v = evaluate_claims(doc)[0]
    assert v.verdict == "partly"
    assert v.checks[0].numbers["constants_accurate_and_feasible"] == [3e-2]
    assert v.checks[0].numbers["failed"] == ["no constant both feasible and accurate"]  # the report says why


def test_c1_not_supported_when_the_band_also_fails() -> None:
    doc = _paper_like()
    for entry in doc["scenarios"].values():
        entry["constant_sweep"][3].update(peak_joint_speed_ratio=0.7, rms_position_error_outside_band=1e-8)
    _all(doc, "dls-band-online", peak_joint_speed_ratio=1.5)
    assert _verdicts(doc)["C1"] == "not supported"


def test_c2_partly_when_the_estimator_reseeds_often_and_not_when_it_errs() -> None:
    doc = _all(_paper_like(), "dls-band-online", estimator_reseed_fraction=0.5)
    assert _verdicts(doc)["C2"] == "partly"
    _all(doc, "dls-band-online", max_estimator_error=0.01, peak_position_error=1.0)
    assert _verdicts(doc)["C2"] == "not supported"


def test_c3_partly_when_the_moved_error_does_not_grow_and_not_when_nothing_is_kept() -> None:
    doc = _paper_like()
    doc["scenarios"]["wrist"]["methods"]["weighted"]["peak_orientation_error"] = 1e-3  # below unweighted 1e-2
    assert _verdicts(doc)["C3"] == "partly"
    _all(
        doc,
        "weighted",
        peak_position_error=1.0,
        peak_orientation_error=1.0,
        rms_position_error_outside_band=1e-3,
    )
    _all(doc, "dls-band-online", peak_position_error=2.0, peak_orientation_error=2.0)
    assert _verdicts(doc)["C3"] == "not supported"


def test_c4_partly_when_the_rates_disagree_and_not_when_feedback_fails() -> None:
    doc = _paper_like()
    doc["rates"]["measured"]["orientation"] = 105.36  # as if the orientation converged at k_o, not k_o / 2
    assert _verdicts(doc)["C4"] == "partly"
    _all(doc, "dls-band-online", final_position_error=1e-3)
    _all(doc, "dls-band-online-open", final_position_error=0.0, final_orientation_error=0.0)
    assert _verdicts(doc)["C4"] == "not supported"


def test_variants_are_not_judged_but_the_stay_variant_bounds_c4() -> None:
    doc = _paper_like()
    stay = copy.deepcopy(doc["scenarios"]["wrist"])
    stay["kind"] = "variant"
    stay["methods"]["dls-band-online"].update(final_position_error=6.3e-4, final_orientation_error=1.3e-3)
    doc["scenarios"]["wrist-stay"] = stay
    c4 = evaluate_claims(doc)[3]
    assert c4.verdict == "supported" and {c.scenario for c in c4.checks} == set(DEWEIGHTED)
    assert c4.notes and "0.63 mm / 0.0745 deg" in c4.notes[0]


def test_evidence_is_json_ready_and_carries_the_numbers() -> None:
    out = evaluate_claims(_paper_like())[0].to_json()
    assert out["verdict"] == "supported"
    assert out["evidence"]["wrist"]["band_rms_position_error_outside_band"] == pytest.approx(1e-9)
