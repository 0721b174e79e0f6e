"""The paper's four claims, checked against the numbers of a run (no verdict is hard-coded).

The 1994 paper's text is not available to us; the claims are the ones its abstract, its
successors (Chiaverini 1997) and docs/theory.md section 7 attribute to it. Every check below reads
metrics.json-style numbers and returns "supports", "contradicts" or "partly" with the evidence.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = ["Check", "Claim", "CLAIMS", "evaluate_claims"]

# thresholds of the checks (named, so the report can state them)
EXACT_OUTSIDE = 1e-6  # [m] band damping's RMS position error outside the band counts as "none"
FAR_ABOVE = 3.0  # the pseudoinverse's peak speed is "far above" band damping's by this factor
FINAL_POS, FINAL_ROT = 1e-5, 1e-4  # [m], [rad]: "recovered" after the band
EST_REL = 0.05  # the two-value estimate's error is "small" below this fraction of eps
MATCH_REL = 0.05  # on-line and exact estimates give "the same run" within this relative difference


@dataclass(frozen=True)
class Check:
    """One test of a claim on one scenario: verdict and the numbers behind it."""

    scenario: str
    verdict: str  # "supports" | "contradicts" | "partly"
    evidence: str


@dataclass(frozen=True)
class Claim:
    key: str
    text: str
    checks: tuple[Check, ...]

    @property
    def verdict(self) -> str:
        verdicts = {c.verdict for c in self.checks}
        if verdicts == {"supports"}:
            return "supported"
        if verdicts == {"contradicts"}:
            return "contradicted"
        return "partly supported" if "supports" in verdicts else "not supported"


CLAIMS = {
    "C1": "Near a singularity the pseudoinverse demands joint speeds far beyond the limits, while "
          "damped least squares keeps them bounded and passes through the singularity.",
    "C2": "Damping only inside a band around the singularity (scheduled on s_min) tracks exactly outside "
          "the band and stays feasible inside it; constant damping cannot do both (large: inaccurate "
          "everywhere; small: too fast near the singularity).",
    "C3": "The smallest singular value can be estimated on line, without an SVD each cycle, accurately "
          "enough to schedule the damping; where the two smallest cross, two values must be estimated.",
    "C4": "Closed-loop feedback recovers the error accumulated in the band once the arm leaves it (without "
          "it the error stays), and weighting puts the unavoidable error into the coordinates chosen.",
}


def _v(ok: bool, partial: bool = False) -> str:
    return "supports" if ok else ("partly" if partial else "contradicts")


def _c1(name: str, m: dict[str, Any]) -> Check:
    p, b = m["pinv"]["peak_joint_speed_ratio"], m["dls-band-online"]["peak_joint_speed_ratio"]
    ok = p > 1.0 and b <= 1.0 and p >= FAR_ABOVE * b
    return Check(name, _v(ok, p > b), f"peak speed / limit: pinv {p:.2f}, dls-band-online {b:.2f} "
                                      f"(ratio {p / max(b, 1e-12):.1f}; needs > 1, <= 1, >= {FAR_ABOVE:g}x)")


def _c2(name: str, m: dict[str, Any]) -> Check:
    band, small, large = m["dls-band-online"], m["dls-constant-small"], m["dls-constant-large"]
    rb, rl = band["rms_position_error_outside_band"], large["rms_position_error_outside_band"]
    conds = [rb < EXACT_OUTSIDE, band["peak_joint_speed_ratio"] <= 1.0, rl > 10 * max(rb, 1e-12),
             small["peak_joint_speed_ratio"] > 1.0]
    text = (f"RMS |e_p| outside band: band {rb:.1e} m (needs < {EXACT_OUTSIDE:g}), large constant {rl:.1e} m; "
            f"peak speed / limit: band {band['peak_joint_speed_ratio']:.2f}, small constant "
            f"{small['peak_joint_speed_ratio']:.2f}")
    return Check(name, _v(all(conds), sum(conds) >= 2), text)


def _c3(name: str, m: dict[str, Any], eps: float) -> Check:
    two, one, exact = m["dls-band-online"], m["dls-band-online-1"], m["dls-band-exact"]
    e2, e1 = two["max_estimator_error"], one["max_estimator_error"]
    same = all(abs(two[k] - exact[k]) <= MATCH_REL * max(abs(exact[k]), 1e-9)
               for k in ("peak_joint_speed_ratio", "peak_position_error", "peak_orientation_error"))
    small = e2 is not None and e2 < EST_REL * eps
    text = (f"max |estimate - s_min|: two-value {e2:.1e}, one-value {e1:.1e} (eps {eps:g}); on-line run "
            f"{'matches' if same else 'differs from'} the exact-SVD run (within {MATCH_REL:.0%})")
    if name == "wrist-shoulder":
        wrong = e1 is not None and e2 is not None and e1 > 10 * e2 and e1 > EST_REL * eps
        ratio = e1 / max(e2, 1e-300) if e1 is not None and e2 is not None else float("nan")
        text += (f"; the one-value estimate lost the smallest value where s5 and s6 are both small "
                 f"(its error {ratio:.1e} x the two-value one, {e1 / eps:.0%} of eps)" if wrong else
                 "; the one-value estimate did NOT lock onto the wrong value here")
        return Check(name, _v(small and same and wrong, small and same), text)
    return Check(name, _v(small and same, small or same), text)


def _c4(name: str, m: dict[str, Any], deweighted: str) -> Check:
    on, off, w = m["dls-band-online"], m["dls-band-online-open"], m["weighted"]
    rec = on["final_position_error"] < FINAL_POS and on["final_orientation_error"] < FINAL_ROT
    stays = off["final_position_error"] >= FINAL_POS or off["final_orientation_error"] >= FINAL_ROT
    if deweighted == "orientation":
        moved = (w["peak_position_error"] < on["peak_position_error"]
                 and w["peak_orientation_error"] >= on["peak_orientation_error"])
    else:
        moved = (w["peak_orientation_error"] < on["peak_orientation_error"]
                 and w["peak_position_error"] >= on["peak_position_error"])
    text = (f"final error with feedback {on['final_position_error']:.1e} m / {on['final_orientation_error']:.1e} rad, "
            f"open loop {off['final_position_error']:.1e} m / {off['final_orientation_error']:.1e} rad; weighted "
            f"({deweighted} de-weighted) peak {w['peak_position_error'] * 1e3:.3f} mm / "
            f"{w['peak_orientation_error']:.2e} rad vs unweighted {on['peak_position_error'] * 1e3:.3f} mm / "
            f"{on['peak_orientation_error']:.2e} rad")
    conds = [rec, stays, moved]
    return Check(name, _v(all(conds), sum(conds) >= 2), text)


def evaluate_claims(metrics: dict[str, Any], eps: float, deweighted: dict[str, str]) -> list[Claim]:
    """The four claims with one check per scenario, from metrics.json's "scenarios" part."""
    out = []
    for key, fn in (("C1", _c1), ("C2", _c2), ("C3", None), ("C4", None)):
        checks = []
        for name, entry in metrics.items():
            m = entry["methods"]
            if key == "C3":
                checks.append(_c3(name, m, eps))
            elif key == "C4":
                checks.append(_c4(name, m, deweighted[name]))
            else:
                checks.append(fn(name, m))  # type: ignore[misc]
        out.append(Claim(key, CLAIMS[key], tuple(checks)))
    return out
