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
"partly" or "not supported" with its numbers, or "not evaluable" when a number it needs is
undefined (a metric over an empty set: None/NaN), which never counts for or against a claim.

Each claim is judged over a grid of *conditions* (:class:`Condition`): C1 over the accuracy
threshold x the gain K x the orientation error form, led by the open-loop comparison; C3 over
the weighted method's band scale; C4 over the rate tolerance. A condition's verdict combines
its scenarios; the claim's verdict combines its conditions ("supported" only if it holds under
every one that could be judged); its headline names the reference condition (the project's own
parameters) and every condition, one change away from it, that flips the verdict. A condition
the quick run does not simulate is "not judged in the quick run".

Feasibility is part of every judgement of accuracy: a method counts as accurate only where it
stays within the speed limits (C1), or is compared on its ``-limited`` run (C3: both methods
on their saturated runs unless both are within the limits unsaturated; C4: the band law's
``-limited`` run when the plain one exceeds a limit).
"""

from __future__ import annotations

from collections.abc import Callable
import math
from dataclasses import dataclass, field
from typing import Any

from dlsik.experiments.conditions import C1_ERRORS, C1_GAINS, C1_THRESHOLDS

__all__ = [
    "Check",
    "Claim",
    "Condition",
    "NOT_EVALUABLE",
    "NOT_JUDGED",
    "headline",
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
    "rate_rel": 0.1,  # C4: the measured decay after the band within this relative distance of the prediction
}
C4_TOLERANCES: tuple[float, ...] = (0.05, 0.1, 0.2)
NOT_EVALUABLE = "not evaluable"
NOT_JUDGED = "not judged in the quick run"
_JUDGED = ("supported", "partly", "not supported")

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
class Condition:
    """One grid point of a claim: its keys (threshold, gain, ...), its verdict and its checks."""

    keys: dict[str, Any]
    checks: tuple[Check, ...]
    reason: str = ""  # why it is not judged (quick run, unstable, ...), if so

    @property
    def verdict(self) -> str:
        if self.reason:
            return NOT_JUDGED if self.reason == NOT_JUDGED else NOT_EVALUABLE
        return combine([c.verdict for c in self.checks])

    def to_json(self) -> dict[str, Any]:
        out = {**self.keys, "verdict": self.verdict}
        if self.reason and self.reason != NOT_JUDGED:
            out["reason"] = self.reason
        return out


@dataclass(frozen=True)
class Claim:
    key: str
    text: str
    checks: tuple[Check, ...]
    notes: tuple[str, ...] = ()
    conditions: tuple[Condition, ...] = ()
    reference: dict[str, Any] = field(default_factory=dict)

    @property
    def verdict(self) -> str:
        if self.conditions:
            return combine([c.verdict for c in self.conditions])
        return combine([c.verdict for c in self.checks])

    @property
    def headline(self) -> str:
        return headline(self.conditions, self.reference) if self.conditions else ""

    def to_json(self) -> dict[str, Any]:
        return {
            "verdict": self.verdict,
            "text": self.text,
            "headline": self.headline,
            "reference": dict(self.reference),
            "conditions": [c.to_json() for c in self.conditions],
            "evidence": {c.scenario: {"verdict": c.verdict, **c.numbers} for c in self.checks},
            "notes": list(self.notes),
        }


def combine(verdicts: list[str]) -> str:
    """All "supported" -> "supported"; none "supported" or "partly" -> "not supported"; else "partly".

    "not evaluable" and "not judged in the quick run" are left out; nothing left: "not evaluable".
    """
    judged = [v for v in verdicts if v in _JUDGED]
    if not judged:
        return NOT_EVALUABLE
    if all(v == "supported" for v in judged):
        return "supported"
    if not any(v in ("supported", "partly") for v in judged):
        return "not supported"
    return "partly"


def _fmt_key(key: str, value: Any) -> str:
    if key == "threshold":
        return f"threshold {value:.0e} m"
    if key == "gain":
        return f"K = {value:g} 1/s"
    if key == "band_scale":
        return f"band scale {value:.3g}"
    if key == "tolerance":
        return f"tolerance {value:.0%}"
    if key == "loop":
        return f"{value} loop"
    return str(value)


def describe(keys: dict[str, Any]) -> str:
    """A condition's keys as words: "closed loop, threshold 1e-06 m, K = 100 1/s, quaternion"."""
    return ", ".join(_fmt_key(k, v) for k, v in keys.items())


