"""report.md: what was run, the parameters and why, the tables, the claims (all from the numbers)."""

from __future__ import annotations

import math
from typing import Any

from dlsik.experiments.methods import METHODS, REASONS
from dlsik.report.claims import EXACT_OUTSIDE, FINAL_POS, FINAL_ROT, evaluate_claims

__all__ = ["render_report", "sweep_findings"]

_COLS = (("peak_joint_speed", "peak dq [rad/s]", 1.0, ".3g"), ("peak_joint_speed_ratio", "peak dq / limit", 1.0, ".2f"),
         ("peak_position_error", "peak e_p [mm]", 1e3, ".3g"), ("peak_orientation_error", "peak e_o [deg]",
                                                                  180 / math.pi, ".3g"),
         ("rms_position_error_outside_band", "RMS e_p out [mm]", 1e3, ".2e"),
         ("rms_orientation_error_outside_band", "RMS e_o out [deg]", 180 / math.pi, ".2e"),
         ("final_position_error", "final e_p [mm]", 1e3, ".1e"), ("final_orientation_error", "final e_o [deg]",
                                                                  180 / math.pi, ".1e"),
         ("max_estimator_error", "max est. error", 1.0, ".1e"), ("min_sigma", "min s_min", 1.0, ".1e"),
         ("time_in_band", "time in band [s]", 1.0, ".3f"))


def _fmt(value: Any, scale: float, spec: str) -> str:
    return "exact SVD" if value is None else format(value * scale, spec)


def _table(methods: dict[str, dict[str, Any]]) -> list[str]:
    head = "| method | " + " | ".join(c[1] for c in _COLS) + " |"
    lines = [head, "|" + "---|" * (len(_COLS) + 1)]
    for name, m in methods.items():
        lines.append(f"| {name} | " + " | ".join(_fmt(m[k], s, f) for k, _, s, f in _COLS) + " |")
    return lines


def sweep_findings(sweeps: dict[str, Any], qd_max: float) -> list[str]:
    """Sentences computed from the sweeps: the velocity-bound answer and the sample-time trend."""
    out = []
    for name in (k for k in sweeps if k not in ("grid", "miss")):
        band, vb = sweeps[name]["band"], sweeps[name]["velocity_bound"]
        ref = min(vb, key=lambda p: abs(p["qd_max"] - qd_max))
        feasible = [p for p in band if p["peak_joint_speed_ratio"] <= 1.0]
        if feasible:
            best = min(feasible, key=lambda p: p["peak_position_error"])
            better = ref["peak_position_error"] <= best["peak_position_error"] * 1.001
            out.append(
                f"- **{name}**: the velocity bound qd_max = {ref['qd_max']:g} peaks at "
                f"{ref['peak_joint_speed_ratio']:.2f} x limit with peak |e_p| {1e3 * ref['peak_position_error']:.3g} mm; "
                f"{len(feasible)} of {len(band)} band settings stay within the limits, the most accurate of them "
                f"(eps = {best['eps_band']:g}, lam_max = {best['lam_max']:g}) peaks at "
                f"{1e3 * best['peak_position_error']:.3g} mm -> the velocity bound is "
                f"{'as accurate or better' if better else 'LESS accurate in peak error'} among the feasible settings."
            )
            heaviest = (best["eps_band"] == max(p["eps_band"] for p in band)
                        and best["lam_max"] >= sorted({p["lam_max"] for p in band})[-2])
            if heaviest:
                out.append(f"- **{name}**: the most accurate feasible band setting is among the most heavily damped: "
                           "on this path the peak error is set by how far the path passes from the singular "
                           "configuration, not by the damping, so more damping costs little accuracy here.")
        else:
            out.append(f"- **{name}**: no band setting of the grid stays within the speed limits.")
        ordered = sorted(vb, key=lambda p: p["qd_max"])
        trend = [1e3 * p["peak_position_error"] for p in ordered]
        bumpy = any(b > a * 1.001 for a, b in zip(trend, trend[1:], strict=False))
        out.append(f"- **{name}**, velocity bound, peak |e_p| [mm] for qd_max = "
                   + ", ".join(format(p["qd_max"], "g") for p in ordered) + ": "
                   + ", ".join(format(e, ".3g") for e in trend)
                   + (" (not monotone: allowing more speed does not always lower the peak error)." if bumpy else "."))
        dts = sweeps[name]["dt"]
        first, last = dts[0], dts[-1]
        out.append(
            f"- **{name}**, sample time {1e3 * first['dt']:g} -> {1e3 * last['dt']:g} ms: RMS |e_p| outside the band "
            f"{first['rms_position_error_outside_band']:.1e} -> {last['rms_position_error_outside_band']:.1e} m, "
            f"peak speed {first['peak_joint_speed_ratio']:.2f} -> {last['peak_joint_speed_ratio']:.2f} x limit."
        )
    for name, pts in sweeps.get("miss", {}).items():
        scales = ", ".join(format(p["miss_scale"], "g") for p in pts)
        speeds = ", ".join(format(p["peak_joint_speed_ratio"], ".2f") for p in pts)
        errors = ", ".join(format(1e3 * p["peak_position_error"], ".3g") for p in pts)
        over = ", ".join(format(p["miss_scale"], "g") for p in pts if p["peak_joint_speed_ratio"] > 1.0)
        out.append(f"- **{name}**, miss scaled by {scales}: band peak speed {speeds} x limit, peak |e_p| {errors} mm"
                   + (f"; above the limits at scale {over}" if over else "") + ".")
    return out


