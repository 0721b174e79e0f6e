"""Fuzz the CLI's target syntax for trees: ``--target TIP:X,Y,Z[,W,X,Y,Z]`` (``dlsik ik``) and
``--hold TIP[:X,Y,Z[,W,X,Y,Z]]`` (``dlsik reach``).

The oracle: any text either parses to a tip of the tree with 3 or 7 finite numbers (and then
the pose is the one written: the position, and the quaternion normalised) or is refused with
click's usage error naming the option (exit status 2 on the command line); never another
exception. Text built from the syntax round-trips. End to end, ``dlsik ik`` on random targets
exits 0, 1 or 2 with one error line, never 4 (an internal error).

Deterministic in CI (``derandomize=True``, a fixed number of examples); ``DLSIK_FUZZ=long``
runs many more with fresh random seeds.
"""

from __future__ import annotations

import math
import os
import sys
from pathlib import Path

import click
import numpy as np
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dlsik
from dlsik.cli import main
from dlsik.cli._reach_tree import tree_map_options
from dlsik.cli._targets import goals, parse_target

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "unit"))
from tree_cases import DUAL, DUAL_TIPS  # noqa: E402

LONG = os.environ.get("DLSIK_FUZZ", "") == "long"
FUZZ = settings(max_examples=2000 if LONG else 80, derandomize=not LONG, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
FEW = settings(FUZZ, max_examples=300 if LONG else 8)
TREE = dlsik.Robot.from_urdf(DUAL, tip=DUAL_TIPS)

NAMES = st.one_of(st.sampled_from([*DUAL_TIPS, "", " ", "elbow", "left_panda_hand_tcp:", "tip"]),
                  st.text(max_size=12))
NUMBER = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.floats(-2.0, 2.0),
                   st.sampled_from(["x", "", "1e400", "-0", "nan", "inf", "1,2", " "]))


@st.composite
def target_texts(draw: st.DrawFn) -> str:
    """Mostly near the syntax (a name, a colon, a few numbers or junk), sometimes any text."""
    if draw(st.integers(0, 5)) == 0:
        return draw(st.text(max_size=40))
    name = draw(NAMES)
    count = draw(st.sampled_from([0, 1, 2, 3, 3, 4, 6, 7, 7, 8]))
    parts = [str(draw(NUMBER)) for _ in range(count)]
    sep = draw(st.sampled_from([",", ", ", " ", ";"]))
    colon = draw(st.sampled_from([":", ":", ":", "", "::"]))
    return f"{name}{colon}{sep.join(parts)}"


@FUZZ
@given(text=target_texts())
def test_a_target_parses_to_finite_numbers_or_is_refused_naming_the_option(text: str) -> None:
    try:
        name, values = parse_target(text)
    except click.BadParameter as exc:
        assert exc.param_hint == "--target"
        return
    assert name and name == name.strip() and ":" in text
    assert len(values) in (3, 7) and all(math.isfinite(v) for v in values)


@FUZZ
@given(tip=st.sampled_from(DUAL_TIPS), xyz=st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3),
       quat=st.one_of(st.none(), st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4)))
def test_written_targets_round_trip(tip: str, xyz: list[float], quat: list[float] | None) -> None:
    numbers = xyz + (quat or [])
    name, values = parse_target(f"{tip}:" + ",".join(repr(v) for v in numbers))
    assert name == tip and list(values) == numbers


@FUZZ
@given(texts=st.lists(target_texts(), max_size=4))
def test_goals_name_distinct_tips_in_tip_order_or_are_refused(texts: list[str]) -> None:
    try:
        found = goals(TREE, (), (), texts)
    except click.UsageError as exc:  # BadParameter is a UsageError
        assert getattr(exc, "param_hint", "--target") == "--target" or "Missing option" in exc.message
        return
    names = [g[0] for g in found]
    assert names == [t for t in TREE.tips if t in names] and len(set(names)) == len(names) == len(texts)


@FUZZ
@given(hold=st.lists(st.one_of(target_texts(), NAMES), max_size=3), map_tip=st.one_of(st.none(), NAMES))
def test_hold_options_name_tips_other_than_the_mapped_one_or_are_refused(hold: list[str],
                                                                        map_tip: str | None) -> None:
    try:
        options = tree_map_options(TREE, map_tip, hold)
    except click.BadParameter as exc:
        assert exc.param_hint in ("--hold", "--map-tip")
        return
    if not options:
        assert not map_tip and not hold
        return
    held = options["hold"] or {}
    assert options["map_tip"] in TREE.tips and options["map_tip"] not in held
    for pose in held.values():
        assert pose is None or (np.all(np.isfinite(pose)) and np.allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3)))


@FEW
@given(texts=st.lists(target_texts(), min_size=1, max_size=2))
def test_ik_on_random_targets_exits_0_1_or_2_never_4(texts: list[str]) -> None:
    args = ["ik", "--urdf", str(DUAL), "--tip", DUAL_TIPS[0], "--tip", DUAL_TIPS[1], "--timeout", "0.002"]
    for text in texts:
        args += ["--target", text]
    result = CliRunner().invoke(main, args, prog_name="dlsik")
    assert result.exit_code in (0, 1, 2), result.output
    if result.exit_code == 2:
        errors = [line for line in result.output.splitlines() if line.startswith("Error: ")]
        assert len(errors) == 1