def headline(conditions: tuple[Condition, ...], reference: dict[str, Any]) -> str:
    """The verdict at the reference condition and each one-key change from it that flips it.

    For C1 the open-loop rows are compared with the open-loop reference (same threshold).
    """

    def ref_of(c: Condition) -> Condition | None:
        want = dict(reference)
        if c.keys.get("loop") == "open":
            want = {"loop": "open", "threshold": reference.get("threshold")}
        return next((r for r in conditions if r.keys == want), None)

    ref = next((r for r in conditions if r.keys == reference), None)
    judged = [c for c in conditions if c.verdict in _JUDGED]
    held = [c for c in judged if c.verdict == "supported"]
    parts = []
    open_ref = next((c for c in conditions if c.keys.get("loop") == "open" and ref_of(c) is c), None)
    if open_ref is not None and open_ref is not ref:  # C1 leads with the open loop
        parts.append(
            f"open loop: {open_ref.verdict} at {describe({'threshold': open_ref.keys['threshold']})}"
        )
    if ref is not None:
        parts.append(f"{ref.verdict} at the reference ({describe(ref.keys)})")
    flips = []
    for c in conditions:
        base = ref_of(c)
        if base is None or c is base or c.verdict not in _JUDGED or base.verdict not in _JUDGED:
            continue
        diff = {k: v for k, v in c.keys.items() if base.keys.get(k) != v}
        if len(diff) == 1 and c.verdict != base.verdict:
            where = f" ({c.keys['loop']} loop)" if open_ref is not None and "loop" in c.keys else ""
            flips.append(f"to {c.verdict} with {describe(diff)}{where}")
    if flips:
        parts.append("flips " + ", ".join(flips))
    parts.append(f"holds under {len(held)} of {len(judged)} judged conditions")
    left = len(conditions) - len(judged)
    if left:
        parts.append(f"{left} not judged or not evaluable")
    return "; ".join(parts)


def _undefined(x: Any) -> bool:
    return x is None or (isinstance(x, float) and math.isnan(x))


def _check(name: str, conds: dict[str, bool | None], text: str, nums: dict[str, Any]) -> Check:
    """A check whose verdict follows its named conditions; the failed ones are listed in its numbers.

    A condition that is None could not be evaluated (an undefined metric): the check is then
    "not evaluable" and its ``undefined`` lists which.
    """
    undefined = [k for k, ok in conds.items() if ok is None]
    if undefined:
        return Check(name, NOT_EVALUABLE, text, {**nums, "failed": [], "undefined": undefined})
    met = list(conds.values())
    verdict = "supported" if all(met) else ("partly" if any(met) else "not supported")
    return Check(name, verdict, text, {**nums, "failed": [k for k, ok in conds.items() if not ok]})


def _num(x: Any, spec: str, scale: float = 1.0) -> str:
    """x * scale formatted, or "not evaluable" for an undefined metric."""
    return "not evaluable" if _undefined(x) else format(scale * x, spec)


def _lt(x: Any, bound: float) -> bool | None:
    return None if _undefined(x) else bool(x < bound)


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


# ---------------------------------------------------------------- C1


def _c1_data(s: dict[str, Any], gain: float, oe: str, ref: tuple[float, str]) -> tuple[Any, Any, str]:
    """(band-law metrics, constant sweep, reason) of the closed-loop C1 at (gain, oe)."""
    if (gain, oe) == ref:
        return s["methods"]["dls-band-online"], s.get("constant_sweep", []), ""
    for row in s.get("conditions", {}).get("c1_closed", []):
        if row["gain"] == gain and row["orientation_error"] == oe:
            if "skipped" in row["band"]:
                return None, None, row["band"]["skipped"]
            return row["band"], [p for p in row["constant_sweep"] if "skipped" not in p], ""
    return None, None, NOT_JUDGED


