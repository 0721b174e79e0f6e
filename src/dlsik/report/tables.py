"""The report's tables and computed sentences: the paper-style table, sweeps and recommendations."""

from __future__ import annotations

import math
from typing import Any

from dlsik.experiments.methods import BASE_NAMES, VARIANT_SUFFIXES

__all__ = [
    "paper_table",
    "sweep_findings",
    "recommendations",
    "band_width_lines",
    "conditions_table",
    "grid_table",
    "skipped_lines",
    "arm_recommendation",
]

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
    ("peak_joint_acceleration", "peak ddq / limit [1/s]", 1.0, ".3g"),
    ("peak_joint_jerk", "peak dddq / limit [1/s^2]", 1.0, ".3g"),
)


def _fmt(value: Any, scale: float, spec: str, key: str = "") -> str:
    """A table cell: "exact SVD" for an unmeasured estimator error, "not evaluable" for an undefined metric."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "exact SVD" if key == "max_estimator_error" else "not evaluable"
    return format(value * scale, spec)


def paper_table(methods: dict[str, dict[str, Any]]) -> list[str]:
    """Methods as rows, the paper's quantities as columns; a ``-limited`` row only where it differs.

    A run with the limits enforced that never reached a limit is the same run as without: its
    row is left out (the table's note says so), so every row carries information.
    """
    head = "| method | loop | limits | " + " | ".join(c[1] for c in _COLS) + " |"
    lines = [head, "|" + "---|" * (len(_COLS) + 3)]
    for base in BASE_NAMES:
        for suffix in VARIANT_SUFFIXES:
            m = methods.get(base + suffix)
            if m is None:
                continue
            cells = [_fmt(m.get(k), s, f, k) for k, _, s, f in _COLS]
            if suffix.endswith("-limited"):
                twin = methods.get(base + suffix.removesuffix("-limited"))
                if twin is not None and cells == [_fmt(twin.get(k), s, f, k) for k, _, s, f in _COLS]:
                    continue
            loop = "open" if "-open" in suffix else "closed"
            limits = "on" if "-limited" in suffix else "off"
            lines.append(f"| {base} | {loop} | {limits} | " + " | ".join(cells) + " |")
    return lines


def conditions_table(claim: dict[str, Any]) -> list[str]:
    """A claim's conditions (metrics.json ``conditions``) as a markdown table, one row per grid point."""
    rows = claim.get("conditions", [])
    if not rows:
        return []
    keys = [k for k in rows[0] if k not in ("verdict", "reason")]
    for r in rows:
        keys += [k for k in r if k not in keys and k not in ("verdict", "reason")]
    head = [k.replace("_", " ") for k in keys] + ["verdict"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [_cell(r.get(k, "")) for k in keys]
        verdict = r["verdict"] + (f" ({r['reason']})" if r.get("reason") else "")
        lines.append("| " + " | ".join(cells) + f" | {verdict} |")
    return lines


def _cell(v: Any) -> str:
    if isinstance(v, float):
        return format(v, ".3g") if abs(v) >= 1e-3 or v == 0 else format(v, ".0e")
    return str(v)


def grid_table(grid: dict[str, list[float]]) -> list[str]:
    """The sweep grid as a table: parameter, values."""
    labels = {
        "lam": "constant lam",
        "eps_band": "band eps",
        "lam_max": "band lam_max",
        "gain": "gain K [1/s]",
        "dt": "sample time T [s]",
        "qd_max": "velocity bound qd_max",
        "miss_scale": "miss / default",
        "kt": "K T (fixed)",
    }
    lines = ["| swept | values |", "|---|---|"]
    lines += [
        f"| {labels.get(k, k)} | " + ", ".join(format(x, ".3g") for x in v) + " |" for k, v in grid.items()
    ]
    return lines


def skipped_lines(sweeps: dict[str, Any]) -> list[str]:
    """The sweep points that were not simulated (unstable) or diverged, with their reasons."""
    out = []
    for name, s in sweeps.get("scenarios", {}).items():
        for p in s.get("skipped", []):
            keys = ", ".join(f"{k} = {v:g}" for k, v in p.items() if k not in ("sweep", "reason"))
            out.append(f"- {name}, {p['sweep'].replace('_', ' ')} ({keys}): skipped: {p['reason']}")
    return out


def arm_recommendation(doc: dict[str, Any]) -> str:
    """One sentence: (eps, lam_max, K) for the arm from the worst-case gain bound over the crossing scenarios."""
    p = doc["parameters"]
    adv = [
        a
        for n, a in doc.get("gain_advice", {}).items()
        if doc["scenarios"].get(n, {}).get("kind") == "crossing"
    ]
    if not adv:
        return "No recommendation: no crossing scenario ran on this arm."
    need = [a["eps_needed"] for a in adv]
    k_ok = [a["k_max"] for a in adv]
    if any(e is None for e in need):
        return (
            f"No band keeps every joint within its limit by the worst-case gain bound at K = {p['k_p']:g} 1/s on "
            "at least one scenario (the undamped directions alone exceed a limit): lower K or slow the path."
        )
    eps = max(need)
    text = (
        f"Recommended for this arm: eps = lam_max >= {eps:.3g} (the worst-case gain bound, the largest over the "
        f"crossing scenarios, at K = {p['k_p']:g} 1/s; the run used {p['eps_band']:.3g})"
    )
    if min(k_ok) > 0:
        text += f", and K <= {min(k_ok):.3g} 1/s at the band used"
    return (
        text
        + ". The bound is sufficient, not necessary (the detail below compares it with the measured sweeps)."
    )


def band_width_lines(widths: dict[str, dict[str, Any]], eps: float) -> list[str]:
    """Where the band s_min < eps is entered and left, measured along the band runs."""
    out = []
    for name, w in widths.items():
        vals = w["values"]
        if vals:
            lo, hi = format(min(vals), ".3g"), format(max(vals), ".3g")
            out.append(
                f"- {name}: the band s_min < {eps:.3g} is entered/left at {lo if lo == hi else lo + '..' + hi} "
                f"{w['unit']} ({len(vals)} crossing{'s' if len(vals) != 1 else ''} of its edge)"
            )
        else:
            out.append(f"- {name}: the band law's run never crosses the band's edge s_min = {eps:.3g}")
    return out


def _values(points: list[dict[str, Any]], key: str, fmt: str, scale: float = 1.0) -> str:
    """``points[i][key] * scale`` for every point, formatted with ``fmt`` and joined by commas."""
    return ", ".join(_fmt(p[key], scale, fmt) for p in points)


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
                    + (f" ({len(over)} point{'' if len(over) == 1 else 's'} past the no-overshoot bound K T <= 1)."
                       if over else ".")
                )
        if "band" in s:
            feasible = [p for p in s["band"] if p["peak_joint_speed_ratio"] <= 1.0]
            if feasible:
                best = min(feasible, key=lambda p: p["peak_position_error"])
                out.append(
                    f"- **{name}**, band grid: {len(feasible)} of {len(s['band'])} (eps, lam_max) "
                    f"settings stay "
                    f"within the limits; the most accurate of them (eps = {best['eps_band']:.3g}, lam_max = "
                    f"{best['lam_max']:.3g}) peaks at {1e3 * best['peak_position_error']:.3g} mm."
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
            + f" at K = {p['k_p']:g} 1/s (now {p['eps_band']:.3g}, worst-case gain {a['worst_gain']:.3g}, "
            + (f"largest gain allowed {a['max_gain']:.3g}" if a["max_gain"] else "no gain allowed")
            + "); at the current band for K <= "
            + (f"{a['k_max']:.3g} 1/s" if a["k_max"] else "(none)")
        )
        g = sweeps.get("scenarios", {}).get(name, {}).get("gain", [])
        ok = [q["gain"] for q in g if q["peak_joint_speed_ratio"] <= 1.0]
        if g:
            line += (
                "; measured, the band law stays within the limits for "
                + (f"K = {', '.join(format(k, 'g') for k in ok)}" if ok else "no K")
                + " of the swept K = "
                + ", ".join(format(q["gain"], "g") for q in g)
                + " 1/s"
            )
        out.append(line + ".")
    out.append(
        "- The bound is sufficient, not necessary: it lets the lost direction take the worst-case gain "
        "at every "
        "sample and uses this run's errors for every K, so the measured sweeps are feasible beyond it. A "
        "recommendation: keep (eps, lam_max, K) inside both the bound and the measured feasible set."
    )
    return out
