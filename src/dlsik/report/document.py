"""metrics.json: the robot, the premise and the claims with their conditions and evidence, every
run's metrics, the constant-damping sweep and the conditions' runs per scenario, the parameters,
rates, versions and timings.

Undefined numbers (a metric over an empty set, NaN in memory; an infinite bound) are written as
``null`` (:func:`json_ready`): metrics.json stays valid JSON (``allow_nan=False``).
"""

from __future__ import annotations

import importlib
from typing import Any

import numpy as np

from dlsik.experiments.scenarios import SCENARIOS
from dlsik.report.claims import evaluate_claims, evaluate_premise

__all__ = ["robot_json", "metrics_json", "json_ready"]


def robot_json(robot: Any) -> dict[str, Any]:
    """{"name", "source", "joints": [...], "dh" or "urdf"}: enough to rebuild or identify the arm."""
    out: dict[str, Any] = {
        "name": robot.name,
        "source": robot.source,
        "dof": robot.dof,
        "joints": list(robot.joint_names),
        "lower": robot.lower.tolist(),
        "upper": robot.upper.tolist(),
        "velocity_limits": robot.velocity_limits.tolist(),
    }
    from dlsik.model.registry import list_robots

    if robot.name in list_robots() and not str(robot.source).endswith(".urdf"):
        module = importlib.import_module(f"dlsik.robots.{robot.name}")
        if hasattr(module, "DH"):
            out["dh"] = [[float(x) for x in row] for row in module.DH]
    if "dh" not in out:
        out["urdf"] = str(robot.source)
    return out


def _finite(x: Any) -> Any:
    if isinstance(x, float) and not np.isfinite(x):
        return None
    return x


def json_ready(x: Any) -> Any:
    """``x`` with every non-finite float (NaN, inf) replaced by None, recursively (dicts, lists, tuples)."""
    if isinstance(x, dict):
        return {k: json_ready(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [json_ready(v) for v in x]
    if isinstance(x, (float, np.floating)):
        return None if not np.isfinite(x) else float(x)
    return x


def metrics_json(res: Any, seconds: dict[str, float] | None = None) -> dict[str, Any]:
    """The metrics.json document of a :class:`dlsik.experiments.runner.Results`, claims judged on it."""
    params = res.parameters.to_dict()
    params["quick"] = res.quick
    params["scenarios"] = {name: dict(r.scenario.parameters) for name, r in res.scenarios.items()}
    scenarios: dict[str, Any] = {}
    sweeps = res.sweeps.get("scenarios", {}) if res.sweeps else {}
    for name, r in res.scenarios.items():
        entry: dict[str, Any] = {
            "kind": "crossing" if name in SCENARIOS else "variant",
            "deweighted": r.scenario.deweighted,
            "methods": r.metrics,
        }
        if name in sweeps:
            entry["constant_sweep"] = [
                {
                    "lam": p["lam"],
                    "peak_joint_speed_ratio": p["peak_joint_speed_ratio"],
                    "rms_position_error_outside_band": p["rms_position_error_outside_band"],
                }
                for p in sweeps[name]["constant_sweep"]
            ]
            entry["skipped_sweep_points"] = sweeps[name].get("skipped", [])
        if name in res.extra.get("conditions", {}):
            entry["conditions"] = res.extra["conditions"][name]
        scenarios[name] = entry
    gain = {k: {kk: _finite(vv) for kk, vv in v.items()} for k, v in res.extra.get("gain_advice", {}).items()}
    doc: dict[str, Any] = {
        "robot": robot_json(res.robot),
        "premise": {},
        "claims": {},
        "scenarios": json_ready(scenarios),
        "missing_scenarios": res.missing,
        "not_applicable": res.missing,
        "rates": res.extra.get("rates", {}),
        "band_width": res.extra.get("band_width", {}),
        "gain_advice": gain,
        "band_rule": json_ready(res.extra.get("band_rule", {})),
        "parameters": json_ready(params),
        "versions": res.versions,
        "seconds": {"simulation": res.seconds, **(seconds or {})},
    }
    hw = res.extra.get("hardware")
    if hw:
        from dlsik.experiments.hardware import HARDWARE_THRESHOLDS
        from dlsik.report.hardware import hardware_verdicts

        doc["hardware"] = json_ready(
            {
                **hw,
                "verdicts": hardware_verdicts(hw, res.parameters.eps_band),
                "thresholds": HARDWARE_THRESHOLDS,
            }
        )
    doc["premise"] = {"P0": evaluate_premise(doc).to_json()}
    doc["claims"] = {c.key: json_ready(c.to_json()) for c in evaluate_claims(doc)}
    doc["premise"] = json_ready(doc["premise"])
    doc["rates"] = json_ready(doc["rates"])
    return doc
