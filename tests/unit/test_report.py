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


def _sweep(rms: float = 1e-2, key: str = "rms_position_error_outside_band") -> list:
    """Constants: the small ones too fast (0.02 / lam x limit), every one inaccurate (lam x rms)."""
    return [
        {
            "lam": lam,
            "peak_joint_speed_ratio": 0.02 / lam,
            "rms_position_error_outside_band": lam * rms,
            "open_drift_outside_band": lam * rms,
        }
        for lam in LAMS
    ]


def _band_point() -> dict:
    return {"peak_joint_speed_ratio": 0.5, "rms_position_error_outside_band": 1e-9}


def _paper_like() -> dict:
    """A metrics document shaped as the paper expects it (every condition of every claim run)."""
    base = {
        name: _method(
            peak_joint_speed_ratio=0.5,
            peak_position_error=5e-3,
            peak_orientation_error=1e-2,
            rms_position_error_outside_band=1e-9,
            max_estimator_error=1e-9,
            exit_time=2.5,
            exit_rate_position=95.0,
            exit_rate_position_predicted=95.3,
            exit_rate_orientation=49.0,
            exit_rate_orientation_predicted=48.8,
            open_drift_outside_band=1e-8,
        )
        for name in METHOD_NAMES
    }
    base["pinv"]["peak_joint_speed_ratio"] = 10.0
    base["dls-band-online-open"].update(final_position_error=1e-2, final_orientation_error=1e-2)
    base["dls-band-online-1"]["max_estimator_error"] = 1e-2
    scenarios = {}
    for name, dew in DEWEIGHTED.items():
        m = copy.deepcopy(base)
        for w in ("weighted", "weighted-limited"):
            if dew == "orientation":
                m[w].update(peak_position_error=1e-4, peak_orientation_error=2e-2)
            else:
                m[w].update(peak_position_error=6e-3, peak_orientation_error=1e-4)
        closed = [
            {"gain": k, "orientation_error": oe, "band": _band_point(), "constant_sweep": _sweep()}
            for k in (50.0, 100.0, 200.0)
            for oe in ("quaternion", "angle-axis")
            if (k, oe) != (100.0, "quaternion")
        ]
        scales = [
            {
                "scale": x,
                "weighted": copy.deepcopy(m["weighted"]),
                "weighted-limited": copy.deepcopy(m["weighted"]),
            }
            for x in (0.1**0.5, 1.0)
        ]
        scenarios[name] = {
            "kind": "crossing",
            "deweighted": dew,
            "methods": m,
            "constant_sweep": _sweep(),
            "conditions": {"c1_closed": closed, "c1_open_sweep": _sweep(), "c3_scales": scales},
        }
    return {
        "parameters": {
            "eps_band": 0.04,
            "k_p": 100.0,
            "k_o": 100.0,
            "orientation_error": "quaternion",
            "weight_low": 0.1,
            "weighted_band_scale": None,
        },
        "scenarios": scenarios,
    }


def _claim(doc: dict, key: str):
    return {c.key: c for c in evaluate_claims(doc)}[key]


def _row(claim, **keys):
    """The verdict of the condition whose keys include ``keys``."""
    rows = [c for c in claim.conditions if all(c.keys.get(k) == v for k, v in keys.items())]
    assert rows, keys
    return {c.verdict for c in rows}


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
    v = _claim(doc, "C1")
    assert v.verdict == "partly"
    assert _row(v, loop="closed", threshold=1e-6, gain=100.0, orientation_error="quaternion") == {"partly"}
    assert v.checks[0].numbers["constants_accurate_and_feasible"] == [3e-2]
    assert v.checks[0].numbers["failed"] == ["no constant both feasible and accurate"]  # the report says why


