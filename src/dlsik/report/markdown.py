"""report.md: page one (what was run, the verdicts with their conditions, the three figures that
carry the claims, a recommendation for the arm, the departures from the paper), then the detail:
the conditions tables, scenarios, methods and parameters, one section per claim, the sweeps and
the paper-style tables (a ``-limited`` row only where it differs), timings and versions.

Every number in the text is read from the run's own metrics document (no measured value is
written into a template); no Python structure is printed as such.
"""

from __future__ import annotations

import math
from typing import Any

from dlsik.experiments.methods import METHODS, REASONS
from dlsik.report.claims import THRESHOLDS
from dlsik.report.departures import departures_for, page_one_departures
from dlsik.report.tables import (
    arm_recommendation,
    band_width_lines,
    conditions_table,
    grid_table,
    paper_table,
    recommendations,
    skipped_lines,
    sweep_findings,
)

__all__ = ["render_report"]

_FIGURE_OF = {"P0": "joints", "C1": "constant", "C2": "estimator", "C3": "split", "C4": "decay"}
_PAGE_ONE = (("C1", "constant"), ("C3", "split"), ("C4", "decay"))



def _page_one(res: Any, doc: dict[str, Any], figures: dict[str, list[str]], command: str) -> list[str]:
    robot = doc["robot"]
    p = doc["parameters"]
    kind = (
        "quick run: the same paths, speeds, gains and band as the full run, fewer methods and sweep points; "
        'conditions it does not simulate are marked "not judged in the quick run"'
        if res.quick
        else "full run"
    )
    ran = [n for n, e in doc["scenarios"].items()]
    na = doc.get("not_applicable", doc.get("missing_scenarios", {}))
    methods = sorted({m for e in doc["scenarios"].values() for m in e["methods"]})
    rule = doc.get("band_rule", {})
    lines = [
        f"# Reconstruction of the experiments of Chiaverini, Siciliano & Egeland (1994) on the {robot['name']}",
        "",
        "This is a reconstruction, not a rerun: the paths, the estimator's details and every parameter are the "
        "project's own (the departures from the paper are listed at the end of this page). Simulation with exact "
        "kinematics; nothing here is measured on a robot.",
        "",
        "## What was run",
        "",
        f"- Command: `{command}` ({kind}).",
        f"- Arm: {robot['name']}, {robot['dof']} joints ("
        + ("DH table in metrics.json" if "dh" in robot else f"URDF {robot.get('urdf', '')}")
        + ").",
        f"- Scenarios: {', '.join(ran) or 'none'}; not applicable on this arm: "
        + (", ".join(na) + " (reasons under Scenarios)." if na else "none."),
        f"- {len(methods)} runs per scenario, closed-loop IK dq = J#(q)(v_d + K e) integrated at T = "
        f"{p['dt'] * 1e3:g} ms, K = {p['k_p']:g} 1/s, band eps = {p['eps_band']:.3g}, lam_max = "
        f"{p['lam_max']:.3g}" + (f" ({rule['rule']}; factor {rule['scale']:.3g} here)" if rule else "") + ".",
    ]
    hw = doc.get("hardware")
    if hw:
        dts = [c["dt"] * 1e3 for c in hw["cases"]]
        lines.append(
            f"- Hardware effects (`--hardware`): {len(hw['cases'])} cases of the band law at T = {min(dts):g} to "
            f"{max(dts):g} ms (delay, quantisation, noise, saturation); their verdicts under Hardware effects."
        )
    lines += [
        "",
        "## Verdicts",
        "",
        "| | claim | verdict | where it holds and where it flips |",
        "|---|---|---|---|",
    ]
    for key, c in [("P0", doc["premise"]["P0"]), *doc["claims"].items()]:
        lines.append(
            f"| {key} | {c['text']} | **{c['verdict']}** | {c.get('headline') or 'judged at the reference only'} |"
        )
    lines += [
        "",
        "A condition's verdict is *supported* when every crossing scenario supports it, *not supported* when "
        "none does even in part, *partly* otherwise; a claim is *supported* only under every condition that "
        "could be judged. A scenario whose number is undefined (a metric over no samples) is *not evaluable* "
        "and counts neither way. The claims are worded as the paper's abstract and later work attribute them to "
        "it (departure from the paper: its full text was not available to the project). The conditions "
        "tables follow the figures.",
        "",
        "## The figures that carry the claims",
        "",
    ]
    captions = {
        "C1": "C1: constant damping against the band law (peak speed / limit against the error off the band)",
        "C3": "C3: the weighted method's position/orientation split, compared at matched feasibility",
        "C4": "C4: the error decay after the band on the scenario runs, against the predicted rate",
    }
    for key, group in _PAGE_ONE:
        for f in figures.get(group, []):
            lines += [f"![{captions[key]}]({f})", "", f"*{captions[key]}.*", ""]
    lines += ["## Recommendation", "", arm_recommendation(doc), "", "## Departures from the paper", ""]
    lines += [f"- {d}" for d in page_one_departures(doc)]
    lines += ["", "Each section below repeats, in place, the departures that concern it.", ""]
    return lines


