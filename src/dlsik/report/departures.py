"""Where the reconstruction departs from the paper, flagged in place.

Page one lists every departure (:func:`page_one_departures`); each part of the report that a
departure concerns repeats it where the reader meets it (:func:`departures_for`): a claim's
section, the C1 conditions table (its orientation error column), the convergence rates, the
hardware section and the 7-joint report. Each flag is one sentence that starts with
``DEPARTURE`` ("Departure from the paper: ..."), so that a reader, and a test, finds them.

The orientation error form is read from the run's parameters: the project's default
(``quaternion``) is a departure from the angle-axis error that CLIK fed back at the paper's
time; a run given ``orientation_error="angle-axis"`` uses the paper's form, and its flag says so.
"""

from __future__ import annotations

from typing import Any

__all__ = ["DEPARTURE", "departures_for", "orientation_departure", "page_one_departures"]

DEPARTURE = "Departure from the paper:"

_CLAIMS_WORDING = (
    "the paper's full text was not available to the project; its premise and claims are worded as its "
    "abstract and later work attribute them to it, and judged by the project's own tests and thresholds"
)
_PATHS = (
    "the scenarios are the project's own straight-line paths, built on the arm's geometry to pass each "
    "singularity at a small miss; the paper's trajectories are not reproduced"
)
_ESTIMATOR = (
    "the on-line estimate of the two smallest singular values is the project's inverse iteration on the "
    "factored matrix of the damped solve (a reconstruction of the paper's estimator, whose details are not "
    "available), with a self-check that re-seeds it from a full SVD; the incremental SVD and the exact SVD "
    "are the project's comparisons"
)
_PARAMETERS = (
    "band width, damping, gains, sample time and the thresholds of the verdicts are the project's choices "
    "(each swept or judged over a grid); the robot is simulated with exact kinematics and the `-limited` "
    "runs use the project's saturation model"
)
_WEIGHTED = (
    "the weights (de-weighted coordinates x weight_low), which coordinates each scenario de-weights and the "
    "weighted method's band scale rule are the project's choices; C3 is judged over three band scales"
)
_THRESHOLDS_C1 = (
    "the accuracy thresholds (1e-6 to 1e-4 m), the constant-damping sweep and the open-loop comparison are "
    "the project's; the paper's band width, damping and gains are unknown"
)
_HARDWARE = (
    "the sample times, the command delay, the encoder quantum, the noise and the acceleration limit are the "
    "project's models of a controller, not the paper's hardware; nothing here is measured on a robot"
)


def orientation_departure(p: dict[str, Any]) -> str:
    """The orientation error form of the run against the paper's (a sentence, no flag)."""
    if p.get("orientation_error", "quaternion") == "angle-axis":
        return (
            "this run feeds back the angle-axis error, the form CLIK used at the paper's time (the project's "
            "default, the quaternion error, is a departure from it)"
        )
    return (
        "the orientation error fed back is the quaternion error (vector part of Q_d Q^-1), the project's "
        "default; CLIK at the paper's time fed back the angle-axis error"
    )


def page_one_departures(doc: dict[str, Any]) -> list[str]:
    """Every departure, one sentence each (page one's list)."""
    p = doc.get("parameters", {})
    return [
        "Claims: " + _CLAIMS_WORDING + ".",
        "Orientation error: " + orientation_departure(p) + "; C1 is judged under both"
        + (" in the full run (the quick run judges the run's own form only)" if p.get("quick") else "")
        + "; C4's predicted rate carries the form's factor.",
        "Estimator: " + _ESTIMATOR + ".",
        "Paths: " + _PATHS + ".",
        "Parameters: " + _PARAMETERS + ".",
    ]


def departures_for(key: str, doc: dict[str, Any]) -> list[str]:
    """The departures that concern part ``key`` of the report, each a flagged sentence.

    ``key``: "P0", "C1" ... "C4", "C1-conditions" (the C1 table's orientation error column),
    "rates" (the convergence-rate hold), "hardware" or "redundant" (the 7-joint report).
    """
    p = doc.get("parameters", {})
    quick = bool(p.get("quick"))
    oe = orientation_departure(p)
    other = "quaternion" if p.get("orientation_error", "quaternion") == "angle-axis" else "angle-axis"
    texts: dict[str, list[str]] = {
        "P0": [
            _PATHS,
            (
                "the 'far above' factor is the project's (thresholds table); the speed limits are the arm's own "
                "(its model or --qd-max), not the paper's"
            ),
        ],
        "C1": [
            oe
            + (
                f"; the conditions table's {other} rows are not judged in the quick run (the full run judges them)"
                if quick
                else f"; the conditions table judges the {other} rows as well"
            ),
            _THRESHOLDS_C1,
            _PATHS,
        ],
        "C1-conditions": [
            "in the orientation error column, quaternion is the project's default and angle-axis the form "
            "CLIK fed back at the paper's time; the reference row is the run's own form, "
            + p.get("orientation_error", "quaternion")
            + ("; the quick run judges no other" if quick else "")
        ],
        "C2": [_ESTIMATOR],
        "C3": [_WEIGHTED, _PATHS],
        "C4": [
            oe + ": the quaternion error converges at about k_o / 2, the angle-axis error at k_o, and the "
            "predicted orientation rate carries that factor",
            "the rate tolerance (5 to 20 %) is the project's",
        ],
        "rates": [oe],
        "hardware": [_HARDWARE],
        "redundant": [oe, _ESTIMATOR, "the path and the search for the singular configuration are the project's"],
    }
    return [f"{DEPARTURE} {t}." for t in texts.get(key, [])]