def test_c1_not_supported_when_the_band_also_fails() -> None:
    doc = _paper_like()
    for entry in doc["scenarios"].values():
        entry["constant_sweep"][3].update(peak_joint_speed_ratio=0.7, rms_position_error_outside_band=1e-8)
    _all(doc, "dls-band-online", peak_joint_speed_ratio=1.5)
    v = _claim(doc, "C1")
    assert _row(v, loop="closed", gain=100.0, orientation_error="quaternion") == {"not supported"}


def test_c1_flips_with_the_threshold() -> None:
    # the best feasible constant (lam = 0.03) misses by 16 um: accurate at 1e-4 m, not at 1e-6 or 1e-5 m
    doc = _paper_like()
    for entry in doc["scenarios"].values():
        entry["constant_sweep"][3]["rms_position_error_outside_band"] = 1.6e-5
    c1 = _claim(doc, "C1")
    ref = dict(gain=100.0, orientation_error="quaternion", loop="closed")
    assert _row(c1, threshold=1e-6, **ref) == {"supported"} and _row(c1, threshold=1e-5, **ref) == {
        "supported"
    }
    assert _row(c1, threshold=1e-4, **ref) == {"partly"}
    assert c1.verdict == "partly"
    assert c1.headline.startswith(
        "open loop: supported at threshold 1e-06 m; supported at the reference (closed loop, threshold 1e-06 m, K = 100 1/s"
    )
    assert "partly with threshold 1e-04 m" in c1.headline


def test_c1_flips_at_a_gain_where_the_band_law_exceeds_the_limits() -> None:
    doc = _paper_like()
    for entry in doc["scenarios"].values():
        for row in entry["conditions"]["c1_closed"]:
            if row["gain"] == 200.0:
                row["band"]["peak_joint_speed_ratio"] = 1.38
    c1 = _claim(doc, "C1")
    assert _row(c1, loop="closed", gain=200.0) == {"partly"}
    assert _row(c1, loop="closed", gain=50.0) == {"supported"}
    assert "partly with K = 200 1/s" in c1.headline


def test_c1_flips_with_the_angle_axis_error() -> None:
    doc = _paper_like()
    for entry in doc["scenarios"].values():
        for row in entry["conditions"]["c1_closed"]:
            if row["orientation_error"] == "angle-axis":
                row["band"]["peak_joint_speed_ratio"] = 1.18
    c1 = _claim(doc, "C1")
    assert _row(c1, loop="closed", orientation_error="angle-axis") == {"partly"}
    assert "partly with angle-axis" in c1.headline


def test_c1_leads_with_the_open_loop_comparison() -> None:
    doc = _paper_like()
    c1 = _claim(doc, "C1")
    assert [c.keys["loop"] for c in c1.conditions[:3]] == ["open"] * 3
    assert len(c1.conditions) == 3 + 3 * 3 * 2
    # open loop: a constant that makes no error away from the singularity flips the open-loop rows
    for entry in doc["scenarios"].values():
        entry["conditions"]["c1_open_sweep"][3]["open_drift_outside_band"] = 1e-9
    c1 = _claim(doc, "C1")
    assert _row(c1, loop="open") == {"partly"} and _row(c1, loop="closed") == {"supported"}


def test_c1_conditions_in_metrics_json_carry_their_keys() -> None:
    rows = _claim(_paper_like(), "C1").to_json()["conditions"]
    assert rows[0] == {"loop": "open", "threshold": 1e-6, "verdict": "supported"}
    assert {
        "loop": "closed",
        "threshold": 1e-4,
        "gain": 200.0,
        "orientation_error": "angle-axis",
        "verdict": "supported",
    } in rows


def test_quick_run_rows_are_not_judged() -> None:
    doc = _paper_like()
    for entry in doc["scenarios"].values():
        entry["conditions"]["c1_closed"] = []
    c1 = _claim(doc, "C1")
    assert _row(c1, gain=200.0) == {"not judged in the quick run"}
    assert c1.verdict == "supported"  # the judged rows alone decide
    assert "15 not judged or not evaluable" in c1.headline


