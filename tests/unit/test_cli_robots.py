"""``dlsik robots``: radians by default, degrees only with ``--deg``."""

from __future__ import annotations

from click.testing import CliRunner

from dlsik.cli import main


def _line(output: str, start: str) -> str:
    return next(s for s in output.splitlines() if s.startswith(start))


def test_limits_and_configurations_print_in_radians() -> None:
    out = CliRunner().invoke(main, ["robots", "irb2000"]).stdout
    assert "(rad, rad/s; m, m/s; - none)" in out
    assert _line(out, "  q5 ") == "  q5                     revolute     -2.094    2.094    6.283"  # +-120 deg, 360 deg/s
    assert _line(out, "  home ").endswith("0.0000  0.0000  0.0000  0.0000  0.5000  0.0000")


def test_deg_prints_degrees() -> None:
    out = CliRunner().invoke(main, ["robots", "irb2000", "--deg"]).stdout
    assert "(deg, deg/s; m, m/s; - none)" in out and "q [deg]" in out
    assert _line(out, "  q5 ") == "  q5                     revolute     -120.0    120.0    360.0"
    assert _line(out, "  home ").endswith("0.00    0.00    0.00    0.00   28.65    0.00")