def _c1_check(
    name: str, band: dict[str, Any], sweep: list[dict[str, Any]], acc: float, key: str, what: str
) -> Check:
    """The band law feasible and within ``acc`` on ``key``; no feasible constant within it."""
    feasible = [p for p in sweep if p["peak_joint_speed_ratio"] <= 1.0]
    judged = [p for p in feasible if not _undefined(p.get(key))]
    both = [p["lam"] for p in judged if p[key] < acc]
    best = min(judged, key=lambda p: p[key]) if judged else None
    band_err = band.get(key)
    band_ok = None if _undefined(band_err) else bool(band["peak_joint_speed_ratio"] <= 1.0 and band_err < acc)
    nums = {
        "band_peak_speed_ratio": band["peak_joint_speed_ratio"],
        f"band_{key}": band_err,
        "constants_accurate_and_feasible": both,
        "best_feasible_constant": None if best is None else best["lam"],
        f"best_feasible_constant_{key}": None if best is None else best[key],
    }
    if key == "rms_position_error_outside_band":  # the names the report and older readers know
        nums["band_rms_position_error_outside_band"] = band_err
        nums["best_feasible_constant_rms_outside"] = nums[f"best_feasible_constant_{key}"]
    text = (
        f"band: {band['peak_joint_speed_ratio']:.2f} x limit, {what} {_num(band_err, '.1e')} m; "
        f"{len(feasible)} of {len(sweep)} constants feasible, "
        + (f"the most accurate (lam = {best['lam']:.3g}) {_num(best[key], '.1e')} m" if best else "none")
        + f"; feasible and within {acc:g} m: "
        + (", ".join(format(x, ".3g") for x in both) or "none")
    )
    conds = {
        f"band law feasible and {what} < {acc:g} m": band_ok,
        "no constant both feasible and accurate": None if not judged and band_ok is None else not both,
    }
    return _check(name, conds, text, nums)


def _c1_closed(
    name: str, s: dict[str, Any], acc: float, gain: float, oe: str, ref: tuple[float, str]
) -> Check | str:
    band, sweep, why = _c1_data(s, gain, oe, ref)
    if why:
        return why
    return _c1_check(name, band, sweep, acc, "rms_position_error_outside_band", "off-band RMS")


def _c1_open(name: str, s: dict[str, Any], acc: float) -> Check | str:
    rows = s.get("conditions", {}).get("c1_open_sweep")
    if rows is None:
        return NOT_JUDGED
    band = s["methods"].get("dls-band-online-open")
    if band is None:
        return NOT_JUDGED
    sweep = [p for p in rows if "skipped" not in p]
    return _c1_check(name, band, sweep, acc, "open_drift_outside_band", "open-loop error made off the band")


def _grid(
    crossing: dict[str, dict[str, Any]],
    keys: dict[str, Any],
    fn: Callable[[str, dict[str, Any]], Check | str],
) -> Condition:
    """One condition: ``fn`` on every crossing scenario (a string from fn: the reason it is not judged)."""
    out = [fn(n, s) for n, s in crossing.items()]
    reasons = [r for r in out if isinstance(r, str)]
    checks = tuple(c for c in out if isinstance(c, Check))
    if reasons and not checks:
        return Condition(keys, (), reasons[0])
    return Condition(keys, checks)