def test_empty_sets_are_not_evaluable_and_do_not_count() -> None:
    doc = _paper_like()
    # the band law never leaves the band on the wrist: its off-band RMS is undefined (null)
    doc["scenarios"]["wrist"]["methods"]["dls-band-online"]["rms_position_error_outside_band"] = None
    c1 = _claim(doc, "C1")
    check = next(c for c in c1.checks if c.scenario == "wrist")
    assert check.verdict == "not evaluable" and check.numbers["undefined"]
    assert c1.verdict == "supported"  # neither for nor against: the other scenarios decide
    doc["scenarios"]["wrist"]["methods"]["dls-band-online"]["rms_position_error_outside_band"] = float("nan")
    assert _claim(doc, "C1").checks[0].verdict == "not evaluable"
    for entry in doc["scenarios"].values():
        entry["methods"]["dls-band-online"]["rms_position_error_outside_band"] = None
    assert _row(
        _claim(doc, "C1"), loop="closed", threshold=1e-6, gain=100.0, orientation_error="quaternion"
    ) == {"not evaluable"}


def test_combine_leaves_out_what_was_not_judged() -> None:
    assert combine(["supported", "not evaluable", "not judged in the quick run"]) == "supported"
    assert combine(["not evaluable"]) == "not evaluable" and combine([]) == "not evaluable"


def test_c2_partly_when_the_estimator_reseeds_often_and_not_when_it_errs() -> None:
    doc = _all(_paper_like(), "dls-band-online", estimator_reseed_fraction=0.5)
    assert _verdicts(doc)["C2"] == "partly"
    _all(doc, "dls-band-online", max_estimator_error=0.01, peak_position_error=1.0)
    assert _verdicts(doc)["C2"] == "not supported"


def test_c3_partly_when_the_moved_error_does_not_grow_and_not_when_nothing_is_kept() -> None:
    doc = _paper_like()
    doc["scenarios"]["wrist"]["methods"]["weighted"]["peak_orientation_error"] = 1e-3  # below unweighted 1e-2
    assert _row(_claim(doc, "C3"), band_scale=0.1) == {"partly"}
    _all(
        doc,
        "weighted",
        peak_position_error=1.0,
        peak_orientation_error=1.0,
        rms_position_error_outside_band=1e-3,
    )
    _all(doc, "dls-band-online", peak_position_error=2.0, peak_orientation_error=2.0)
    assert _row(_claim(doc, "C3"), band_scale=0.1) == {"not supported"}


def test_c3_compares_at_matched_feasibility() -> None:
    # wrist-shoulder: the weighted run exceeds the limits (8.7 x); saturated, it is worse in both coordinates
    doc = _paper_like()
    m = doc["scenarios"]["wrist-shoulder"]["methods"]
    m["weighted"]["peak_joint_speed_ratio"] = 8.7
    m["weighted-limited"].update(peak_position_error=17.9e-3, peak_orientation_error=5.6 / 57.3)
    m["dls-band-online-limited"].update(peak_position_error=7.4e-3, peak_orientation_error=0.19 / 57.3)
    c3 = _claim(doc, "C3")
    check = next(c for c in c3.checks if c.scenario == "wrist-shoulder")
    assert check.numbers["compared"] == "limited" and check.verdict == "partly"
    assert "position error below 0.5 x the unweighted one" in check.numbers["failed"]
    assert next(c for c in c3.checks if c.scenario == "wrist").numbers["compared"] == "unlimited"
    assert c3.verdict == "partly"


def test_c3_flips_with_the_band_scale() -> None:
    doc = _paper_like()
    for entry in doc["scenarios"].values():
        row = entry["conditions"]["c3_scales"][1]  # scale 1: the weighted band as wide as the plain one
        row["weighted"].update(peak_position_error=5e-3, peak_orientation_error=1e-2)
    c3 = _claim(doc, "C3")
    assert _row(c3, band_scale=0.1) == {"supported"} and _row(c3, band_scale=1.0) == {"partly"}
    assert "partly with band scale 1" in c3.headline