_THRESHOLD_TEXT = {
    "accurate_outside": "accurate off the band (C1 reference, C3) [m]",
    "far_above": "far above the limit (P0) [x limit]",
    "final_position": "converged at the end (C4) [m]",
    "final_orientation": "converged at the end (C4) [rad]",
    "estimate_rel": "small estimator error (C2) [x eps]",
    "match_rel": "on-line run matches the exact one (C2) [relative]",
    "reseed_fraction": "most samples re-seeded (C2) [share]",
    "keep_rel": "kept error against the unweighted one (C3) [x]",
    "rate_rel": "decay rate against the prediction (C4 reference) [relative]",
}


def _conditions(doc: dict[str, Any]) -> list[str]:
    lines = ["## Verdicts under their conditions", ""]
    lines += ["| threshold | value |", "|---|---|"]
    lines += [f"| {_THRESHOLD_TEXT.get(k, k)} | {v:g} |" for k, v in THRESHOLDS.items()] + [""]
    for key, c in doc["claims"].items():
        table = conditions_table(c)
        if not table:
            continue
        lines += [f"### {key}: {c['verdict']}", "", c.get("headline", ""), ""] + table + [""]
        if key == "C1":
            lines += [f"- {d}" for d in departures_for("C1-conditions", doc)] + [""]
    return lines


def _scenarios(res: Any, doc: dict[str, Any]) -> list[str]:
    lines = ["## Scenarios", ""]
    for name, r in res.scenarios.items():
        par = ", ".join(f"{k} = {v:g}" for k, v in r.scenario.parameters.items())
        lines.append(
            f"- **{name}** ({doc['scenarios'][name]['kind']}): {r.scenario.description} ({par}; "
            f"de-weighted for `weighted`: {r.scenario.deweighted})."
        )
    for name, why in doc["missing_scenarios"].items():
        lines.append(f"- **{name}**: not applicable on this arm: {why}.")
    lines += [
        "",
        "Each crossing path passes its singular configuration at a small miss: following it exactly needs "
        "a flip at about path speed / miss; a damped solution passes through the singularity with an error "
        "of about the miss, which feedback removes afterwards. Measured band edges along the band runs:",
        "",
    ]
    lines += band_width_lines(doc["band_width"], doc["parameters"]["eps_band"]) + [""]
    return lines


def _esc(text: str) -> str:
    """Text for a table cell: its own '|' (a norm |x|) escaped, so that it does not end the cell."""
    return str(text).replace("|", "\\|")


def _value(v: Any) -> str:
    if v is None:
        return "default"
    if isinstance(v, float):
        return format(v, ".4g")
    return str(v)


def _rate_pose_note(measured: dict[str, Any]) -> str:
    """Whether the hold that measured the rates was damped (then its rates are the damped law's,
    k s^2 / (s^2 + lam^2) along the small directions, not the theory's)."""
    lam2 = measured.get("damped") or 0.0
    if lam2 <= 0.0:
        return "undamped there, so the rates are the law's own"
    return (
        f"damped there (lam^2 up to {lam2:.2g}: the pose is inside the band), so the rates are the damped "
        "law's, k s^2 / (s^2 + lam^2) along the small directions, below the theory's"
    )