def _c1(doc: dict[str, Any], crossing: dict[str, dict[str, Any]]) -> Claim:
    p = doc["parameters"]
    ref = (float(p.get("k_p", 100.0)), p.get("orientation_error", "quaternion"))
    conds: list[Condition] = []
    for acc in C1_THRESHOLDS:
        conds.append(
            _grid(crossing, {"loop": "open", "threshold": acc}, lambda n, s, a=acc: _c1_open(n, s, a))
        )
    for acc in C1_THRESHOLDS:
        for k in C1_GAINS:
            for oe in C1_ERRORS:
                keys = {"loop": "closed", "threshold": acc, "gain": k, "orientation_error": oe}
                conds.append(
                    _grid(crossing, keys, lambda n, s, a=acc, kk=k, o=oe: _c1_closed(n, s, a, kk, o, ref))
                )
    reference = {
        "loop": "closed",
        "threshold": THRESHOLDS["accurate_outside"],
        "gain": ref[0],
        "orientation_error": ref[1],
    }
    ref_cond = next((c for c in conds if c.keys == reference), None)
    checks = (
        ref_cond.checks
        if ref_cond is not None
        else tuple(
            _c1_check(
                n,
                s["methods"]["dls-band-online"],
                s.get("constant_sweep", []),
                THRESHOLDS["accurate_outside"],
                "rms_position_error_outside_band",
                "off-band RMS",
            )
            for n, s in crossing.items()
        )
    )
    return Claim("C1", CLAIMS["C1"], checks, tuple(_c1_notes(checks)), tuple(conds), reference)


# ---------------------------------------------------------------- C2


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
        f"max |estimate - s_min|: two-value {_num(e2, '.1e')}, one-value {_num(one['max_estimator_error'], '.1e')}, "
        f"incremental SVD {_num(isvd['max_estimator_error'], '.1e')} (eps {eps:.3g}); re-seeded on "
        f"{100 * reseed:.2f} % of the samples; "
        f"the on-line run {'matches' if same else 'differs from'} the exact-SVD run (within {rel:.0%}); "
        f"filtered peak speed {m['filtered']['peak_joint_speed_ratio']:.2f} (two values) vs "
        f"{m['filtered-1']['peak_joint_speed_ratio']:.2f} (one value) x limit"
    )
    return _check(name, conds, text, nums)


# ---------------------------------------------------------------- C3


def _c3_weighted(s: dict[str, Any], scale: float, ref_scale: float) -> tuple[Any, Any] | str:
    m = s["methods"]
    if abs(scale - ref_scale) <= 1e-12 * max(1.0, ref_scale):
        return m["weighted"], m["weighted-limited"]
    for row in s.get("conditions", {}).get("c3_scales", []):
        if abs(row["scale"] - scale) <= 1e-12:
            w, wl = row["weighted"], row["weighted-limited"]
            if "skipped" in w or "skipped" in wl:
                return w.get("skipped") or wl["skipped"]
            return w, wl
    return NOT_JUDGED


def _c3(name: str, s: dict[str, Any], scale: float, ref_scale: float) -> Check | str:
    m = s["methods"]
    pair = _c3_weighted(s, scale, ref_scale)
    if isinstance(pair, str):
        return pair
    w_free, w_lim = pair
    on_free, on_lim = m["dls-band-online"], m["dls-band-online-limited"]
    matched = w_free["peak_joint_speed_ratio"] <= 1.0 and on_free["peak_joint_speed_ratio"] <= 1.0
    w, on, compared = (w_free, on_free, "unlimited") if matched else (w_lim, on_lim, "limited")
    kept, moved = (
        ("position", "orientation") if s["deweighted"] == "orientation" else ("orientation", "position")
    )
    k_w, k_u = w[f"peak_{kept}_error"], on[f"peak_{kept}_error"]
    acc = _lt(w["rms_position_error_outside_band"], THRESHOLDS["accurate_outside"])
    grows = w[f"peak_{moved}_error"] >= on[f"peak_{moved}_error"]
    conds = {
        f"{kept} error below {THRESHOLDS['keep_rel']:g} x the unweighted one": k_w
        < THRESHOLDS["keep_rel"] * max(k_u, 1e-300),
        f"{moved} error grows": grows,
        f"off-band RMS < {THRESHOLDS['accurate_outside']:g} m": acc,
    }
    nums = {
        "deweighted": s["deweighted"],
        "band_scale": scale,
        "compared": compared,
        f"weighted_peak_{kept}_error": k_w,
        f"unweighted_peak_{kept}_error": k_u,
        f"weighted_peak_{moved}_error": w[f"peak_{moved}_error"],
        f"unweighted_peak_{moved}_error": on[f"peak_{moved}_error"],
        "weighted_rms_position_error_outside_band": w["rms_position_error_outside_band"],
        "weighted_damped_fraction": w["damped_fraction"],
        "weighted_peak_speed_ratio": w_free["peak_joint_speed_ratio"],
        "unweighted_peak_speed_ratio": on_free["peak_joint_speed_ratio"],
    }
    unit = (1e3, "mm") if kept == "position" else (57.29578, "deg")
    unit_m = (1e3, "mm") if moved == "position" else (57.29578, "deg")
    text = (
        f"{s['deweighted']} de-weighted, band x {scale:.3g}, compared on the {compared} runs "
        f"(unlimited peak speeds {w_free['peak_joint_speed_ratio']:.2f} weighted, "
        f"{on_free['peak_joint_speed_ratio']:.2f} unweighted x limit): peak {kept} error "
        f"{unit[0] * k_w:.3g} {unit[1]} weighted vs {unit[0] * k_u:.3g} {unit[1]} unweighted; peak {moved} "
        f"error {unit_m[0] * w[f'peak_{moved}_error']:.3g} vs {unit_m[0] * on[f'peak_{moved}_error']:.3g} "
        f"{unit_m[1]} ({'grows' if grows else 'does not grow'}); off-band RMS "
        f"{_num(w['rms_position_error_outside_band'], '.1e')} m"
    )
    return _check(name, conds, text, nums)