def test_c4_fails_when_the_error_decays_slower_than_predicted() -> None:
    doc = _paper_like()
    doc["scenarios"]["shoulder"]["methods"]["dls-band-online"]["exit_rate_position"] = 22.0  # against 95.3
    c4 = _claim(doc, "C4")
    check = next(c for c in c4.checks if c.scenario == "shoulder")
    assert (
        check.verdict == "partly"
        and "position error decays at the predicted rate (within 10%)" in check.numbers["failed"]
    )
    assert c4.verdict == "partly"
    _all(doc, "dls-band-online", final_position_error=1e-3, exit_rate_position=1.0, exit_rate_orientation=1.0)
    _all(doc, "dls-band-online-open", final_position_error=0.0, final_orientation_error=0.0)
    assert _verdicts(doc)["C4"] == "not supported"


def test_c4_tolerance_is_a_condition() -> None:
    doc = _all(_paper_like(), "dls-band-online", exit_rate_position=88.0)  # 7.7 % below 95.3
    c4 = _claim(doc, "C4")
    assert _row(c4, tolerance=0.05) == {"partly"} and _row(c4, tolerance=0.1) == {"supported"}


def test_c4_judges_the_limited_run_when_the_band_law_is_too_fast() -> None:
    doc = _paper_like()
    m = doc["scenarios"]["wrist"]["methods"]
    m["dls-band-online"]["peak_joint_speed_ratio"] = 1.4
    m["dls-band-online-limited"]["exit_rate_position"] = 40.0
    check = next(c for c in _claim(doc, "C4").checks if c.scenario == "wrist")
    assert check.numbers["judged_on"] == "dls-band-online-limited" and check.verdict == "partly"


def test_c4_is_not_evaluable_on_a_run_that_never_leaves_the_band() -> None:
    doc = _paper_like()
    doc["scenarios"]["wrist"]["methods"]["dls-band-online"]["exit_time"] = None
    c4 = _claim(doc, "C4")
    assert next(c for c in c4.checks if c.scenario == "wrist").verdict == "not evaluable"
    assert c4.verdict == "supported"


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


def test_the_hardware_section_renders_as_tables() -> None:
    from dlsik.experiments.hardware import HARDWARE_THRESHOLDS
    from dlsik.report.markdown import _hardware

    run = {
        "gain": 62.5,
        "commanded_peak_speed_ratio": 0.65,
        "peak_joint_acceleration": 10.0,
        "peak_position_error": 5.5e-3,
        "rms_position_error_outside_band": None,
        "final_position_error": 2.8e-5,
        "final_orientation_error": 2.2e-5,
        "max_estimator_error": 1e-7,
    }
    doc = {
        "hardware": {
            "cases": [
                {
                    "label": "all, 4 ms",
                    "dt": 4e-3,
                    "delay_samples": 1,
                    "encoder_resolution": 4.8e-5,
                    "q_noise": 2e-5,
                    "acceleration_limit": 10.0,
                }
            ],
            "verdicts": [
                {
                    "case": "all, 4 ms",
                    "feasible": "supported",
                    "estimator": "supported",
                    "accurate": "not evaluable",
                    "converges": "supported",
                }
            ],
            "thresholds": HARDWARE_THRESHOLDS,
            "scenarios": {
                "wrist": {"all, 4 ms": run},
                "shoulder": {"all, 4 ms": {"diverged": True, "reason": "x"}},
            },
        }
    }
    text = "\n".join(_hardware(doc))
    assert (
        "| all, 4 ms | 4 | 1 | 4.8e-05 | 2e-05 | 10 | supported | supported | not evaluable | supported |"
        in text
    )
    assert "| wrist | all, 4 ms | 62.5 | 0.65 | 10 | 5.5 | not evaluable |" in text
    assert "| shoulder | all, 4 ms | diverged: x |" in text
    from report_checks import report_problems

    assert "None" not in text and "{" not in text and report_problems(text) == []
    assert "- Departure from the paper: the sample times, the command delay" in text  # flagged in place
    assert _hardware({}) == []