def _parameters(res: Any, doc: dict[str, Any]) -> list[str]:
    p = res.parameters
    lines = ["## Methods", "", "| method | what | estimator |", "|---|---|---|"]
    lines += [
        f"| {m.name} | {_esc(m.description)} | {'exact SVD' if m.exact_estimator else 'on-line'} |"
        for m in METHODS
    ]
    lines += [
        "",
        "Every method runs closed loop (its name), open loop (`-open`), with the joint limits enforced "
        "(`-limited`: joint speeds scaled down to their limits and joints stopped on their position limits, "
        "a saturation model of the hardware) and both (`-open-limited`).",
        "",
    ]
    lines += ["## Parameters and why", "", "| parameter | value | why |", "|---|---|---|"]
    lines += [f"| {k} | {_value(v)} | {_esc(REASONS.get(k, ''))} |" for k, v in p.to_dict().items()]
    rates = doc["rates"]
    m, t = rates["measured"], rates["theory"]
    left = math.exp(-m["orientation"] * p.settle_time)
    lines += [
        "",
        f"Convergence rates on a hold at the arm's best-conditioned start pose ({_rate_pose_note(m)}; C4 "
        f"itself is judged on the scenario runs): position "
        f"{m['position']:.4g} 1/s (theory -ln(1 - T k_p)/T = {t['position']:.4g}), orientation "
        f"{m['orientation']:.4g}"
        f" 1/s (theory {t['orientation']:.4g}: the quaternion error converges at about k_o/2, the "
        f"angle-axis error at k_o). "
        f"After the settle time {p.settle_time:g} s the orientation error is still {left:.2g} of its "
        f"size at the "
        f"exit (position: {math.exp(-m['position'] * p.settle_time):.2g}); choosing k_o = 2 k_p would "
        f"give both "
        "the same rate.",
        "",
    ]
    lines += [f"- {d}" for d in departures_for("rates", doc)] + [""]
    lines += [
        f"'Inside the band' means the exact s_min of J along the run's own path is below eps = "
        f"{p.eps_band:.3g}; "
        f"'off-band' excludes the first {p.settle_time:g} s after each exit. Orientation errors are rotation "
        "angles; speeds are compared with each joint's own limit.",
        "",
    ]
    return lines


def _claim_section(
    key: str, c: dict[str, Any], figures: dict[str, list[str]], claims_obj: Any, doc: dict[str, Any]
) -> list[str]:
    lines = [f"## {key}: {c['verdict']}", "", f"> {c['text']}", ""]
    lines += [f"- {d}" for d in departures_for(key, doc)] + [""]
    if c.get("headline"):
        lines += [f"Under its conditions: {c['headline']}. At the reference:", ""]
    for check in claims_obj.checks:
        lines.append(f"- {check.scenario}: **{check.verdict}** -- {check.text}")
    lines += [f"- {note}" for note in claims_obj.notes]
    for ch in claims_obj.checks:
        if ch.verdict == "not evaluable":
            lines.append(
                f"- Not evaluable on {ch.scenario}: " + "; ".join(ch.numbers.get("undefined", [])) + "."
            )
        elif ch.verdict != "supported":
            lines.append(f"- Why not on {ch.scenario}: failed " + "; ".join(ch.numbers["failed"]) + ".")
    figs = figures.get(_FIGURE_OF[key], [])
    lines += [""] + [f"![{key}]({f})" for f in figs] + [""]
    return lines