def _c3_claim(doc: dict[str, Any], crossing: dict[str, dict[str, Any]]) -> Claim:
    from dlsik.experiments.conditions import c3_scales
    from dlsik.experiments.methods import Parameters

    p = doc["parameters"]
    low = float(p.get("weight_low", 0.1))
    ref_scale = p.get("weighted_band_scale") or low
    scales = c3_scales(Parameters(weight_low=low))
    conds = tuple(
        _grid(crossing, {"band_scale": sc}, lambda n, s, x=sc: _c3(n, s, x, ref_scale)) for sc in scales
    )
    reference = {"band_scale": ref_scale}
    ref_cond = next((c for c in conds if c.keys == reference), conds[0])
    return Claim("C3", CLAIMS["C3"], ref_cond.checks, (), conds, reference)


# ---------------------------------------------------------------- C4


def _rate_ok(meas: Any, pred: Any, tol: float) -> bool | None:
    if _undefined(meas) or _undefined(pred):
        return None
    return bool(abs(meas - pred) <= tol * pred)


def _c4(name: str, s: dict[str, Any], tol: float) -> Check:
    m = s["methods"]
    free, lim, off = m["dls-band-online"], m.get("dls-band-online-limited"), m["dls-band-online-open"]
    on, judged = (
        (free, "dls-band-online")
        if free["peak_joint_speed_ratio"] <= 1.0 or lim is None
        else (
            lim,
            "dls-band-online-limited",
        )
    )
    fp, fo = THRESHOLDS["final_position"], THRESHOLDS["final_orientation"]
    leaves = not _undefined(on.get("exit_time"))
    rates = {
        key: _rate_ok(on.get(f"exit_rate_{key}"), on.get(f"exit_rate_{key}_predicted"), tol)
        for key in ("position", "orientation")
    }
    conds: dict[str, bool | None] = {} if leaves else {"the run leaves the band": None}
    evaluable = {k: v for k, v in rates.items() if v is not None}
    if leaves and not evaluable:
        conds["a transient to measure after the band"] = None
    for key, ok in evaluable.items():
        conds[f"{key} error decays at the predicted rate (within {tol:.0%})"] = ok
    conds["closed loop converges"] = on["final_position_error"] < fp and on["final_orientation_error"] < fo
    conds["open loop does not"] = off["final_position_error"] >= fp or off["final_orientation_error"] >= fo
    nums = {
        "judged_on": judged,
        "exit_time": on.get("exit_time"),
        **{
            k: on.get(k)
            for k in (
                "exit_rate_position",
                "exit_rate_position_predicted",
                "exit_rate_orientation",
                "exit_rate_orientation_predicted",
            )
        },
        "final_position_error": on["final_position_error"],
        "final_orientation_error": on["final_orientation_error"],
        "open_final_position_error": off["final_position_error"],
        "open_final_orientation_error": off["final_orientation_error"],
        "limited_final_position_error": None if lim is None else lim["final_position_error"],
    }

    def rate(key: str) -> str:
        meas = on.get(f"exit_rate_{key}")
        pred = _num(on.get(f"exit_rate_{key}_predicted"), ".4g")
        if _undefined(meas):
            return f"the {key} error has no transient above its floor to measure (predicted {pred} 1/s)"
        return f"the {key} error decays at {meas:.4g} 1/s (predicted {pred})"

    text = (
        f"on {judged}: after the band (from t = {_num(on.get('exit_time'), '.3g')} s) {rate('position')}, "
        f"{rate('orientation')}; final error closed loop {on['final_position_error']:.1e} m / "
        f"{on['final_orientation_error']:.1e} rad, open loop {off['final_position_error']:.1e} m / "
        f"{off['final_orientation_error']:.1e} rad"
    )
    return _check(name, conds, text, nums)


