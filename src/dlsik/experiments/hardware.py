"""Hardware effects on the band law (``dlsik reproduce --hardware``): the scenario runs again with
what a real controller adds, one effect at a time and all together.

The plant is simulated here sample by sample around :meth:`dlsik.Clik.step` (the servo-grade
step, ``limits=None``: the method under test is the plain band law):

- sample time T of 4, 8 and 16 ms, with the gain K = min(k_p, 0.25 / T) (a one-sample delay
  makes e_{k+1} = e_k - T K e_{k-1}, stable only for T K < 1; 0.25 keeps it without overshoot);
- a command delay of ``delay_samples`` samples (the command computed at k is applied at k + d);
- encoder quantisation: the controller reads q rounded to ``encoder_resolution`` [rad];
- noise: the controller reads q + N(0, ``q_noise``^2) [rad] (seeded, ``hardware_seed``);
- saturation: the applied joint speeds scaled down uniformly to the speed limits, then every
  joint's change of speed per sample clipped to ``acceleration_limit`` x its speed limit [1/s]
  x T.

Every run reports the commanded (pre-saturation) and applied peak speeds against the limits,
the applied peak acceleration, the true pose errors (position [m], rotation angle [rad]), their
RMS off the band, the final errors and the estimator's largest error against the exact s_min of
the Jacobian the controller saw. The verdicts of :func:`dlsik.report.hardware.hardware_verdicts` read those numbers.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from dlsik.experiments.methods import Parameters, get_run
from dlsik.experiments.scenarios import SCENARIOS, Scenario

__all__ = ["HardwareCase", "hardware_cases", "run_hardware", "HARDWARE_THRESHOLDS"]

HARDWARE_THRESHOLDS = {
    "final_position": 1e-4,  # [m]: a few encoder counts at the tool
    "final_orientation": 1e-3,  # [rad]
    "estimate_rel": 0.05,  # estimator error below this fraction of eps
    "accurate_outside": 1e-4,  # [m] RMS position error off the band
}
_DEFAULTS = {
    "delay_samples": 1,
    "encoder_resolution": 2 * math.pi / 2**17,
    "q_noise": 2e-5,
    "acceleration_limit": 10.0,
}


@dataclass(frozen=True)
class HardwareCase:
    """One hardware condition: a label, the sample time and the effects switched on."""

    label: str
    dt: float
    delay_samples: int = 0
    encoder_resolution: float = 0.0
    q_noise: float = 0.0
    acceleration_limit: float = 0.0  # 0: no acceleration limit (and no speed saturation)

    def effects(self) -> dict[str, float]:
        return {
            "dt": self.dt,
            "delay_samples": self.delay_samples,
            "encoder_resolution": self.encoder_resolution,
            "q_noise": self.q_noise,
            "acceleration_limit": self.acceleration_limit,
        }


def hardware_cases(p: Parameters) -> tuple[HardwareCase, ...]:
    """Ideal at 4 ms, each effect alone at 4 ms, then all of them at 4, 8 and 16 ms.

    The values are the Parameters' hardware fields where set (non-zero), else the defaults: one
    sample of delay, a 17-bit encoder (4.8e-5 rad), 2e-5 rad of noise, 10 x the speed limit
    per second of acceleration.
    """
    d = {k: (getattr(p, k) or v) for k, v in _DEFAULTS.items()}
    base = HardwareCase("ideal", 4e-3)
    out = [
        base,
        replace(base, label="delay", delay_samples=int(d["delay_samples"])),
        replace(base, label="quantisation", encoder_resolution=d["encoder_resolution"]),
        replace(base, label="noise", q_noise=d["q_noise"]),
        replace(base, label="saturation", acceleration_limit=d["acceleration_limit"]),
    ]
    for dt in (4e-3, 8e-3, 16e-3):
        out.append(
            HardwareCase(
                f"all, {dt * 1e3:g} ms",
                dt,
                int(d["delay_samples"]),
                d["encoder_resolution"],
                d["q_noise"],
                d["acceleration_limit"],
            )
        )
    return tuple(out)


def _gain(p: Parameters, dt: float) -> float:
    return min(p.k_p, 0.25 / dt)


def _simulate(sc: Scenario, p: Parameters, case: HardwareCase, seed: int) -> dict[str, Any]:
    """One run of the band law on ``sc`` under ``case``; the numbers of the module docstring."""
    from dlsik.clik import Clik
    from dlsik.spatial import _nb_rotation_angle

    robot, k = sc.robot, _gain(p, case.dt)
    q_params = replace(p, dt=case.dt, k_p=k, k_o=k)
    inverse = get_run("dls-band-online").method.build(q_params, sc)
    clik = Clik(
        robot, inverse=inverse, gain=(k, k), dt=case.dt, orientation_error=p.orientation_error, limits=None
    )
    times = sc.trajectory.times(case.dt)
    poses, twists = sc.trajectory.sample(times)
    n, N = robot.dof, len(times)
    lim = robot.velocity_limits
    rng = np.random.default_rng(seed)
    q = sc.q0.astype(np.float64).copy()
    applied = np.zeros(n)
    queue: deque[np.ndarray] = deque([np.zeros(n)] * case.delay_samples)
    Q, Qm, CMD, DQ = (np.empty((N, n)) for _ in range(4))
    est, lam2 = np.empty(N), np.empty(N)
    for i in range(N):
        qm = q + (rng.normal(0.0, case.q_noise, n) if case.q_noise > 0 else 0.0)
        if case.encoder_resolution > 0:
            qm = np.round(qm / case.encoder_resolution) * case.encoder_resolution
        qm = np.ascontiguousarray(qm, dtype=np.float64)
        step = clik.step(qm, np.ascontiguousarray(poses[i]), np.ascontiguousarray(twists[i]))
        cmd = np.array(step.dq, dtype=np.float64)
        CMD[i], Qm[i], Q[i] = cmd, qm, q
        est[i], lam2[i] = step.solve.sigma_min_est, float(step.solve.lam2)
        queue.append(cmd)
        out = queue.popleft()
        if case.acceleration_limit > 0:
            ratio = float(np.max(np.abs(out) / lim))
            if ratio > 1.0:
                out = out / ratio
            dv = case.acceleration_limit * lim * case.dt
            out = applied + np.clip(out - applied, -dv, dv)
        applied = out
        DQ[i] = out
        q = q + case.dt * out
    T = robot.fk(Q)
    ep = np.linalg.norm(poses[:, :3, 3] - T[:, :3, 3], axis=1)
    eo = np.array(
        [
            _nb_rotation_angle(np.ascontiguousarray(T[j, :3, :3]), np.ascontiguousarray(poses[j, :3, :3]))
            for j in range(N)
        ]
    )
    s_true = np.linalg.svd(robot.jacobian(Q), compute_uv=False)[:, -1]
    s_seen = np.linalg.svd(robot.jacobian(Qm), compute_uv=False)[:, -1]
    outside = s_true >= p.eps_band
    acc = np.abs(np.diff(DQ, axis=0)) / case.dt / lim[None, :]
    finite = bool(np.all(np.isfinite(Q)))
    return {
        "gain": k,
        "diverged": not finite,
        "commanded_peak_speed_ratio": float(np.max(np.abs(CMD) / lim)),
        "peak_joint_speed_ratio": float(np.max(np.abs(DQ) / lim)),
        "peak_joint_acceleration": float(acc.max()) if len(acc) else math.nan,
        "peak_position_error": float(ep.max()),
        "peak_orientation_error": float(eo.max()),
        "rms_position_error_outside_band": float(np.sqrt(np.mean(ep[outside] ** 2)))
        if outside.any()
        else math.nan,
        "final_position_error": float(ep[-1]),
        "final_orientation_error": float(eo[-1]),
        "max_estimator_error": float(np.max(np.abs(est - s_seen))),
        "damped_fraction": float(np.mean(lam2 > 0.0)),
        "samples": N,
    }


def run_hardware(scenarios: Mapping[str, Scenario], p: Parameters, *, progress: Any = None) -> dict[str, Any]:
    """{"cases": [{label, effects}], "scenarios": {NAME: {label: numbers}}} over the crossing scenarios."""
    cases = hardware_cases(p)
    out: dict[str, Any] = {"cases": [{"label": c.label, **c.effects()} for c in cases], "scenarios": {}}
    for name, sc in scenarios.items():
        if name not in SCENARIOS:
            continue
        out["scenarios"][name] = {}
        for j, case in enumerate(cases):
            try:
                out["scenarios"][name][case.label] = _simulate(sc, p, case, p.hardware_seed + j)
            except Exception as exc:  # noqa: BLE001 - a run that fails is a result of this section
                from dlsik.errors import DlsikError

                if not isinstance(exc, (DlsikError, FloatingPointError)):
                    raise
                out["scenarios"][name][case.label] = {"diverged": True, "reason": str(exc)}
            if progress is not None:
                progress(len(sc.trajectory.times(case.dt)))
    return out


def hardware_samples(scenarios: Mapping[str, Scenario], p: Parameters) -> int:
    """Samples of :func:`run_hardware` (for a progress total)."""
    return sum(
        len(sc.trajectory.times(c.dt))
        for n, sc in scenarios.items()
        if n in SCENARIOS
        for c in hardware_cases(p)
    )
