"""Maps of one tip of a kinematic tree (dlsik.reach.tree): the other tips free or held at a pose.

The reference of a block is the public route: the block's targets of the mapped tip (and the
held tips' poses) solved by ``solve_ik_batch(tree, {tip: targets, ...})`` from the chain's
first starts (the held tips' own joints at hold_q); the map must hold the same answers, on
every chunk and engine.
"""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner
from tree_cases import DUAL, DUAL_TIPS

import dlsik
from dlsik.errors import InputError, UnknownNameError
from dlsik.reach import compute
from dlsik.reach.errors import MapMismatchError
from dlsik.reach.tree import tree_task

LEFT, RIGHT = DUAL_TIPS
BOUNDS = np.array([[0.25, 1.75], [0.25, 1.0], [0.5, 1.0]])  # from the left hand to beyond its reach
SMALL = {"resolution": 0.25, "bounds": BOUNDS, "task": "position", "attempts": 2, "seed": 1}


@pytest.fixture(scope="module")
def tree() -> dlsik.Robot:
    return dlsik.Robot.from_urdf(DUAL, tip=DUAL_TIPS)


def _reference(tree: dlsik.Robot, m, hold: dict | None = None) -> np.ndarray:  # type: ignore[no-untyped-def]
    """``reached`` (nx, ny, nz) of the map's targets by solve_ik_batch with the dict targets."""
    from dlsik.reach.block import start_configurations

    X, Y, Z = np.meshgrid(m.x, m.y, m.z, indexing="ij")
    P = np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)
    T = np.repeat(np.eye(4)[None], P.shape[0], axis=0)
    T[:, :3, 3] = P
    ny, nz = m.y.size, m.z.size
    I, J, K = np.meshgrid(np.arange(m.x.size), np.arange(ny), np.arange(nz), indexing="ij")
    ids = ((I.ravel() * ny + J.ravel()) * nz + K.ravel()).astype(np.uint64)
    Q0 = start_configurations(tree, ids, m.settings.seed)
    targets = {LEFT: T}
    weights = {LEFT: np.array(m.settings.weights)}
    if hold:
        right = [i for i, n in enumerate(tree.joint_names) if n.startswith("right")]
        Q0[:, right] = tree.mid_configuration()[right]
        targets[RIGHT] = np.broadcast_to(hold[RIGHT], (P.shape[0], 4, 4))
    solver = {k: v for k, v in m.settings.solver.items() if k != "weights"}
    res = dlsik.solve_ik_batch(tree, targets, Q0, weights=weights, **solver)
    return res.success.reshape(m.x.size, ny, nz), res


def test_a_free_map_holds_the_multi_target_solver_s_answers(tree: dlsik.Robot) -> None:
    m = compute(tree, **SMALL, chunk=4)
    ok, _ = _reference(tree, m)
    assert m.attrs["tree"] == {"map_tip": LEFT, "tips": list(DUAL_TIPS), "held": {}, "free": [RIGHT],
                               "hold_q": tree.mid_configuration().tolist()}
    np.testing.assert_array_equal(m.reached[..., 0], ok)
    assert 0 < ok.sum() < ok.size


def test_a_held_tip_is_a_second_target_at_its_start_pose(tree: dlsik.Robot) -> None:
    m = compute(tree, **SMALL, chunk=4, hold=RIGHT)
    H = tree.fk(tree.mid_configuration(), frame=RIGHT)
    np.testing.assert_allclose(m.attrs["tree"]["held"][RIGHT], H, atol=1e-15)
    ok, res = _reference(tree, m, {RIGHT: H})
    np.testing.assert_array_equal(m.reached[..., 0], ok)
    T = tree.fk(res.q[res.success], frame=RIGHT)  # every reached target keeps the right hand where it was
    assert np.abs(T[:, :3, 3] - H[:3, 3]).max() <= 1e-5


def test_the_same_bytes_on_every_chunk_and_engine(tree: dlsik.Robot) -> None:
    one = compute(tree, **SMALL, chunk=4, hold=RIGHT)  # one block: the parallel kernel
    many = compute(tree, **SMALL, chunk=1, hold=RIGHT)  # 64 blocks: one per thread, the serial copy
    for name in ("reached", "sigma_min", "manipulability", "margin", "sigma_min_quantiles"):
        np.testing.assert_array_equal(getattr(one, name), getattr(many, name))