def _c4_claim(doc: dict[str, Any], crossing: dict[str, dict[str, Any]]) -> Claim:
    conds = tuple(_grid(crossing, {"tolerance": t}, lambda n, s, x=t: _c4(n, s, x)) for t in C4_TOLERANCES)
    reference = {"tolerance": THRESHOLDS["rate_rel"]}
    ref_cond = next((c for c in conds if c.keys == reference), conds[0])
    notes: list[str] = []
    stay = doc["scenarios"].get("wrist-stay")
    if stay is not None:
        on = stay["methods"]["dls-band-online"]
        notes.append(
            f"where C4 stops: with the goal along the lost direction (wrist-stay) the band law keeps "
            f"{1e3 * on['final_position_error']:.3g} mm / {57.29578 * on['final_orientation_error']:.3g} "
            f"deg at the end of the hold: the error along u_m converges at k s_m^2 / (s_m^2 + lam^2), which "
            "vanishes on the singularity"
        )
    return Claim("C4", CLAIMS["C4"], ref_cond.checks, tuple(notes), conds, reference)


def _c1_notes(checks: tuple[Check, ...]) -> list[str]:
    """What the best feasible constant means for C1: it rests on what counts as accurate."""
    notes = []
    for c in checks:
        n = c.numbers
        best, band = (
            n.get("best_feasible_constant_rms_outside"),
            n.get("band_rms_position_error_outside_band"),
        )
        if n.get("best_feasible_constant") is None or _undefined(best) or _undefined(band):
            continue
        ratio = best / max(band, 1e-300)
        notes.append(
            f"{c.scenario}: with feedback the constant lam = {n['best_feasible_constant']:.3g} is feasible with "
            f"{best:.1e} m RMS off the band ({ratio:.2g} x the band law's): the constant fails only in the "
            f"sense that its small steady error counts as inaccurate (threshold "
            f"{THRESHOLDS['accurate_outside']:g} m; the conditions table shows the larger thresholds)"
        )
    return notes


def _crossing(doc: dict[str, Any]) -> dict[str, dict[str, Any]]:
    return {k: v for k, v in doc["scenarios"].items() if v.get("kind", "crossing") == "crossing"}


def evaluate_premise(doc: dict[str, Any]) -> Claim:
    """P0 on every crossing scenario of the metrics document ``doc``."""
    return Claim("P0", PREMISE["P0"], tuple(_p0(n, s) for n, s in _crossing(doc).items()))


def evaluate_claims(doc: dict[str, Any]) -> list[Claim]:
    """C1-C4 from a metrics.json-style ``doc`` ("scenarios", "parameters"), each over its conditions."""
    eps = doc["parameters"]["eps_band"]
    sc = _crossing(doc)
    c2 = Claim("C2", CLAIMS["C2"], tuple(_c2(n, s, eps) for n, s in sc.items()))
    return [_c1(doc, sc), c2, _c3_claim(doc, sc), _c4_claim(doc, sc)]
