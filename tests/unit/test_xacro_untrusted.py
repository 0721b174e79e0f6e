"""Untrusted xacro files (the default): no Python beyond plain expressions, no environment, no
file outside the file's folder and its packages; ``trusted=True`` gives full xacro."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import dlsik
from dlsik.errors import UnsafeXacroError, UrdfError

pytest.importorskip("xacro", reason="the xacro package is not installed")
from dlsik.model.xacro import expand_xacro

HEAD = '<?xml version="1.0"?>\n<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="{name}">\n'
ARM = """  <link name="base"/><link name="tip"/>
  <joint name="j" type="revolute"><parent link="base"/><child link="tip"/><axis xyz="0 0 1"/>
    <origin xyz="{x} 0 0"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
</robot>
"""


def write(folder: Path, body: str = "", *, probe: str = "p", x: str = "0.1", file: str = "r.urdf.xacro") -> Path:
    """A one-joint xacro with ``body``, then a link named ``probe`` (an expression to try)."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / file
    path.write_text(HEAD.format(name="r") + body + f'\n  <link name="{probe}"/>\n' + ARM.format(x=x))
    return path


def os_system_xacro(folder: Path, marker: Path) -> Path:
    """The issue's exploit: string keys through python.vars(...) reach os.system."""
    body = f"""
  <xacro:property name="wc" value="${{[c for c in python.vars(python.type)['__subclasses__'](python.type(1).mro()[-1]) if 'wrap_close' in python.repr(c)][0]}}"/>
  <xacro:property name="init" value="${{python.vars(wc)['__init__']}}"/>
  <xacro:property name="desc" value="${{python.vars(python.type(init))['__globals__']}}"/>
  <xacro:property name="osg" value="${{python.vars(python.type(desc))['__get__'](desc, init)}}"/>
  <link name="x${{osg['system']('touch {marker}')}}"/>
"""
    return write(folder, body)


def test_os_system_through_python_vars_is_refused_and_never_runs(tmp_path: Path) -> None:
    marker = tmp_path / "MARKER"
    path = os_system_xacro(tmp_path / "evil", marker)
    with pytest.raises(UnsafeXacroError, match=r"xacro: untrusted mode refuses the name 'python' .*"
                                               r"trusted=True \(CLI: --trust-xacro\).*in .*r\.urdf\.xacro"):
        dlsik.Robot.from_urdf(path, tip="tip", base="base")
    assert not marker.exists()