def _hardware(doc: dict[str, Any]) -> list[str]:
    """The hardware-effects section (``--hardware``): the cases, the verdicts, the numbers per scenario."""
    hw = doc.get("hardware")
    if not hw:
        return []
    th = hw["thresholds"]
    lines = [
        "## Hardware effects",
        "",
        "The band law on the crossing scenarios with what a controller adds: sample time, a command delay, "
        "encoder quantisation and noise on the measured q, speed and acceleration saturation (one at a time at "
        "4 ms, then all together); K = min(k_p, 0.25 / T), since a one-sample delay is stable only for T K < 1. "
        f"Verdicts: *feasible* the command within the speed limits before saturation; *estimator* its error "
        f"below {th['estimate_rel']:.0%} of eps against the exact s_min of the J the controller saw; *accurate* "
        f"the RMS position error off the band below {th['accurate_outside']:g} m; *converges* the final error "
        f"below {th['final_position']:g} m / {th['final_orientation']:g} rad.",
        "",
        *[f"- {d}" for d in departures_for("hardware", doc)],
        "",
        "| case | T [ms] | delay | quantum [rad] | noise [rad] | acc. limit [x limit / s] | feasible | estimator "
        "| accurate | converges |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for case, v in zip(hw["cases"], hw["verdicts"], strict=True):
        lines.append(
            f"| {case['label']} | {case['dt'] * 1e3:g} | {case['delay_samples']} | {case['encoder_resolution']:.2g} | "
            f"{case['q_noise']:.2g} | {case['acceleration_limit']:g} | {v['feasible']} | {v['estimator']} | "
            f"{v['accurate']} | {v['converges']} |"
        )
    lines += [
        "",
        "| scenario | case | K [1/s] | commanded peak dq / limit | peak ddq / limit [1/s] | peak e_p [mm] | "
        "off-band RMS e_p [mm] | final e_p [mm] | final e_o [deg] | max est. error |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, runs in hw["scenarios"].items():
        for label, r in runs.items():
            if r.get("diverged"):
                lines.append(f"| {name} | {label} | diverged: {r.get('reason', '')} ||||||||")
                continue
            lines.append(
                f"| {name} | {label} | {r['gain']:.3g} | {r['commanded_peak_speed_ratio']:.2f} | "
                f"{_num(r['peak_joint_acceleration'], '.3g')} | {1e3 * r['peak_position_error']:.3g} | "
                f"{_num(r['rms_position_error_outside_band'], '.2e', 1e3)} | {1e3 * r['final_position_error']:.2e} | "
                f"{math.degrees(r['final_orientation_error']):.2e} | {r['max_estimator_error']:.1e} |"
            )
    return lines + [""]


def _num(x: Any, spec: str, scale: float = 1.0) -> str:
    return (
        "not evaluable" if x is None or (isinstance(x, float) and math.isnan(x)) else format(scale * x, spec)
    )


def _timings(res: Any, doc: dict[str, Any]) -> list[str]:
    sec = doc["seconds"]
    return [
        "## Timings and versions",
        "",
        "Timings: " + ", ".join(f"{k} {v:.1f} s" for k, v in sec.items()) + ".",
        "Versions: " + ", ".join(f"{k} {v}" for k, v in res.versions.items()) + ".",
        "",
    ]


def _figure_what(file: str) -> str:
    """What a scenario's figure shows, from its file name (for the image's alt text)."""
    kinds = {"estimator": "the on-line estimate", "joints": "joint speeds", "strip": "the arm passing"}
    return next((v for k, v in kinds.items() if file.endswith(f"_{k}.png")), "overview")


def render_report(res: Any, doc: dict[str, Any], figures: dict[str, list[str]], command: str) -> str:
    """The whole report.md text from the Results ``res`` and its metrics document ``doc``."""
    from dlsik.report.claims import evaluate_claims, evaluate_premise

    lines = (
        _page_one(res, doc, figures, command)
        + _conditions(doc)
        + _scenarios(res, doc)
        + _parameters(res, doc)
    )
    judged = {"P0": evaluate_premise(doc), **{c.key: c for c in evaluate_claims(doc)}}
    for key, c in [("P0", doc["premise"]["P0"]), *doc["claims"].items()]:
        lines += _claim_section(key, c, figures, judged[key], doc)
    lines += _hardware(doc)
    lines += ["## Recommendations in detail", ""] + recommendations(doc, res.sweeps) + [""]
    if res.sweeps:
        lines += ["## Sweeps", ""] + grid_table(res.sweeps["grid"]) + [""] + sweep_findings(res.sweeps) + [""]
        skipped = skipped_lines(res.sweeps)
        if skipped:
            lines += ["Points not simulated or dropped:", ""] + skipped + [""]
        lines += [
            f"![sweep: {f.removesuffix('.png').replace('_', ' ')}]({f})"
            for f in figures.get("gain", []) + figures.get("sweeps", [])
        ] + [""]
    lines += [
        "## Results per scenario (the paper's quantities)",
        "",
        "A run with the limits enforced (`limits on`) is listed only where it differs from the same run "
        "without them; accelerations and jerks are finite differences of dq_i / limit_i.",
        "",
    ]
    for name, r in res.scenarios.items():
        lines += [f"### Scenario `{name}`", ""] + paper_table(doc["scenarios"][name]["methods"]) + [""]
        reseeds = {k: v.get("estimator_reseeds") for k, v in r.details.items() if v.get("estimator_reseeds")}
        if reseeds:
            lines += [
                "Full-SVD re-seeds forced by the estimators' self-check: "
                + ", ".join(f"{k} {v}" for k, v in reseeds.items())
                + ".",
                "",
            ]
        lines += [f"![{name}: {_figure_what(f)}]({f})" for f in figures.get(name, [])] + [""]
    lines += _timings(res, doc)
    return "\n".join(lines) + "\n"
