"""``dlsik warmup`` in worker processes: every step shared out, the option checked at the boundary."""

from __future__ import annotations

import pytest

from dlsik import warmup as W
from dlsik.errors import InputError


def test_the_parallel_tasks_cover_every_step_once_models_first() -> None:
    steps = [name for group in W._tasks() for name in group]
    assert sorted(steps) == sorted(name for name, _ in W.STEPS)
    assert W._tasks()[0] == ("models",)


@pytest.mark.parametrize("bad", [0, -1, 1.5, True])
def test_workers_must_be_a_positive_integer(bad: object) -> None:
    with pytest.raises(InputError, match=r"workers: expected an integer"):
        W.warmup(progress=False, workers=bad)  # type: ignore[arg-type]


def test_default_workers_reads_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("DLSIK_WARMUP_WORKERS", "3")
    assert W.default_workers() == 3
    monkeypatch.setenv("DLSIK_WARMUP_WORKERS", "none")
    assert 1 <= W.default_workers() <= 4


@pytest.mark.slow
def test_two_worker_processes_run_every_task() -> None:
    report = W.warmup(progress=False, workers=2)
    assert sorted(name for name, _ in report.steps) == sorted(name for name, _ in W.STEPS)
    assert report.seconds > 0 and report.compiled >= 0
