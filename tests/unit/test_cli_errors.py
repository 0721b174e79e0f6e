"""Every CLI failure is one line on stderr with a documented exit code; no traceback, ever."""

from __future__ import annotations

import click
import pytest
from click.testing import CliRunner

from dlsik.cli import EXIT_INTERNAL, EXIT_OS, EXIT_USAGE, DlsikGroup, main
from dlsik.errors import UrdfError


def _group() -> click.Group:
    """A throw-away group with one command per kind of failure."""

    @click.group(cls=DlsikGroup)
    def g() -> None:
        pass

    @g.command("input")
    def bad_input() -> None:
        raise UrdfError("arm.urdf: joint 'j3': expected a finite origin, got rpy='inf 0 0'")

    @g.command("os")
    def os_failure() -> None:
        open("/nonexistent-folder/x.txt", "w")  # noqa: SIM115

    @g.command("bug")
    def bug() -> None:
        raise KeyError("boom\nsecond line")

    return g


def _run(group: click.Group, *args: str):
    return CliRunner().invoke(group, list(args))


def _one_error_line(result) -> str:
    assert result.stdout == ""
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr
    return lines[0]


def test_a_dlsik_error_is_one_line_with_exit_2() -> None:
    result = _run(_group(), "input")
    assert result.exit_code == EXIT_USAGE == 2
    assert _one_error_line(result) == "Error: arm.urdf: joint 'j3': expected a finite origin, got rpy='inf 0 0'"


def test_an_os_error_is_one_line_with_exit_3() -> None:
    result = _run(_group(), "os")
    assert result.exit_code == EXIT_OS == 3
    assert _one_error_line(result) == "Error: No such file or directory: '/nonexistent-folder/x.txt'"


def test_a_bug_is_one_line_asking_for_a_report_with_exit_4() -> None:
    result = _run(_group(), "bug")
    assert result.exit_code == EXIT_INTERNAL == 4
    line = _one_error_line(result)
    assert line.startswith("Error: internal error: KeyError: ") and line.endswith("; please report")
    assert "second line" in line


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--bad"], "Error: No such option '--bad'; try 'dlsik --help'"),
        (["nosuchcommand"], "Error: No such command 'nosuchcommand'; try 'dlsik --help'"),
        (["ik", "ur5"], "Error: Missing option '--xyz' (or --target TIP:X,Y,Z[,W,X,Y,Z]); try 'dlsik ik --help'"),
        (["robots", "--tip", "tool0"], "Error: --base and --tip go with --urdf PATH; try 'dlsik robots --help'"),
    ],
)
def test_usage_errors_are_one_line_with_exit_2(args: list[str], message: str) -> None:
    result = CliRunner().invoke(main, args, prog_name="dlsik")
    assert result.exit_code == 2
    assert _one_error_line(result) == message


def test_help_documents_the_exit_codes() -> None:
    result = CliRunner().invoke(main, ["--help"])
    assert result.exit_code == 0
    text = " ".join(result.output.split())
    for line in ["0 success", "1 the command ran but did not succeed", "2 bad arguments or bad input",
                 "3 the system refused to read or write a file or folder", "4 an internal error"]:
        assert line in text