def test_the_cli_refuses_the_exploit_with_exit_2_and_runs_nothing(tmp_path: Path) -> None:
    marker = tmp_path / "MARKER"
    path = os_system_xacro(tmp_path / "evil", marker)
    run = subprocess.run([sys.executable, "-m", "dlsik.cli", "robots", "--urdf", str(path), "--tip", "tip"],
                         capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert run.returncode == 2, run.stderr
    assert "untrusted mode refuses the name 'python'" in run.stderr and "--trust-xacro" in run.stderr
    assert "Traceback" not in run.stderr
    assert not marker.exists()


@pytest.mark.parametrize("text, what", [
    ("$(env HOME)", r"\$\(env HOME\) \(environment variables\)"),
    ("$(optenv HOME none)", r"\$\(optenv HOME none\) \(environment variables\)"),
    ("$(cwd)", r"\$\(cwd\) \(the working directory\)"),
    ("${xacro.arg('a')}$(env HOME)", r"\$\(env HOME\)"),
    ("$(eval __import__)", r"the name '__import__'"),
    ("$(eval env)", r"the name 'env'"),
])
def test_environment_substitutions_are_refused(tmp_path: Path, text: str, what: str) -> None:
    path = write(tmp_path, '<xacro:arg name="a" default="1"/>', probe=text)
    with pytest.raises(UnsafeXacroError, match=r"xacro: untrusted mode refuses " + what):
        expand_xacro(path)


def test_an_environment_variable_hidden_in_a_property_is_refused(tmp_path: Path) -> None:
    """$( ... ) whose inside is computed: the command is checked after evaluation."""
    path = write(tmp_path, "<xacro:property name=\"cmd\" value=\"env HOME\"/>", probe="$(${cmd})")
    with pytest.raises(UnsafeXacroError, match=r"refuses \$\(env HOME\)"):
        expand_xacro(path)


def test_trusted_runs_full_xacro(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("DLSIK_XACRO_TEST", "from_env")
    path = write(tmp_path, probe="$(env DLSIK_XACRO_TEST)${python.len('abc')}")
    assert 'name="from_env3"' in expand_xacro(path, trusted=True)
    assert dlsik.Robot.from_xacro(path, tip="tip", base="base", trusted=True).dof == 1
    with pytest.raises(UnsafeXacroError):
        dlsik.Robot.from_xacro(path, tip="tip", base="base")


def test_load_yaml_outside_the_folder_is_refused_inside_allowed(tmp_path: Path) -> None:
    secret = tmp_path / "secret.yaml"
    secret.write_text("token: s3cret\n")
    (tmp_path / "arm" / "config").mkdir(parents=True)
    (tmp_path / "arm" / "config" / "arm.yaml").write_text("reach: 0.25\nname: armx\n")
    bad = write(tmp_path / "arm", probe=f"${{xacro.load_yaml('{secret}').token}}", file="bad.xacro")
    with pytest.raises(UnsafeXacroError, match=r"refuses xacro.load_yaml of '.*secret\.yaml': not in the xacro's "
                                               r"folder or its packages"):
        expand_xacro(bad)
    relative = write(tmp_path / "arm", probe="${xacro.load_yaml('../secret.yaml').token}", file="rel.xacro")
    with pytest.raises(UnsafeXacroError, match=r"refuses xacro.load_yaml of"):
        expand_xacro(relative)
    good = write(tmp_path / "arm", '<xacro:property name="cfg" value="${xacro.load_yaml(\'config/arm.yaml\')}"/>',
                 probe="${cfg.name}", x="${cfg['reach']}", file="good.xacro")
    robot = dlsik.Robot.from_xacro(good, tip="tip", base="base")
    assert 'name="armx"' in expand_xacro(good)
    np.testing.assert_allclose(robot.joints[0].origin[0, 3], 0.25)


def test_include_outside_the_folder_and_packages_is_refused(tmp_path: Path) -> None:
    (tmp_path / "outside").mkdir()
    (tmp_path / "outside" / "other.xacro").write_text(HEAD.format(name="o") + "</robot>")
    for spec in (str(tmp_path / "outside" / "other.xacro"), "../outside/other.xacro", "../outside/*.xacro"):
        path = write(tmp_path / "arm", f'<xacro:include filename="{spec}"/>')
        with pytest.raises(UnsafeXacroError, match=r"untrusted mode refuses (xacro:include of|a xacro:include glob in) "
                                                   r"'.*outside.*': not in the xacro's folder"):
            expand_xacro(path)
        assert "<robot" in expand_xacro(path, trusted=True)  # trusted reads it


def test_include_of_a_given_package_is_allowed(tmp_path: Path) -> None:
    (tmp_path / "tools").mkdir()
    (tmp_path / "tools" / "t.xacro").write_text(HEAD.format(name="t") + '<xacro:property name="L" value="0.3"/></robot>')
    path = write(tmp_path / "ws" / "deep" / "er" / "arm", '<xacro:include filename="$(find my_tools)/t.xacro"/>', x="${L}")
    with pytest.raises(UrdfError, match=r"cannot find ROS package 'my_tools'.*--package my_tools="):
        expand_xacro(path)
    robot = dlsik.Robot.from_xacro(path, tip="tip", base="base", packages={"my_tools": tmp_path / "tools"})
    np.testing.assert_allclose(robot.joints[0].origin[0, 3], 0.3)


def test_a_symbolic_link_out_of_the_folder_is_refused(tmp_path: Path) -> None:
    (tmp_path / "outside").mkdir()
    (tmp_path / "outside" / "other.xacro").write_text(HEAD.format(name="o") + "</robot>")
    (tmp_path / "arm").mkdir()
    os.symlink(tmp_path / "outside" / "other.xacro", tmp_path / "arm" / "link.xacro")
    path = write(tmp_path / "arm", '<xacro:include filename="link.xacro"/>')
    with pytest.raises(UnsafeXacroError, match=r"refuses xacro:include of '.*link\.xacro'"):
        expand_xacro(path)


def test_hidden_files_are_refused(tmp_path: Path) -> None:
    (tmp_path / "arm" / ".secret").mkdir(parents=True)
    (tmp_path / "arm" / ".secret" / "s.xacro").write_text(HEAD.format(name="o") + "</robot>")
    path = write(tmp_path / "arm", '<xacro:include filename=".secret/s.xacro"/>')
    with pytest.raises(UnsafeXacroError, match=r"or hidden \(a name starting with '\.'\)"):
        expand_xacro(path)


def test_a_package_is_not_guessed_by_its_name_far_above_the_file(tmp_path: Path) -> None:
    """A folder named like the package, with no package.xml, more than 3 levels up: untrusted
    mode does not take it (as it would not take /etc for $(find etc)), trusted does."""
    (tmp_path / "far_pkg").mkdir()
    (tmp_path / "far_pkg" / "t.xacro").write_text(HEAD.format(name="t") + "</robot>")
    path = write(tmp_path / "a" / "b" / "c" / "d", '<xacro:include filename="$(find far_pkg)/t.xacro"/>')
    with pytest.raises(UrdfError, match=r"cannot find ROS package 'far_pkg'.*the folder .*far_pkg may be it, "
                                        r"but untrusted mode does not take it by its name alone"):
        expand_xacro(path)
    assert "<robot" in expand_xacro(path, trusted=True)
    (tmp_path / "far_pkg" / "package.xml").write_text("<package><name>far_pkg</name></package>")
    assert "<robot" in expand_xacro(path)  # a real package (package.xml) is found at any height


def test_plain_xacro_expressions_still_work(tmp_path: Path) -> None:
    body = """
  <xacro:arg name="side" default="left"/>
  <xacro:property name="L" value="0.5"/>
  <xacro:property name="names" value="${['a', 'b', 'c']}"/>
  <xacro:property name="flag" value="true"/>
  <xacro:macro name="m" params="k:=2 *blk"><xacro:insert_block name="blk"/><link name="m${k}"/></xacro:macro>
  <xacro:m><link name="block"/></xacro:m>
  <xacro:if value="${flag and L > 0.1}"><link name="yes"/></xacro:if>
  <xacro:unless value="${xacro.arg('side') == 'left'}"><link name="no"/></xacro:unless>
  <link name="n${names[1]}${len(names)}${int(round(radians(180) / math.pi))}${'x' if L >= 0.5 else 'y'}$(eval 1 + 2)"/>
"""
    text = expand_xacro(write(tmp_path, body, x="${L * 2 - 0.5 + abs(-0.1) + max(0, min(1, 0.2)) ** 2 // 1 % 3}"))
    for name in ("m2", "block", "yes", "nb31x3"):
        assert f'name="{name}"' in text, name
    assert 'name="no"' not in text
    assert 'xyz="0.6 0 0"' in text


@pytest.mark.parametrize("expr, what", [
    ("().__class__", "the attribute '__class__'"),
    ("'a'.upper()", "the attribute 'upper' of a str"),
    ("[c for c in 'ab']", "Python syntax 'ListComp'"),
    ("(lambda: 1)()", "Python syntax 'Lambda'"),
    ("'%s' % L", r"'%' on anything but numbers"),
    ("'a' * 10**9", "a str of more than 100000 items"),
    ("9**9**9", "an integer power of more than 4096 bits"),
    ("open('/etc/passwd')", "the name 'open'"),
    ("xacro.abs_filename('x')", r"xacro.abs_filename \(allowed: arg, fatal, load_yaml\)"),
    ("math.factorial(10)", r"math.factorial"),
    ("str(str)", "str\\(\\) of a function"),
    ("ns.python", "name 'python' is not defined in the namespace"),
])
def test_hostile_expressions_are_refused_cleanly(tmp_path: Path, expr: str, what: str) -> None:
    (tmp_path / "inc.xacro").write_text(HEAD.format(name="i") + '<xacro:property name="q" value="1"/></robot>')
    path = write(tmp_path, '<xacro:property name="L" value="0.5"/><xacro:include filename="inc.xacro" ns="ns"/>',
                 probe=f"${{{expr}}}")
    with pytest.raises(UrdfError, match=what):
        expand_xacro(path)


def test_xacro_is_left_as_it_was_after_a_refusal(tmp_path: Path) -> None:
    import xacro
    import xacro.substitution_args as sa

    before = (xacro.safe_eval, xacro.eval_extension, xacro.get_include_files, xacro.parse, sa._eval, sa._eval_find)
    with pytest.raises(UnsafeXacroError):
        expand_xacro(write(tmp_path, probe="${python.len('a')}"))
    assert (xacro.safe_eval, xacro.eval_extension, xacro.get_include_files, xacro.parse, sa._eval,
            sa._eval_find) == before
