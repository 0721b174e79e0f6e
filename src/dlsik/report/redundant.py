"""metrics.json, report.md and the figure of the 7-joint (redundant) scenario.

The paper's claims are judged on the plain step (no null-space task), as in the 6R report; the
null-space tasks are beyond the paper and judged apart, as the extension E1.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from dlsik.report.departures import departures_for

__all__ = ["ACCURATE_RMS", "SMALL_FINAL", "redundant_figure", "redundant_json", "redundant_markdown"]

ACCURATE_RMS = 1e-4  # [m] off-band RMS position error below which a run counts as accurate
SMALL_FINAL = 1e-6  # [m] final position error below which the feedback counts as converged
PLAIN, LIMITED = "dls-band-online", "dls-band-online-limited"
AVOID, AVOID_LIMITED = "dls-band-online+avoid", "dls-band-online+avoid-limited"


def _verdict(checks: list[bool | None]) -> str:
    """All met: supported; none: not supported; else partly. A check that is None (an undefined
    metric, a set of no samples) makes the verdict "not evaluable"."""
    if any(c is None for c in checks):
        return "not evaluable"
    return "supported" if all(checks) else ("partly" if any(checks) else "not supported")


def _below(x: Any, bound: float) -> bool | None:
    return None if x is None or (isinstance(x, float) and math.isnan(x)) else bool(x < bound)


def _mm(x: Any, spec: str) -> str:
    return "not evaluable" if x is None or (isinstance(x, float) and math.isnan(x)) else format(1e3 * x, spec)


def _claims(m: dict[str, dict[str, Any]], eps: float) -> dict[str, dict[str, Any]]:
    band, pinv, open_ = m[PLAIN], m["pinv"], m["dls-band-online-open"]
    c1 = {
        "band_peak_joint_speed_ratio": band["peak_joint_speed_ratio"],
        "band_rms_position_error_outside_band": band["rms_position_error_outside_band"],
        "pinv_peak_joint_speed_ratio": pinv["peak_joint_speed_ratio"],
        "band_min_sigma": band["min_sigma"],
        "constant_damping": "not run on the redundant arm: only the band law against the pseudoinverse",
    }
    c2 = {"max_estimator_error": band["max_estimator_error"], "eps_band": eps}
    c4 = {
        "closed_loop_final_position_error": band["final_position_error"],
        "open_loop_final_position_error": open_["final_position_error"],
    }
    return {
        # supported only if the damping bought something: the pseudoinverse is infeasible on the same path
        "C1": {
            "verdict": _verdict(
                [
                    band["peak_joint_speed_ratio"] <= 1.0,
                    _below(band["rms_position_error_outside_band"], ACCURATE_RMS),
                    pinv["peak_joint_speed_ratio"] > 1.0,
                ]
            ),
            "evidence": c1,
        },
        "C2": {"verdict": _verdict([band["max_estimator_error"] < 0.1 * eps]), "evidence": c2},
        "C3": {
            "verdict": "not evaluated",
            "evidence": {
                "why": "the weighted method is not run on the redundant arm (its band scaling is tuned on 6R arms)"
            },
        },
        "C4": {
            "verdict": _verdict(
                [
                    band["final_position_error"] < SMALL_FINAL,
                    open_["final_position_error"] > 10 * band["final_position_error"],
                ]
            ),
            "evidence": c4,
        },
    }


def _extension(m: dict[str, dict[str, Any]], eps: float) -> dict[str, Any]:
    a, plain = m[AVOID_LIMITED], m[LIMITED]
    checks = [
        a["min_sigma"] > max(eps, plain["min_sigma"]),
        a["peak_position_error"] < ACCURATE_RMS,
        a["peak_joint_speed_ratio"] <= 1.0 + 1e-9,
    ]
    return {
        "E1": {
            "claim": "beyond the paper: the SingularityAvoidance task in the null space keeps s_min above the band "
            "on the same tip path, so no damping and no accuracy loss, within the joint limits",
            "verdict": _verdict(checks),
            "evidence": {
                k: {
                    "min_sigma": m[k]["min_sigma"],
                    "peak_position_error": m[k]["peak_position_error"],
                    "peak_joint_speed_ratio": m[k]["peak_joint_speed_ratio"],
                    "damped_fraction": m[k]["damped_fraction"],
                    "within_position_limits": m[k]["within_position_limits"],
                }
                for k in (PLAIN, LIMITED, AVOID, AVOID_LIMITED)
            },
        }
    }


def redundant_json(
    res: Any,
    params: Any,
    robot_doc: dict[str, Any],
    versions: dict[str, str],
    missing: dict[str, str],
    seconds: dict[str, float],
) -> dict[str, Any]:
    """The metrics.json document of a 7-joint run (:class:`dlsik.experiments.redundant.RedundantResult`)."""
    from dlsik.report.document import json_ready

    m, eps = res.metrics, params.eps_band
    pinv = m["pinv"]["peak_joint_speed_ratio"]
    return json_ready(
        {
            "robot": robot_doc,
            "premise": {
                "P0": {
                    "verdict": "supported" if pinv > 1.0 else "not supported",
                    "evidence": {
                        "pinv_peak_joint_speed_ratio": pinv,
                        "pinv_min_sigma": m["pinv"]["min_sigma"],
                    },
                }
            },
            "claims": _claims(m, eps),
            "extension": _extension(m, eps),
            "scenarios": {
                res.scenario.name: {
                    "kind": "redundant",
                    "description": res.scenario.description,
                    "singularity": res.singularity,
                    "methods": m,
                    "path": dict(res.scenario.parameters),
                }
            },
            "missing_scenarios": missing,
            "parameters": params.to_dict(),
            "versions": versions,
            "seconds": {"simulation": float(sum(res.seconds.values())), **seconds},
        }
    )


def _row(name: str, x: dict[str, Any]) -> str:
    return (
        f"| {name} | {x['min_sigma']:.4f} | {x['damped_fraction']:.3f} | {x['peak_joint_speed_ratio']:.2f} | "
        f"{1e3 * x['peak_position_error']:.4f} | {math.degrees(x['peak_orientation_error']):.4f} | "
        f"{_mm(x['rms_position_error_outside_band'], '.2e')} | {x['final_position_error']:.1e} | "
        f"{'yes' if x['within_position_limits'] else 'no'} |"
    )


def _posture_text(m: dict[str, dict[str, Any]]) -> str:
    """What the Posture task changed, measured: below the avoidance, and alone."""
    a, ap, post = (
        m[AVOID_LIMITED],
        m["dls-band-online+avoid+posture-limited"],
        m["dls-band-online+posture-limited"],
    )
    diff = abs(ap["min_sigma"] - a["min_sigma"]) + abs(ap["peak_position_error"] - a["peak_position_error"])
    below = (
        "Posture below the avoidance changes min s_min and peak error by "
        f"{diff:.1e} in sum (one "
        "null-space dimension, taken by the avoidance)"
    )
    return (
        below + f"; Posture alone (hold the start posture) gives min s_min {post['min_sigma']:.4f}, damped "
        f"fraction {post['damped_fraction']:.3f} against {m[LIMITED]['damped_fraction']:.3f} for the plain step."
    )


def _band_text(par: dict[str, Any]) -> str:
    """The band used and its rule (scaled to the arm's size as on the 6-joint arms)."""
    from dlsik.experiments.methods import Parameters

    k = par["eps_band"] / Parameters().eps_band
    return (
        f"Band: eps = {par['eps_band']:.3g}, lam_max = {par['lam_max']:.3g}, the IRb2000's 0.04 x {k:.3g} "
        "(the ratio of the largest singular values of J at the two arms' mid configurations, as on the "
        "6-joint arms)."
    )


def _evidence(key: str, value: Any) -> str:
    """One piece of a claim's evidence as words: a number, yes/no, or 'not evaluable'."""
    if isinstance(value, bool):
        return f"{key}: {'yes' if value else 'no'}"
    if isinstance(value, float):
        return f"{key} = {value:.3g}"
    return f"{key}: {'not evaluable' if value is None else value}"


def redundant_markdown(doc: dict[str, Any], figure: str | None, command: str) -> str:
    """The report.md section of the 7-joint scenario, every number from ``doc`` (metrics.json)."""
    ((_, sc),) = doc["scenarios"].items()
    s, m = sc["singularity"], sc["methods"]
    lines = [
        f"# Reconstruction on a redundant arm: {doc['robot']['name']} ({doc['robot']['dof']} joints)",
        "",
        f"Command: `{command}`",
        "",
        "## The 7-joint scenario",
        "",
        "A reconstruction beyond the paper's experiments (which used a 6-joint arm): the path, the "
        "search for the singular configuration and every parameter are the project's own.",
        "",
        *[f"- {d}" for d in departures_for("redundant", doc)],
        "",
        f"Path: {sc['description']}.",
        "",
        (
            f"Singular configuration found by descent on s_min: rank {s['rank']}, s_min = "
            f"{s['singular_values'][-1]:.2e}, angle between axes 1 and 3 = "
            f"{math.degrees(s['axes_1_3_angle']):.2e} deg, q2 = {s['q_c'][1]:.1e} rad"
            + (
                " (axes 1 and 3 in line: their columns coincide, and the other six lose one more rank)."
                if s["axes_1_3_angle"] < 1e-6
                else "."
            )
        ),
        "",
        _band_text(doc["parameters"]),
        "",
        (
            f"The plain step starts at s_min = {m[PLAIN]['start_sigma']:.4f} and reaches "
            f"{m[PLAIN]['min_sigma']:.4f} (eps = {doc['parameters']['eps_band']:.3g})."
        ),
        "",
        (
            "| run | min s_min | damped fraction | peak speed / limit | peak e_p [mm] | peak e_o [deg] | "
            "off-band RMS e_p [mm] | final e_p [m] | within position limits |"
        ),
        "|---|---|---|---|---|---|---|---|---|",
    ]
    lines += [_row(k, v) for k, v in m.items()]
    lines += ["", "## The paper's claims on the redundant arm (plain step, no null-space task)", ""]
    p0 = doc["premise"]["P0"]
    lines.append(
        f"- P0 (premise, the pseudoinverse exceeds the speed limits near the singularity): "
        f"**{p0['verdict']}**, peak {p0['evidence']['pinv_peak_joint_speed_ratio']:.2f}x the limit."
    )
    for key, c in doc["claims"].items():
        ev = ", ".join(_evidence(k, v) for k, v in c["evidence"].items())
        lines.append(f"- {key}: **{c['verdict']}** ({ev}).")
    e1 = doc["extension"]["E1"]
    ev = e1["evidence"]
    lines += [
        "",
        "## Extension E1 (beyond the paper): null-space tasks",
        "",
        f"{e1['claim']}: **{e1['verdict']}**. With the robot limits, min s_min "
        f"{ev[AVOID_LIMITED]['min_sigma']:.4f} against {ev[LIMITED]['min_sigma']:.4f} for the plain step, "
        f"peak position error {1e3 * ev[AVOID_LIMITED]['peak_position_error']:.4f} mm against "
        f"{1e3 * ev[LIMITED]['peak_position_error']:.4f} mm. Without limits the same task reaches "
        f"{ev[AVOID]['peak_joint_speed_ratio']:.2f}x the speed limits and "
        f"{'stays within' if ev[AVOID]['within_position_limits'] else 'leaves'} the position range. "
        + _posture_text(m),
        "",
    ]
    if figure:
        lines += [f"![the redundant scenario]({figure})", ""]
    missing = doc.get("missing_scenarios") or {}
    for why in dict.fromkeys(missing.values()):  # one line per reason, not one per scenario
        names = ", ".join(k for k, v in missing.items() if v == why)
        lines += [f"Not run on this arm: {names}: {why}.", ""]
    secs = doc["seconds"]
    lines += ["Timings [s]: " + ", ".join(f"{k} {v:.1f}" for k, v in secs.items()), ""]
    return "\n".join(lines)


def redundant_figure(res: Any, eps: float, path: Path, *, dpi: int = 110) -> Path:
    """s_min, |e_p| [mm] and the peak joint speed / limit against time for the band runs."""
    from dlsik.report.figures import _plt, _save

    plt = _plt()
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    for name in (PLAIN, LIMITED, AVOID, AVOID_LIMITED, "dls-band-online+posture-limited"):
        rec = res.recordings[name]
        axes[0].semilogy(rec.t, np.maximum(rec.sigma_min, 1e-6), lw=1.2, label=name)
        axes[1].semilogy(rec.t, np.maximum(1e3 * rec.position_error_norm, 1e-9), lw=1.2)
        axes[2].semilogy(rec.t, np.maximum(rec.joint_speed_ratio.max(axis=1), 1e-6), lw=1.2)
    axes[0].axhline(eps, color="k", ls="--", lw=0.8)
    axes[2].axhline(1.0, color="r", ls="--", lw=0.8)
    for ax, label in zip(axes, ("s_min of J", "|e_p| [mm]", "max |dq_i| / limit"), strict=True):
        ax.set_ylabel(label)
    axes[2].set_xlabel("t [s]")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    return _save(fig, path, dpi)