def test_a_stored_map_refuses_another_held_pose(tree: dlsik.Robot, tmp_path) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "map.zarr"
    compute(tree, **SMALL, chunk=4, hold=RIGHT, out=out)
    other = tree.fk(tree.mid_configuration(), frame=RIGHT)
    other[2, 3] += 0.05
    with pytest.raises(MapMismatchError, match=r"tree\.held\.right_panda_hand_tcp"):
        compute(tree, **SMALL, chunk=4, hold={RIGHT: other}, out=out)
    again = compute(tree, **SMALL, chunk=4, hold=RIGHT, out=out)  # the same task resumes: nothing to compute
    assert again.complete and again.stats.blocks == 0 and again.stats.skipped > 0


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"map_tip": "elbow"}, UnknownNameError,
         "map_tip: 'elbow' is not a tip of dual_panda; tips: left_panda_hand_tcp, right_panda_hand_tcp"),
        ({"hold": "elbow"}, UnknownNameError, "hold: 'elbow' is not a tip of dual_panda; tips: "),
        ({"hold": LEFT}, InputError, f"hold: '{LEFT}' is the mapped tip \\(map_tip\\); hold the others: {RIGHT}"),
        ({"hold": [RIGHT, RIGHT]}, InputError, f"hold: '{RIGHT}' is given more than once"),
        ({"hold": 3}, InputError, "hold: expected a tip name, a sequence of tip names or a mapping"),
        ({"hold": {RIGHT: np.ones((4, 4))}}, InputError, r"hold\['right_panda_hand_tcp'\]"),
        ({"hold_q": np.full(16, 9.0)}, InputError, "hold_q: expected a configuration within the joint limits"),
        ({"hold_q": np.zeros(3)}, InputError, "hold_q: expected"),
    ],
)
def test_bad_tree_options_raise_naming_the_argument(tree: dlsik.Robot, kwargs: dict, error: type,
                                                   message: str) -> None:
    with pytest.raises(error, match=message):
        tree_task(tree, kwargs.get("map_tip"), kwargs.get("hold"), kwargs.get("hold_q"))


def test_a_chain_takes_no_tree_options() -> None:
    with pytest.raises(InputError, match="hold: ur5 is a chain with one tip; hold go with a tree"):
        compute(dlsik.load_robot("ur5"), resolution=0.3, hold="tip")


def test_cli_maps_one_tip_holding_the_other(tmp_path) -> None:  # type: ignore[no-untyped-def]
    import json

    from dlsik.cli import main

    base = ["reach", "--urdf", str(DUAL), "--tip", LEFT, "--tip", RIGHT, "--task", "position", "--resolution", "0.25",
            "--bounds", "0.25", "1.75", "0.25", "1.0", "0.5", "1.0", "--attempts", "2", "--no-figures", "--no-progress"]
    result = CliRunner().invoke(main, [*base, "--hold", RIGHT, "--out", str(tmp_path / "a")])
    assert result.exit_code == 0, result.output
    assert f"map of tip {LEFT}; held: {RIGHT}; free: none" in result.output
    summary = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert summary["tree"]["map_tip"] == LEFT and list(summary["tree"]["held"]) == [RIGHT]
    for extra, message in (
        (["--map-tip", "elbow"], "--map-tip: 'elbow' is not a tip of dual_panda; tips: "),
        (["--hold", LEFT], f"--hold: '{LEFT}' is the mapped tip (--map-tip {LEFT}); hold the others: {RIGHT}"),
        (["--hold", f"{RIGHT}:0.5,0.5"], "--hold: expected TIP:X,Y,Z[,W,X,Y,Z]: 3 numbers"),
        (["--hold", "nope:0.5,0.5,0.5"], "--hold: 'nope' is not a tip of dual_panda"),
    ):
        result = CliRunner().invoke(main, [*base, *extra, "--out", str(tmp_path / "b")])
        assert result.exit_code == 2, result.output
        assert message in " ".join(result.output.split())
    result = CliRunner().invoke(main, ["reach", "ur5", "--hold", "tip", "--out", str(tmp_path / "c")])
    assert result.exit_code == 2
    assert "--hold: ur5 has one tip; --map-tip, --hold and --hold-q go with several --tip" in result.output


def test_cli_hold_q_is_the_start_of_the_held_pose(tree: dlsik.Robot, tmp_path) -> None:  # type: ignore[no-untyped-def]
    import json

    from dlsik.cli import main

    q = tree.mid_configuration().copy()
    q[-7:] = tree.random_configurations(1, seed=9)[0][-7:]
    base = ["reach", "--urdf", str(DUAL), "--tip", LEFT, "--tip", RIGHT, "--task", "position", "--resolution", "0.5",
            "--bounds", "0.25", "1.25", "0.25", "0.75", "0.5", "1.0", "--attempts", "1", "--no-figures",
            "--no-progress", "--hold", RIGHT]
    result = CliRunner().invoke(main, [*base, "--hold-q", ",".join(repr(float(v)) for v in q),
                                       "--out", str(tmp_path / "a")])
    assert result.exit_code == 0, result.output
    held = json.loads((tmp_path / "a" / "summary.json").read_text())["tree"]["held"][RIGHT]
    np.testing.assert_allclose(held, tree.fk(q, frame=RIGHT), atol=1e-15)
    for extra, message in (
        (["--hold-q", "1 2"], "--hold-q: expected 16 finite joint values for dual_panda, got 2"),
        (["--hold-q", " ".join(["9"] * 16)], "--hold-q: expected a configuration within the joint limits"),
    ):
        result = CliRunner().invoke(main, [*base, *extra, "--out", str(tmp_path / "b")])
        assert result.exit_code == 2 and message in result.output, result.output
    result = CliRunner().invoke(main, [*base[:-2], "--hold-q", "0", "--out", str(tmp_path / "c")])
    assert result.exit_code == 2 and "--hold-q: the start configuration of the held tips goes with --hold TIP" in result.output
