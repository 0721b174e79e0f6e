"""URDF files that are not a tree, or hold values out of range: each refused with file, element and line."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import dlsik
from dlsik.errors import UrdfError
from dlsik.model.urdf import UrdfWarning, chain_from_urdf_string

LIMIT = '<limit lower="-1" upper="1" velocity="1" effort="1"/>'


def _urdf(links: tuple[str, ...], joints: str) -> str:
    return '<robot name="t">' + "".join(f'<link name="{n}"/>' for n in links) + joints + "</robot>"


def _j(name: str, parent: str, child: str, kind: str = "revolute", extra: str = LIMIT) -> str:
    return f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>{extra}</joint>'


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "bad.urdf"
    p.write_text(text)
    return p


def test_cycle_with_two_parents_is_refused(tmp_path: Path) -> None:
    text = _urdf(("b", "l1", "l2"), _j("j1", "b", "l1") + _j("j2", "l1", "l2") + _j("j3", "l2", "l1"))
    for base in (None, "b"):
        with pytest.raises(UrdfError, match=r"link 'l1' in .*bad\.urdf has several parent joints: 'j1' .* and 'j3' "):
            dlsik.Robot.from_urdf(_write(tmp_path, text), tip="l2", base=base)


def test_pure_cycle_is_refused(tmp_path: Path) -> None:
    text = _urdf(("b", "l1", "l2"), _j("j2", "l1", "l2") + _j("j3", "l2", "l1"))
    with pytest.raises(UrdfError, match=r"the joints '.*', '.*' in .*bad\.urdf form a cycle through links"):
        dlsik.Robot.from_urdf(_write(tmp_path, text), tip="l2", base="b")


def test_self_loop_is_refused(tmp_path: Path) -> None:
    text = _urdf(("b", "l1"), _j("j1", "b", "l1") + _j("loop", "l1", "l1"))
    with pytest.raises(UrdfError, match=r"joint 'loop' \(line 1\) in .*: child link 'l1' is also its parent"):
        dlsik.Robot.from_urdf(_write(tmp_path, text), tip="l1", base="b")


def test_duplicate_joint_names_are_refused() -> None:
    fixed = _j("f", "b", "l1", "fixed", '<origin xyz="0 0 0.3"/>') + _j("f", "l1", "l2", "fixed", '<origin xyz="0.9 0 0"/>')
    with pytest.raises(UrdfError, match=r"duplicate joint name 'f' in <string> \(lines 1 and 1\)"):
        chain_from_urdf_string(_urdf(("b", "l1", "l2", "l3"), fixed + _j("j", "l2", "l3")), tip="l3")


def test_duplicate_link_names_are_refused() -> None:
    with pytest.raises(UrdfError, match=r"duplicate link name 'l1' in <string>"):
        chain_from_urdf_string(_urdf(("b", "l1", "l1"), _j("j", "b", "l1")), tip="l1")


@pytest.mark.parametrize("role", ["parent", "child"])
def test_missing_link_is_named(role: str) -> None:
    joint = _j("j", "ghost", "l1") if role == "parent" else _j("j", "b", "ghost")
    with pytest.raises(UrdfError, match=rf"joint 'j' \(line 1\) in <string>: {role} link 'ghost' is not a <link> of the file"):
        chain_from_urdf_string(_urdf(("b", "l1"), joint), tip="l1")


def test_nameless_elements_and_missing_ends() -> None:
    with pytest.raises(UrdfError, match=r"<link> at line 1 of <string> has no name attribute"):
        chain_from_urdf_string('<robot name="t"><link/></robot>', tip="a")
    with pytest.raises(UrdfError, match=r"joint 'j' \(line 1\) in <string> has no <child link"):
        chain_from_urdf_string(_urdf(("b",), '<joint name="j" type="fixed"><parent link="b"/></joint>'), tip="b")
    with pytest.raises(UrdfError, match=r"joint 'j' \(line 1\) in <string> has more than one <origin>"):
        chain_from_urdf_string(_urdf(("b", "l1"), _j("j", "b", "l1", extra=LIMIT + "<origin/><origin/>")), tip="l1")


def test_not_a_robot_root() -> None:
    with pytest.raises(UrdfError, match=r"expected a <robot> root element in <string>, got <model>"):
        chain_from_urdf_string('<model name="t"><link name="a"/></model>', tip="a")


@pytest.mark.parametrize(
    "extra, message",
    [
        ('<origin rpy="inf 0 0"/>', r"origin rpy expected finite values within \+-1e\+06, got 'inf 0 0'"),
        ('<origin xyz="1e308 0 0"/>', r"origin xyz expected finite values within \+-1e\+06, got '1e308 0 0'"),
        ('<origin xyz="0 0"/>', r"origin xyz expected 3 number\(s\), got '0 0'"),
        ('<origin xyz="a b c"/>', r"origin xyz expected 3 number\(s\), got 'a b c'"),
        ('<limit lower="1e400" upper="1e400" velocity="1"/>', r"limit lower expected finite values .* got '1e400'"),
        ('<limit lower="0" upper="1" velocity="nan"/>', r"limit velocity expected a finite number >= 0 \(0: unknown\), got 'nan'"),
        ('<limit lower="0" upper="1" velocity="-1"/>', r"limit velocity expected a finite number >= 0 .* got '-1'"),
        ('<limit lower="0" upper="1" velocity="fast"/>', r"limit velocity expected a number, got 'fast'"),
        ('<axis xyz="0 0 0"/>' + LIMIT, r"axis xyz expected a vector of length >= 1e-06, got '0 0 0'"),
    ],
)
def test_values_out_of_range_name_file_and_joint(extra: str, message: str) -> None:
    with pytest.raises(UrdfError, match=r"urdf: joint 'j' \(line 1\) in <string>: " + message):
        chain_from_urdf_string(_urdf(("b", "l1"), _j("j", "b", "l1", extra=extra)), tip="l1")


def test_nan_on_the_last_fixed_joint_names_file_and_joint(tmp_path: Path) -> None:
    text = _urdf(("b", "l1", "tool"), _j("j", "b", "l1") + _j("flange", "l1", "tool", "fixed", '<origin xyz="0 nan 0"/>'))
    with pytest.raises(UrdfError, match=r"joint 'flange' \(line 1\) in .*bad\.urdf: origin xyz expected finite"):
        dlsik.Robot.from_urdf(_write(tmp_path, text), tip="tool")


@pytest.mark.parametrize("axis", ["1e300 1e300 0", "1e-320 0 0", "1e-7 0 0"])
def test_axis_too_long_or_too_short_is_refused(axis: str) -> None:
    """Outside [1e-6, 1e6] normalising loses the direction (Pinocchio's overflows to zero there)."""
    text = _urdf(("b", "l1"), _j("j", "b", "l1", extra=f'<axis xyz="{axis}"/>' + LIMIT))
    with pytest.raises(UrdfError, match=r"joint 'j' \(line 1\) in <string>: axis xyz expected "):
        chain_from_urdf_string(text, tip="l1")


def test_a_long_axis_is_normalised() -> None:
    chain = chain_from_urdf_string(_urdf(("b", "l1"), _j("j", "b", "l1", extra='<axis xyz="3e5 4e5 0"/>' + LIMIT)), tip="l1")
    np.testing.assert_allclose(chain.joints[0].axis, [0.6, 0.8, 0.0], atol=1e-15)


def test_velocity_zero_loads_as_unknown_with_a_warning() -> None:
    text = _urdf(("b", "l1"), _j("shoulder", "b", "l1", extra='<limit lower="-1" upper="1" velocity="0" effort="0"/>'))
    with pytest.warns(UrdfWarning, match=r"joint 'shoulder' \(line 1\) in <string>: velocity limit not given .* unknown \(inf\)"):
        chain = chain_from_urdf_string(text, tip="l1")
    assert chain.joints[0].velocity_limit == math.inf


def test_revolute_without_limit_warns_and_is_unbounded() -> None:
    text = _urdf(("b", "l1"), _j("j", "b", "l1", extra=""))
    with pytest.warns(UrdfWarning, match=r"joint 'j' .*: revolute joint without position limits .* treated as continuous"):
        robot = dlsik.Robot.from_urdf_string(text, tip="l1")
    assert robot.lower[0] == -math.inf and robot.upper[0] == math.inf


def test_a_correct_file_gives_no_warning() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        chain_from_urdf_string(_urdf(("b", "l1"), _j("j", "b", "l1")), tip="l1")


def test_elements_nested_elsewhere_are_not_joints() -> None:
    """A <joint> inside <transmission> names a joint; it is not a second joint of the tree."""
    extra = '<transmission name="t"><joint name="j"/></transmission><gazebo><link name="l1"/></gazebo>'
    chain = chain_from_urdf_string(_urdf(("b", "l1"), _j("j", "b", "l1") + extra), tip="l1")
    assert [j.name for j in chain.joints] == ["j"]


def test_external_entities_are_not_read(tmp_path: Path) -> None:
    secret = tmp_path / "secret.txt"
    secret.write_text("0.5 0 0")
    xxe = (f'<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a SYSTEM "file://{secret}">]>'
           '<robot name="t"><link name="b"/><link name="l1"/>' + _j("j", "b", "l1", extra='<origin xyz="&a;"/>' + LIMIT)
           + "</robot>")
    with pytest.raises(UrdfError, match=r"malformed XML in <string>: .*external entity 'a'"):
        chain_from_urdf_string(xxe, tip="l1")


def test_entity_expansion_bomb_is_refused() -> None:
    entities = '<!ENTITY a0 "1">' + "".join(f'<!ENTITY a{i} "{f"&a{i - 1};" * 10}">' for i in range(1, 10))
    bomb = (f'<?xml version="1.0"?><!DOCTYPE r [{entities}]><robot name="&a9;"><link name="b"/><link name="l1"/>'
            + _j("j", "b", "l1") + "</robot>")
    with pytest.raises(UrdfError, match=r"malformed XML in <string>: .*amplification"):
        chain_from_urdf_string(bomb, tip="l1")


def test_a_large_file_loads_the_same_chain(tmp_path: Path) -> None:
    """20,000 links outside the chain (benchmarks/urdf_load.py times 250,000): same model as without them."""
    chain = _j("j1", "b", "l1") + _j("j2", "l1", "l2", extra='<origin xyz="0.3 0 0.1" rpy="0 0.5 0"/>' + LIMIT)
    extra = "".join(f'<link name="x{i}"/>' + _j(f"jx{i}", "b" if i % 2 else "l1", f"x{i}", "fixed") for i in range(20_000))
    big = tmp_path / "big.urdf"
    big.write_text(_urdf(("b", "l1", "l2"), chain + extra))
    robot = dlsik.Robot.from_urdf(big, tip="l2")
    small = dlsik.Robot.from_urdf_string(_urdf(("b", "l1", "l2"), chain), tip="l2")
    np.testing.assert_array_equal(robot.chain[0], small.chain[0])
    assert robot.frame_names == ("b", "l1", "l2")
    with pytest.raises(UrdfError, match=r"tip: unknown link 'nope' in .*big\.urdf; links: b, l1, l2, x0, .*\(20003 in all\)"):
        dlsik.Robot.from_urdf(big, tip="nope")


@pytest.mark.parametrize("where", ['<origin xyz="&x; 0 0"/>', '<axis xyz="0 0 &x;"/>', '<limit lower="&x;" upper="1"/>'])
def test_an_internal_entity_in_a_chain_joint_is_a_urdf_error_naming_file_and_line(where: str, tmp_path: Path) -> None:
    text = ('<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY x "0.5">]>\n<robot name="e"><link name="b"/>'
            '<link name="l1"/>\n' + _j("j", "b", "l1", extra=where + LIMIT) + "</robot>")
    path = tmp_path / "ent.urdf"
    path.write_text(text)
    message = (r"urdf: joint 'j' \(line 4\) in {}: cannot read its attributes: Entity 'x' not defined; entity "
               r"references \(&name;\) are not expanded")
    with pytest.raises(UrdfError, match=message.format(r"<string>")):
        chain_from_urdf_string(text, tip="l1")
    with pytest.raises(UrdfError, match=message.format(r".*ent\.urdf")):
        dlsik.Robot.from_urdf(path, tip="l1")
