"""report.md: what was run, the parameters and why, the paper-style tables, one section per claim
with its figure and verdict, the recommendations, the measured band widths and the timings.

Every number in the text is read from the run's own metrics document (no measured value is
written into a template).
"""

from __future__ import annotations

import math
from typing import Any

from dlsik.experiments.methods import METHODS, REASONS
from dlsik.report.claims import THRESHOLDS
from dlsik.report.tables import band_width_lines, paper_table, recommendations, sweep_findings

__all__ = ["render_report"]

_FIGURE_OF = {"P0": "joints", "C1": "constant", "C2": "estimator", "C3": "overview", "C4": "gain"}


def _header(res: Any, doc: dict[str, Any], command: str) -> list[str]:
    sec = doc["seconds"]
    robot = doc["robot"]
    lines = [f"# dlsik reproduction of Chiaverini, Siciliano & Egeland (1994) on the {robot['name']}", ""]
    kind = (
        "quick: every path 4x shorter and faster, coarse sweeps -- a test of the pipeline, not the report"
        if res.quick
        else "full run"
    )
    lines += [f"Command: `{command}` ({kind})."]
    lines += [
        "Timings: " + ", ".join(f"{k} {v:.1f} s" for k, v in sec.items()) + ".",
        "Versions: " + ", ".join(f"{k} {v}" for k, v in res.versions.items()) + ".",
        "",
    ]
    lines += [
        f"Robot: {robot['name']} ({robot['dof']} joints; source: {robot['source']}; "
        + ("DH table in metrics.json" if "dh" in robot else f"URDF {robot.get('urdf', '')}")
        + "). "
        "Simulation with exact kinematics; nothing here is measured on a robot. Every method runs the same "
        "trajectory at the same sample time, integrating q_{k+1} = q_k + T dq_k with dq = J#(q)(v_d + K e) "
        "(K = 0 open loop). The paper's own band width, damping, gains and sample time are unknown: the "
        "values below are ours, and the sweeps show how the results move with them.",
        "",
    ]
    return lines


def _summary(doc: dict[str, Any]) -> list[str]:
    lines = ["## Verdicts", "", "| | claim | verdict |", "|---|---|---|"]
    for key, c in [("P0", doc["premise"]["P0"]), *doc["claims"].items()]:
        lines.append(f"| {key} | {c['text']} | **{c['verdict']}** |")
    lines += [
        "",
        "A claim is *supported* when every crossing scenario supports it, *not supported* when none does "
        "even in part, *partly* otherwise. Thresholds: "
        + ", ".join(f"{k} = {v:g}" for k, v in THRESHOLDS.items())
        + " (metres, radians, fractions).",
        "",
    ]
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
        lines.append(f"- **{name}**: not run on this arm: {why}.")
    lines += [
        "",
        "Each crossing path passes its singular configuration at a small miss: following it exactly needs "
        "a flip at about path speed / miss; a damped solution passes through the singularity with an error "
        "of about the miss, which feedback removes afterwards. Measured band edges along the band runs:",
        "",
    ]
    lines += band_width_lines(doc["band_width"], doc["parameters"]["eps_band"]) + [""]
    return lines


def _parameters(res: Any, doc: dict[str, Any]) -> list[str]:
    p = res.parameters
    lines = ["## Methods", "", "| method | what | estimator |", "|---|---|---|"]
    lines += [
        f"| {m.name} | {m.description} | {'exact SVD' if m.exact_estimator else 'on-line'} |" for m in METHODS
    ]
    lines += [
        "",
        "Every method runs closed loop (its name), open loop (`-open`), with the joint limits enforced "
        "(`-limited`: joint speeds scaled down to their limits and joints stopped on their position limits, "
        "a saturation model of the hardware) and both (`-open-limited`).",
        "",
    ]
    lines += ["## Parameters and why", "", "| parameter | value | why |", "|---|---|---|"]
    lines += [f"| {k} | {v} | {REASONS.get(k, '')} |" for k, v in p.to_dict().items()]
    rates = doc["rates"]
    m, t = rates["measured"], rates["theory"]
    left = math.exp(-m["orientation"] * p.settle_time)
    lines += [
        "",
        f"Convergence rates outside the band (measured on a hold with a small initial error): position "
        f"{m['position']:.4g} 1/s (theory -ln(1 - T k_p)/T = {t['position']:.4g}), orientation "
        f"{m['orientation']:.4g}"
        f" 1/s (theory -ln(1 - T k_o/2)/T = {t['orientation']:.4g}: the quaternion error converges at "
        f"about k_o/2). "
        f"After the settle time {p.settle_time:g} s the orientation error is still {left:.2g} of its "
        f"size at the "
        f"exit (position: {math.exp(-m['position'] * p.settle_time):.2g}); choosing k_o = 2 k_p would "
        f"give both "
        "the same rate.",
        "",
    ]
    lines += [
        f"'Inside the band' means the exact s_min of J along the run's own path is below eps = "
        f"{p.eps_band:g}; "
        f"'off-band' excludes the first {p.settle_time:g} s after each exit. Orientation errors are rotation "
        "angles; speeds are compared with each joint's own limit.",
        "",
    ]
    return lines


def _claim_section(key: str, c: dict[str, Any], figures: dict[str, list[str]], claims_obj: Any) -> list[str]:
    lines = [f"## {key}: {c['verdict']}", "", f"> {c['text']}", ""]
    for check in claims_obj.checks:
        lines.append(f"- {check.scenario}: **{check.verdict}** -- {check.text}")
    lines += [f"- {note}" for note in claims_obj.notes]
    for ch in claims_obj.checks:
        if ch.verdict != "supported":
            lines.append(f"- Why not on {ch.scenario}: failed " + "; ".join(ch.numbers["failed"]) + ".")
    figs = figures.get(_FIGURE_OF[key], [])
    lines += [""] + [f"![{key}]({f})" for f in figs] + [""]
    return lines


def render_report(res: Any, doc: dict[str, Any], figures: dict[str, list[str]], command: str) -> str:
    """The whole report.md text from the Results ``res`` and its metrics document ``doc``."""
    from dlsik.report.claims import evaluate_claims, evaluate_premise

    lines = _header(res, doc, command) + _summary(doc) + _scenarios(res, doc) + _parameters(res, doc)
    judged = {"P0": evaluate_premise(doc), **{c.key: c for c in evaluate_claims(doc)}}
    for key, c in [("P0", doc["premise"]["P0"]), *doc["claims"].items()]:
        lines += _claim_section(key, c, figures, judged[key])
    lines += ["## Recommendations", ""] + recommendations(doc, res.sweeps) + [""]
    if res.sweeps:
        lines += ["## Sweeps", "", f"Grid: {res.sweeps['grid']}.", ""] + sweep_findings(res.sweeps) + [""]
        lines += [f"![sweep]({f})" for f in figures.get("sweeps", [])] + [""]
    lines += ["## Results per scenario (the paper's quantities)", ""]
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
        lines += [f"![{name} {i}]({f})" for i, f in enumerate(figures.get(name, []))] + [""]
    return "\n".join(lines) + "\n"