def test_departures_follow_the_run_s_orientation_error() -> None:
    from dlsik.report.departures import departures_for, page_one_departures

    quat = {"parameters": {"orientation_error": "quaternion", "quick": True}}
    axis = {"parameters": {"orientation_error": "angle-axis", "quick": False}}
    c1q, c1a = (" ".join(departures_for("C1", d)) for d in (quat, axis))
    assert "quaternion error (vector part of Q_d Q^-1), the project's default; CLIK at the paper's time fed " \
        "back the angle-axis error" in c1q
    assert "the conditions table's angle-axis rows are not judged in the quick run" in c1q
    assert "this run feeds back the angle-axis error, the form CLIK used at the paper's time" in c1a
    assert "the conditions table judges the quaternion rows as well" in c1a
    for key in ("P0", "C1", "C1-conditions", "C2", "C3", "C4", "rates", "hardware", "redundant"):
        flags = departures_for(key, quat)
        assert flags and all(d.startswith("Departure from the paper: ") and d.endswith(".") for d in flags), key
    assert "(the quick run judges the run's own form only)" in page_one_departures(quat)[1]
    assert "quick run" not in page_one_departures(axis)[1]


def test_report_checks_find_full_precision_and_overstatements() -> None:
    from report_checks import overstatements, report_problems

    assert report_problems("the band s_min < 0.0336025 is entered") == ["a number at full precision ('0.0336025')"]
    assert report_problems("0.000594 mm, 1028.97 x limit, `--qd-max 0.1234567`\nVersions: numpy 2.4.6") == []
    assert report_problems("for K in {25} of {25, 400}") == ["a Python repr ('{25}')"]
    assert overstatements("`dlsik reproduce` reruns its experiments") != []
    assert overstatements("a reconstruction, not a rerun, of `dlsik reproduce`; not reproduced") == []


def test_sweep_findings_say_one_point_not_one_points() -> None:
    from report_checks import report_problems

    from dlsik.report.tables import sweep_findings

    def pt(**kw: float) -> dict:
        return {"peak_joint_speed_ratio": 0.8, "rms_position_error_outside_band": 1e-7,
                "final_position_error": 1e-12, **kw}

    sweeps = {"scenarios": {"wrist": {
        "constant_sweep": [pt(lam=0.01)],
        "gain": [pt(gain=100.0)],
        "dt_fixed_gain": [pt(dt=0.008, kt=0.8), pt(dt=0.016, kt=1.6)],
        "dt_fixed_kt": [pt(dt=0.004, kt=1.2), pt(dt=0.008, kt=1.6)],
    }}}
    text = "\n".join(sweep_findings(sweeps))
    assert "(1 point past the no-overshoot bound" in text and "(2 points past" in text
    assert report_problems(text) == []


def test_a_limited_row_appears_only_where_it_differs() -> None:
    from report_checks import report_problems

    from dlsik.report.tables import paper_table

    run = _method(peak_joint_speed_ratio=0.8, peak_position_error=5e-3)
    saturated = _method(peak_joint_speed_ratio=1.0, peak_position_error=9e-2)
    rows = paper_table({"pinv": run, "pinv-limited": dict(run), "weighted": run, "weighted-limited": saturated})
    assert [r.split(" | ")[:3] for r in rows[2:]] == [
        ["| pinv", "closed", "off"], ["| weighted", "closed", "off"], ["| weighted", "closed", "on"]
    ]
    assert report_problems("\n".join(rows)) == []
    repeated = rows[:3] + [rows[2].replace("| off |", "| on |")]
    assert report_problems("\n".join(repeated)) == ["a limits-on row that repeats its limits-off twin (pinv | closed | on)"]
