"""The README's tour runs as written and does what its comments say."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

README = Path(__file__).resolve().parents[2] / "README.md"


def test_readme_tour_runs() -> None:
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), flags=re.S)
    assert blocks, "README.md has no python block"
    scope: dict[str, object] = {}
    exec(compile(blocks[0], "README.md", "exec"), scope)  # noqa: S102
    assert scope["Ts"].shape == (1000, 4, 4)  # type: ignore[attr-defined]
    step = scope["step"]
    lam = np.sqrt(step.lam2)  # type: ignore[attr-defined]
    assert lam > 0 and np.linalg.norm(step.dq) <= 0.1 / (2 * lam) + 1e-12  # type: ignore[attr-defined]
    assert scope["res"].success and scope["batch"].success.all()  # type: ignore[attr-defined]
    assert np.abs(scope["rec"].position_error).max() < 1e-5  # type: ignore[attr-defined]