def _robustness(sweeps: dict[str, Any], metrics: dict[str, Any]) -> list[str]:
    """How far the verdicts on band damping's speed carry: the miss sweep, read off the numbers."""
    pts = sweeps.get("miss", {})
    if not pts:
        return []
    lines = ["### How far this carries (from the miss sweep)", ""]
    for name, rows in pts.items():
        ok = [p["miss_scale"] for p in rows if p["peak_joint_speed_ratio"] <= 1.0]
        bad = [p for p in rows if p["peak_joint_speed_ratio"] > 1.0]
        per_miss = [p["peak_joint_speed_ratio"] / p["miss_scale"] for p in rows if p["miss_scale"] <= 1.0]
        text = (f"- {name}: band damping stays within the speed limits for miss scales "
                f"{', '.join(format(f, 'g') for f in ok) or 'none'} of those run")
        if bad:
            text += (f", not at {', '.join(format(p['miss_scale'], 'g') for p in bad)} (up to "
                     f"{max(p['peak_joint_speed_ratio'] for p in bad):.2f} x limit)")
        if len(per_miss) >= 2:
            how = "in proportion to" if max(per_miss) <= 1.3 * min(per_miss) else "with"
            text += (f"; up to scale 1 the peak speed grows {how} the miss (peak ratio / scale "
                     f"{min(per_miss):.2f}..{max(per_miss):.2f})")
        if name in metrics:
            m = metrics[name]["methods"]
            text += (f"; the same path without feedback (dls-band-online-open) peaks at "
                     f"{m['dls-band-online-open']['peak_joint_speed_ratio']:.2f} x limit against "
                     f"{m['dls-band-online']['peak_joint_speed_ratio']:.2f} with it")
        lines.append(text + ".")
    lines += ["", "The error a damped solution accumulates in the band is of the size of the miss, and the "
              "feedback turns it into a commanded twist K e: the damped bound |dq| <= |v_d + K e| / (2 lam) "
              "grows with it. The claims above hold for the default scenarios, not for every path.", ""]
    return lines


