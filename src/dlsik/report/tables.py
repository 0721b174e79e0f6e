"""The report's tables and computed sentences: the paper-style table, sweeps and recommendations."""

from __future__ import annotations

import math
from typing import Any

from dlsik.experiments.methods import BASE_NAMES, VARIANT_SUFFIXES

__all__ = ["paper_table", "sweep_findings", "recommendations", "band_width_lines"]

_DEG = 180 / math.pi
_COLS = (
    ("peak_joint_speed_ratio", "peak dq / limit", 1.0, ".2f"),
    ("peak_position_error", "peak e_p [mm]", 1e3, ".3g"),
    ("rms_position_error_outside_band", "off-band RMS e_p [mm]", 1e3, ".2e"),
    ("peak_orientation_error", "peak e_o [deg]", _DEG, ".3g"),
    ("rms_orientation_error_outside_band", "off-band RMS e_o [deg]", _DEG, ".2e"),
    ("final_position_error", "final e_p [mm]", 1e3, ".1e"),
    ("final_orientation_error", "final e_o [deg]", _DEG, ".1e"),
    ("damped_fraction", "damped [%]", 100.0, ".1f"),
    ("max_estimator_error", "max est. error", 1.0, ".1e"),
    ("position_limit_samples", "samples beyond a position limit", 1.0, ".0f"),
)


def _fmt(value: Any, scale: float, spec: str) -> str:
    return "exact SVD" if value is None else format(value * scale, spec)


def paper_table(methods: dict[str, dict[str, Any]]) -> list[str]:
    """Methods as rows (each in its four variants), the paper's quantities as columns."""
    head = "| method | loop | limits | " + " | ".join(c[1] for c in _COLS) + " |"
    lines = [head, "|" + "---|" * (len(_COLS) + 3)]
    for base in BASE_NAMES:
        for suffix in VARIANT_SUFFIXES:
            m = methods.get(base + suffix)
            if m is None:
                continue
            loop = "open" if "-open" in suffix else "closed"
            limits = "on" if "-limited" in suffix else "off"
            lines.append(
                f"| {base} | {loop} | {limits} | "
                + " | ".join(_fmt(m[k], s, f) for k, _, s, f in _COLS)
                + " |"
            )
    return lines


def band_width_lines(widths: dict[str, dict[str, Any]], eps: float) -> list[str]:
    """Where the band s_min < eps is entered and left, measured along the band runs."""
    out = []
    for name, w in widths.items():
        vals = w["values"]
        if vals:
            out.append(
                f"- {name}: the band s_min < {eps:g} is entered/left at {min(vals):.3g}..{max(vals):.3g} "
                f"{w['unit']} ({len(vals)} crossings of its edge)"
            )
        else:
            out.append(f"- {name}: the band s_min < {eps:g} is never entered")
    return out


def _values(points: list[dict[str, Any]], key: str, fmt: str, scale: float = 1.0) -> str:
    """``points[i][key] * scale`` for every point, formatted with ``fmt`` and joined by commas."""
    return ", ".join(format(scale * p[key], fmt) for p in points)


def sweep_findings(sweeps: dict[str, Any]) -> list[str]:
    """Sentences computed from the sweeps (constant damping, gain, sample time, band grid)."""
    out = []
    for name, s in sweeps.get("scenarios", {}).items():
        cs = s["constant_sweep"]
        out.append(
            f"- **{name}**, constant lam = "
            + _values(cs, "lam", ".3g")
            + ": peak speed "
            + _values(cs, "peak_joint_speed_ratio", ".2f")
            + " x limit; off-band RMS |e_p| "
            + _values(cs, "rms_position_error_outside_band", ".1e")
            + " m."
        )
        g = s["gain"]
        out.append(
            f"- **{name}**, gain K = "
            + _values(g, "gain", "g")
            + " 1/s: peak speed "
            + _values(g, "peak_joint_speed_ratio", ".2f")
            + " x limit; final |e_p| "
            + _values(g, "final_position_error", ".1e")
            + " m."
        )
        for key, label in (("dt_fixed_gain", "K fixed"), ("dt_fixed_kt", "K T fixed")):
            if key in s:
                pts = s[key]
                over = [p for p in pts if p["kt"] > 1.0]
                out.append(
                    f"- **{name}**, sample time with {label}: T = "
                    + _values(pts, "dt", "g", 1e3)
                    + " ms (K T = "
                    + _values(pts, "kt", ".2g")
                    + "): peak speed "
                    + _values(pts, "peak_joint_speed_ratio", ".2f")
                    + " x limit; off-band RMS "
                    + _values(pts, "rms_position_error_outside_band", ".1e")
                    + " m"
                    + (f" ({len(over)} points past the no-overshoot bound K T <= 1)." if over else ".")
                )
        if "band" in s:
            feasible = [p for p in s["band"] if p["peak_joint_speed_ratio"] <= 1.0]
            if feasible:
                best = min(feasible, key=lambda p: p["peak_position_error"])
                out.append(
                    f"- **{name}**, band grid: {len(feasible)} of {len(s['band'])} (eps, lam_max) "
                    f"settings stay "
                    f"within the limits; the most accurate of them (eps = {best['eps_band']:g}, lam_max = "
                    f"{best['lam_max']:g}) peaks at {1e3 * best['peak_position_error']:.3g} mm."
                )
            else:
                out.append(f"- **{name}**, band grid: no (eps, lam_max) setting stays within the limits.")
    return out


def recommendations(doc: dict[str, Any], sweeps: dict[str, Any]) -> list[str]:
    """(eps, lam_max, K) recommendations from the worst-case gain bound, beside the gain and band sweeps."""
    p = doc["parameters"]
    out = []
    for name, a in doc.get("gain_advice", {}).items():
        if doc["scenarios"][name]["kind"] != "crossing":
            continue
        eps = a["eps_needed"]
        line = (
            f"- **{name}**: the bound keeps every joint within its limit for eps = lam_max >= "
            + (f"{eps:.3g}" if eps is not None else "(none: the undamped part alone exceeds a limit)")
            + f" at K = {p['k_p']:g} 1/s (now {p['eps_band']:g}, worst-case gain {a['worst_gain']:.3g}, "
            + (f"largest gain allowed {a['max_gain']:.3g}" if a["max_gain"] else "no gain allowed")
            + "); at the current band for K <= "
            + (f"{a['k_max']:.3g} 1/s" if a["k_max"] else "(none)")
        )
        g = sweeps.get("scenarios", {}).get(name, {}).get("gain", [])
        ok = [q["gain"] for q in g if q["peak_joint_speed_ratio"] <= 1.0]
        if g:
            line += (
                "; measured, the band law stays within the limits for K in {"
                + ", ".join(format(k, "g") for k in ok)
                + "} of {"
                + ", ".join(format(q["gain"], "g") for q in g)
                + "}"
            )
        out.append(line + ".")
    out.append(
        "- The bound is sufficient, not necessary: it lets the lost direction take the worst-case gain "
        "at every "
        "sample and uses this run's errors for every K, so the measured sweeps are feasible beyond it. A "
        "recommendation: keep (eps, lam_max, K) inside both the bound and the measured feasible set."
    )
    return out
