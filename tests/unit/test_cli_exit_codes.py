"""Exit codes and messages per command: 2 bad arguments or input (with the option's name),
3 the system refused a read or write, 2 a missing optional extra (with the pip command)."""

from __future__ import annotations

import importlib.util
import os
import socket
import subprocess
import sys
import tempfile
from pathlib import Path

import click
import pytest
from click.testing import CliRunner

from dlsik.cli import EXIT_OS, EXIT_USAGE, DlsikGroup, main


def run(*args: str):
    return CliRunner().invoke(main, list(args), prog_name="dlsik")


def one_line(result) -> str:
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    return lines[0]


def test_view_bad_eps_band_is_2_and_names_the_option(tmp_path: Path) -> None:
    result = run("view", "ur5", "--eps-band", "-1", "--export", str(tmp_path / "x.html"))
    assert result.exit_code == EXIT_USAGE
    assert one_line(result) == "Error: --eps-band: expected a positive finite number, got -1.0"


def test_view_export_under_a_file_is_3(tmp_path: Path) -> None:
    (tmp_path / "afile").write_text("x")
    result = run("view", "ur5", "--export", str(tmp_path / "afile" / "x.html"))
    assert result.exit_code == EXIT_OS
    assert one_line(result) == (f"Error: --export '{tmp_path / 'afile' / 'x.html'}' cannot be written: Not a "
                                "directory; give a file you can write")


def test_view_export_refused_by_the_system_is_3(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # the tests may run as root, which ignores file modes: the refusal is simulated
    def refuse(*args: object, **kwargs: object) -> None:
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    result = run("view", "ur5", "--export", str(tmp_path / "x.html"))
    assert result.exit_code == EXIT_OS
    assert "--export" in one_line(result) and "cannot be written: Permission denied" in one_line(result)
    assert not (tmp_path / "x.html").exists()


def test_view_export_to_a_folder_is_2(tmp_path: Path) -> None:
    result = run("view", "ur5", "--export", str(tmp_path))
    assert result.exit_code == EXIT_USAGE and "--export" in one_line(result)


def test_view_port_in_use_is_2_and_names_the_option() -> None:
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen(1)
        port = busy.getsockname()[1]
        result = run("view", "ur5", "--port", str(port))
    assert result.exit_code == EXIT_USAGE
    assert one_line(result).startswith(f"Error: --port: {port} on 127.0.0.1 is in use")


def test_a_missing_viewer_extra_is_2_with_the_pip_extra(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from dlsik.view._page import meshcat_bundle

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "meshcat" else real(name, *a))
    meshcat_bundle.cache_clear()  # the bundle is read once per process
    try:
        result = run("view", "ur5", "--export", str(tmp_path / "x.html"))
    finally:
        meshcat_bundle.cache_clear()
    assert result.exit_code == EXIT_USAGE
    assert "pip install 'dlsik[viewer]'" in one_line(result)


def test_a_missing_module_is_2_with_the_pip_extra_for_any_command() -> None:
    @click.group(cls=DlsikGroup)
    def g() -> None:
        pass

    @g.command("maps")
    def maps() -> None:
        raise ModuleNotFoundError("No module named 'zarr'", name="zarr")

    result = CliRunner().invoke(g, ["maps"])
    assert result.exit_code == EXIT_USAGE
    assert one_line(result) == ("Error: this needs the optional package 'zarr', which is not installed: "
                                "pip install 'dlsik[distributed]'")


def test_a_unreadable_urdf_is_3(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "arm.urdf"
    path.write_text("<robot/>")
    real_open = open

    def refuse(file, *args, **kwargs):  # type: ignore[no-untyped-def]
        if str(file) == str(path):
            raise PermissionError(13, "Permission denied", str(file))
        return real_open(file, *args, **kwargs)

    monkeypatch.setattr("builtins.open", refuse)
    result = run("robots", "--urdf", str(path), "--tip", "t")
    assert result.exit_code == EXIT_OS
    assert one_line(result) == f"Error: --urdf {str(path)!r} cannot be read: Permission denied"


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
@pytest.mark.parametrize("args", [["robots", "ur5"], ["robots", "ur5", "--json"]])
def test_output_the_system_refuses_is_3(args: list[str]) -> None:
    with open("/dev/full", "w") as full:
        done = subprocess.run([sys.executable, "-m", "dlsik.cli", *args], stdout=full, stderr=subprocess.PIPE,
                              text=True, timeout=300)
    assert done.returncode == EXIT_OS, done.stderr
    assert done.stderr.strip().splitlines() == ["Error: No space left on device"]