def render_report(res: Any, metrics: dict[str, Any], figures: dict[str, list[str]], command: str) -> str:
    """The whole report.md text."""
    p = res.parameters
    lines = ["# dlsik reproduction of the IRb2000 experiments (Chiaverini, Siciliano & Egeland 1994)", ""]
    lines += [f"Command: `{command}` ({'quick, coarse sweeps' if res.quick else 'full'} run, {res.seconds:.1f} s). "
              f"Versions: " + ", ".join(f"{k} {v}" for k, v in res.versions.items()) + ".", ""]
    lines += ["Simulation with exact kinematics of the IRb2000 model (`docs/theory.md section 8`: a model of the geometry, "
              "not the maker's calibration); the tool point is 0.15 m beyond the wrist centre. Every method "
              "runs the same trajectory at the same sample time, integrating q_{k+1} = q_k + T dq_k with "
              "dq = J#(q)(v_d + K e) (K = 0 for the open-loop methods). The paper's own band width, damping, "
              "gains and sample time are unknown; the values below are ours, and the sweeps show how the "
              "results move with them. Nothing here is measured on a robot.", ""]
    lines += ["## Scenarios", ""]
    for name, r in res.scenarios.items():
        par = ", ".join(f"{k} = {v:g}" for k, v in r.scenario.parameters.items())
        lines.append(f"- **{name}**: {r.scenario.description} ({par}; de-weighted for `weighted`: "
                     f"{r.scenario.deweighted}).")
    lines += ["", "Each path is a quintic straight line (position) with slerp (orientation), then a hold. It "
              "passes the singular configuration at a small miss: following it exactly needs a flip of q4/q6 "
              "(wrist) or q1 (shoulder) at about path speed / miss; a damped solution instead passes through "
              "the singularity (q5 or r changes sign) with an error of about the miss.", ""]
    lines += ["## Methods", "", "| method | what | feedback |", "|---|---|---|"]
    lines += [f"| {m.name} | {m.description} | {'yes' if m.feedback else 'no'} |" for m in METHODS]
    lines += ["", "## Parameters and why", "", "| parameter | value | why |", "|---|---|---|"]
    lines += [f"| {k} | {v} | {REASONS.get(k, '')} |" for k, v in p.to_dict().items()]
    lines += ["", f"'Inside the band' means the exact s_min of J along that run's own path is below eps = "
              f"{p.eps_band:g}; 'outside' excludes the first {p.settle_time:g} s after each exit (the recovery). "
              "Orientation errors are rotation angles. Speeds are compared with each joint's own limit.", ""]
    claims = evaluate_claims(metrics["scenarios"], p.eps_band,
                             {n: r.scenario.deweighted for n, r in res.scenarios.items()})
    lines += ["## The paper's four claims against these runs", ""]
    lines += [f"Thresholds: 'exact outside the band' = RMS |e_p| < {EXACT_OUTSIDE:g} m; 'recovered' = final "
              f"|e_p| < {FINAL_POS:g} m and angle < {FINAL_ROT:g} rad.", ""]
    for c in claims:
        lines += [f"### {c.key}: {c.verdict}", "", f"> {c.text}", ""]
        lines += [f"- {ch.scenario}: **{ch.verdict}** -- {ch.evidence}" for ch in c.checks]
        lines.append("")
    lines += _robustness(res.sweeps, metrics["scenarios"])
    for name, r in res.scenarios.items():
        lines += [f"## Scenario `{name}`", ""] + _table(metrics["scenarios"][name]["methods"]) + [""]
        d = r.details["weighted"]
        lines += [f"Weighted run, error split inside the band: peak |e_p| {1e3 * d['peak_position_error_inside_band']:.3g}"
                  f" mm, peak angle {math.degrees(d['peak_orientation_error_inside_band']):.3g} deg "
                  f"(unweighted band: {1e3 * r.details['dls-band-online']['peak_position_error_inside_band']:.3g} mm, "
                  f"{math.degrees(r.details['dls-band-online']['peak_orientation_error_inside_band']):.3g} deg).", ""]
        on = r.details["dls-band-online"]
        lines += [f"Damped (lam > 0) for {100 * on['damped_fraction']:.0f} % of the samples with dls-band-online and "
                  f"{100 * d['damped_fraction']:.0f} % with weighted (whose schedule runs on the weighted Jacobian, "
                  "whose singular values the small weights shrink). Smallest gap between the two smallest singular "
                  f"values along dls-band-online: {on['min_gap_two_smallest']:.2e} (a true crossing would be 0).", ""]
        reseeds = {k: v.get("estimator_reseeds") for k, v in r.details.items() if v.get("estimator_reseeds") is not None}
        if reseeds:
            lines += ["Full-SVD re-seeds forced by the estimators' self-check: "
                      + ", ".join(f"{k} {v}" for k, v in reseeds.items()) + ".", ""]
        lines += [f"![{name} {i}]({f})" for i, f in enumerate(figures.get(name, []))] + [""]
    if res.sweeps:
        lines += ["## Trade-off: (eps, lam_max), the velocity bound, the sample time", ""]
        g = res.sweeps["grid"]
        lines += [f"Grid: eps {g['eps_band']}, lam_max {g['lam_max']}, qd_max {g['qd_max']} (|W_q dq| bound), "
                  f"dt {g['dt']} s, miss scale {g['miss_scale']} (dls-band-online; velocity-bound for qd_max).", ""]
        lines += sweep_findings(res.sweeps, p.qd_max) + [""]
        lines += [f"![sweep]({f})" for f in figures.get("sweeps", [])] + [""]
        lines += ["The band law leaves the trade-off to two numbers; the velocity bound fixes it by an objective: "
                  "at every cycle the least damping (least instantaneous task error) for which |W_q dq| <= qd_max "
                  "(Deo & Walker 1995). It guarantees the speed limit by construction, including the feedback "
                  "term K e that the band law's bound |dq| <= |v_d + K e| / (2 lam) has to absorb; it does not "
                  "minimise the error accumulated along the path, so its peak error need not be the smallest.", ""]
    return "\n".join(lines) + "\n"
