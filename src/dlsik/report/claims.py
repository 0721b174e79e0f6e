"""The paper's premise and four claims, each judged on the numbers of a run (no verdict is hard-coded).

The 1994 paper's text is not available to us; the claims are those its abstract and its
successors attribute to it (docs/reproduction.md, "The claims"):

- P0 (premise): near a singularity the pseudoinverse demands joint speeds beyond the limits;
- C1: a constant damping cannot serve accuracy and feasibility; damping scheduled on s_min can;
- C2: closeness to a singularity is measured on line by an estimate of s_min, without a full
  SVD each step;
- C3: weighted DLS confines the accuracy loss to the directions the user chooses;
- C4: the feedback term restores tracking convergence.

Every check reads a metrics.json-style document and returns, per scenario, "supported",
"partly" or "not supported" with its numbers; a claim is "supported" when every scenario
supports it, "not supported" when none does even partly, "partly" otherwise.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

__all__ = [
    "Check",
    "Claim",
    "CLAIMS",
    "PREMISE",
    "THRESHOLDS",
    "evaluate_claims",
    "evaluate_premise",
    "combine",
]

# thresholds of the checks (named, so the report states them)
THRESHOLDS: dict[str, float] = {
    "accurate_outside": 1e-6,  # [m] RMS |e_p| outside the band that counts as "accurate"
    "far_above": 3.0,  # the pseudoinverse's peak speed ratio is "far above" the limit by this factor
    "final_position": 1e-5,  # [m] "converged" at the end of the hold
    "final_orientation": 1e-4,  # [rad]
    "estimate_rel": 0.05,  # the two-value estimate's error is "small" below this fraction of eps
    "match_rel": 0.05,  # on-line and exact estimates give "the same run" within this relative difference
    "reseed_fraction": 0.01,  # at most this share of the samples re-seeded by a full SVD
    "keep_rel": 0.5,  # weighted: the kept coordinates' peak error below this fraction of the unweighted one
    "rate_rel": 0.05,  # measured convergence rates within this relative distance of the theory
}

PREMISE = {"P0": "Near a singularity the pseudoinverse demands joint speeds far beyond the limits."}
CLAIMS = {
    "C1": "A constant damping cannot serve both accuracy and feasibility; damping scheduled on s_min can.",
    "C2": "Closeness to a singularity is measured on line by an estimate of s_min, without a full SVD "
    "each step.",
    "C3": "Weighted DLS confines the accuracy loss to the directions the user chooses.",
    "C4": "The feedback term restores tracking convergence.",
}


@dataclass(frozen=True)
class Check:
    """One test of a claim on one scenario: verdict, a sentence, and the numbers behind it."""

    scenario: str
    verdict: str  # "supported" | "partly" | "not supported"
    text: str
    numbers: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Claim:
    key: str
    text: str
    checks: tuple[Check, ...]
    notes: tuple[str, ...] = ()

    @property
    def verdict(self) -> str:
        return combine([c.verdict for c in self.checks])

    def to_json(self) -> dict[str, Any]:
        return {
            "verdict": self.verdict,
            "text": self.text,
            "evidence": {c.scenario: {"verdict": c.verdict, **c.numbers} for c in self.checks},
            "notes": list(self.notes),
        }


def combine(verdicts: list[str]) -> str:
    """All "supported" -> "supported"; none "supported" or "partly" -> "not supported"; else "partly"."""
    if verdicts and all(v == "supported" for v in verdicts):
        return "supported"
    if not any(v in ("supported", "partly") for v in verdicts):
        return "not supported"
    return "partly"


def _check(name: str, conds: dict[str, bool], text: str, nums: dict[str, Any]) -> Check:
    """A check whose verdict follows its named conditions; the failed ones are listed in its numbers."""
    met = list(conds.values())
    verdict = "supported" if all(met) else ("partly" if any(met) else "not supported")
    return Check(name, verdict, text, {**nums, "failed": [k for k, ok in conds.items() if not ok]})


def _p0(name: str, s: dict[str, Any]) -> Check:
    m = s["methods"]
    p, lim = m["pinv"], m["pinv-limited"]
    ratio = p["peak_joint_speed_ratio"]
    nums = {
        "pinv_peak_speed_ratio": ratio,
        "pinv_limited_peak_position_error": lim["peak_position_error"],
        "pinv_limited_peak_orientation_error": lim["peak_orientation_error"],
        "pinv_position_limit_samples": p["position_limit_samples"],
    }
    text = (
        f"pseudoinverse peak speed {ratio:.2f} x limit; saturated to the limits its peak error is "
        f"{1e3 * lim['peak_position_error']:.3g} mm / {lim['peak_orientation_error'] * 57.29578:.3g} deg; "
        f"unlimited, some joint is outside its range on {p['position_limit_samples']:.0f} samples"
    )
    far = THRESHOLDS["far_above"]
    return _check(
        name, {f"peak speed > {far:g} x limit": ratio > far, "peak speed > limit": ratio > 1.0}, text, nums
    )


def _c1(name: str, s: dict[str, Any]) -> Check:
    band = s["methods"]["dls-band-online"]
    acc = THRESHOLDS["accurate_outside"]
    sweep = s["constant_sweep"]
    both = [
        p["lam"]
        for p in sweep
        if p["peak_joint_speed_ratio"] <= 1.0 and p["rms_position_error_outside_band"] < acc
    ]
    feasible = [p for p in sweep if p["peak_joint_speed_ratio"] <= 1.0]
    best = min(feasible, key=lambda p: p["rms_position_error_outside_band"]) if feasible else None
    band_ok = band["peak_joint_speed_ratio"] <= 1.0 and band["rms_position_error_outside_band"] < acc
    nums = {
        "band_peak_speed_ratio": band["peak_joint_speed_ratio"],
        "band_rms_position_error_outside_band": band["rms_position_error_outside_band"],
        "constants_accurate_and_feasible": both,
        "best_feasible_constant": None if best is None else best["lam"],
        "best_feasible_constant_rms_outside": None
        if best is None
        else best["rms_position_error_outside_band"],
    }
    text = (
        f"band: {band['peak_joint_speed_ratio']:.2f} x limit, RMS off-band "
        f"{band['rms_position_error_outside_band']:.1e} m; "
        f"{len(feasible)} of {len(sweep)} constants feasible, "
        + (
            f"the most accurate (lam = {best['lam']:.3g}) off by "
            f"{best['rms_position_error_outside_band']:.1e} m RMS"
            if best
            else "none"
        )
        + f"; constants both feasible and accurate (< {acc:g} m): "
        + (", ".join(format(x, ".3g") for x in both) or "none")
    )
    conds = {
        "band law feasible and accurate off the band": band_ok,
        "no constant both feasible and accurate": not both,
    }
    return _check(name, conds, text, nums)


def _c2(name: str, s: dict[str, Any], eps: float) -> Check:
    m = s["methods"]
    two, one, exact, isvd = (
        m["dls-band-online"],
        m["dls-band-online-1"],
        m["dls-band-exact"],
        m["dls-band-isvd"],
    )
    e2 = two["max_estimator_error"]
    rel = THRESHOLDS["match_rel"]
    same = all(
        abs(two[k] - exact[k]) <= rel * max(abs(exact[k]), 1e-9)
        for k in ("peak_joint_speed_ratio", "peak_position_error", "peak_orientation_error")
    )
    reseed = two.get("estimator_reseed_fraction", 0.0) or 0.0
    conds = {
        f"two-value error < {THRESHOLDS['estimate_rel']:.0%} of eps": e2 is not None
        and e2 < THRESHOLDS["estimate_rel"] * eps,
        "on-line run matches the exact-SVD run": same,
        f"re-seeds on <= {THRESHOLDS['reseed_fraction']:.0%} of the samples": reseed
        <= THRESHOLDS["reseed_fraction"],
    }
    nums = {
        "two_value_error": e2,
        "one_value_error": one["max_estimator_error"],
        "incremental_svd_error": isvd["max_estimator_error"],
        "reseed_fraction": reseed,
        "matches_exact_svd_run": same,
        "filtered_peak_speed_ratio": m["filtered"]["peak_joint_speed_ratio"],
        "filtered_one_value_peak_speed_ratio": m["filtered-1"]["peak_joint_speed_ratio"],
    }
    text = (
        f"max |estimate - s_min|: two-value {e2:.1e}, one-value {one['max_estimator_error']:.1e}, "
        f"incremental "
        f"SVD {isvd['max_estimator_error']:.1e} (eps {eps:g}); re-seeded on {100 * reseed:.2f} % of the "
        f"samples; "
        f"the on-line run {'matches' if same else 'differs from'} the exact-SVD run (within {rel:.0%}); "
        f"filtered "
        f"peak speed {m['filtered']['peak_joint_speed_ratio']:.2f} (two values) vs "
        f"{m['filtered-1']['peak_joint_speed_ratio']:.2f} (one value) x limit"
    )
    return _check(name, conds, text, nums)


def _c3(name: str, s: dict[str, Any]) -> Check:
    m = s["methods"]
    on, w = m["dls-band-online"], m["weighted"]
    kept, moved = (
        ("position", "orientation") if s["deweighted"] == "orientation" else ("orientation", "position")
    )
    k_w, k_u = w[f"peak_{kept}_error"], on[f"peak_{kept}_error"]
    acc = w["rms_position_error_outside_band"] < THRESHOLDS["accurate_outside"]
    conds = {
        f"{kept} error below {THRESHOLDS['keep_rel']:g} x the unweighted one": k_w
        < THRESHOLDS["keep_rel"] * max(k_u, 1e-300),
        f"{moved} error grows": w[f"peak_{moved}_error"] >= on[f"peak_{moved}_error"],
        f"off-band RMS < {THRESHOLDS['accurate_outside']:g} m": acc,
    }
    grows = conds[f"{moved} error grows"]
    nums = {
        "deweighted": s["deweighted"],
        f"weighted_peak_{kept}_error": k_w,
        f"unweighted_peak_{kept}_error": k_u,
        f"weighted_peak_{moved}_error": w[f"peak_{moved}_error"],
        f"unweighted_peak_{moved}_error": on[f"peak_{moved}_error"],
        "weighted_rms_position_error_outside_band": w["rms_position_error_outside_band"],
        "weighted_damped_fraction": w["damped_fraction"],
        "weighted_peak_speed_ratio": w["peak_joint_speed_ratio"],
    }
    unit = (1e3, "mm") if kept == "position" else (57.29578, "deg")
    text = (
        f"{s['deweighted']} de-weighted: peak {kept} error {unit[0] * k_w:.3g} {unit[1]} weighted vs "
        f"{unit[0] * k_u:.3g} {unit[1]} unweighted; the {moved} error grows "
        f"{'yes' if grows else 'NO'}; off-band RMS {w['rms_position_error_outside_band']:.1e} m; "
        f"damped on "
        f"{100 * w['damped_fraction']:.1f} % of the samples; peak speed "
        f"{w['peak_joint_speed_ratio']:.2f} x limit"
    )
    return _check(name, conds, text, nums)


def _c4(name: str, s: dict[str, Any], rates: dict[str, Any]) -> Check:
    m = s["methods"]
    on, off = m["dls-band-online"], m["dls-band-online-open"]
    fp, fo = THRESHOLDS["final_position"], THRESHOLDS["final_orientation"]
    rec = on["final_position_error"] < fp and on["final_orientation_error"] < fo
    stays = off["final_position_error"] >= fp or off["final_orientation_error"] >= fo
    meas, theo = rates["measured"], rates["theory"]
    rate_ok = all(
        abs(meas[k] - theo[k]) <= THRESHOLDS["rate_rel"] * theo[k] for k in ("position", "orientation")
    )
    lim = m["dls-band-online-limited"]
    nums = {
        "final_position_error": on["final_position_error"],
        "final_orientation_error": on["final_orientation_error"],
        "open_final_position_error": off["final_position_error"],
        "open_final_orientation_error": off["final_orientation_error"],
        "limited_final_position_error": lim["final_position_error"],
        "rates_match_theory": rate_ok,
    }
    text = (
        f"final error closed loop {on['final_position_error']:.1e} m / "
        f"{on['final_orientation_error']:.1e} rad, "
        f"open loop {off['final_position_error']:.1e} m / {off['final_orientation_error']:.1e} rad, "
        f"closed loop "
        f"with limits {lim['final_position_error']:.1e} m"
    )
    conds = {
        "closed loop converges": rec,
        "open loop does not": stays,
        "measured rates match the theory": rate_ok,
    }
    return _check(name, conds, text, nums)


def _c1_notes(checks: tuple[Check, ...]) -> list[str]:
    """What the best feasible constant means for C1: it rests on what counts as accurate."""
    notes = []
    for c in checks:
        n = c.numbers
        if n["best_feasible_constant"] is None:
            continue
        ratio = n["best_feasible_constant_rms_outside"] / max(
            n["band_rms_position_error_outside_band"], 1e-300
        )
        notes.append(
            f"{c.scenario}: with feedback the constant lam = {n['best_feasible_constant']:.3g} is "
            f"feasible with "
            f"{n['best_feasible_constant_rms_outside']:.1e} m RMS off the band ({ratio:.2g} x the band "
            f"law's): "
            "the constant fails only in the sense that its small steady error counts as inaccurate "
            f"(threshold {THRESHOLDS['accurate_outside']:g} m); on this path it is a usable alternative"
        )
    return notes


def _crossing(doc: dict[str, Any]) -> dict[str, dict[str, Any]]:
    return {k: v for k, v in doc["scenarios"].items() if v.get("kind", "crossing") == "crossing"}


def evaluate_premise(doc: dict[str, Any]) -> Claim:
    """P0 on every crossing scenario of the metrics document ``doc``."""
    return Claim("P0", PREMISE["P0"], tuple(_p0(n, s) for n, s in _crossing(doc).items()))


def evaluate_claims(doc: dict[str, Any]) -> list[Claim]:
    """C1-C4 from a metrics.json-style ``doc`` ("scenarios", "parameters", "rates")."""
    eps = doc["parameters"]["eps_band"]
    sc = _crossing(doc)
    fns: dict[str, Callable[[str, dict[str, Any]], Check]] = {
        "C1": _c1,
        "C2": lambda n, s: _c2(n, s, eps),
        "C3": _c3,
        "C4": lambda n, s: _c4(n, s, doc["rates"]),
    }
    out = [Claim(k, CLAIMS[k], tuple(fn(n, s) for n, s in sc.items())) for k, fn in fns.items()]
    out[0] = Claim("C1", CLAIMS["C1"], out[0].checks, tuple(_c1_notes(out[0].checks)))
    stay = doc["scenarios"].get("wrist-stay")
    if stay is not None:
        on = stay["methods"]["dls-band-online"]
        note = (
            f"where C4 stops: with the goal along the lost direction (wrist-stay) the band law keeps "
            f"{1e3 * on['final_position_error']:.3g} mm / {57.29578 * on['final_orientation_error']:.3g} "
            f"deg at the "
            "end of the hold: the error along u_m converges at k s_m^2 / (s_m^2 + lam^2), which vanishes "
            "on the "
            "singularity"
        )
        out[3] = Claim("C4", CLAIMS["C4"], out[3].checks, (note,))
    return out
