"""The settings of a reachability map, validated once (everything that decides its numbers).

Two runs with equal :class:`ReachSettings` on the same robot give bit-identical maps, whatever
the engine or the order in which the chunks run; a stored map records them and refuses to be
resumed or overwritten with different ones.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from typing import Any, Literal

from dlsik.errors import InputError
from dlsik.ik import DEFAULTS
from dlsik.validation import check_choice, check_int, check_scalar


def collision_description(collision: Any) -> str | None:
    from dlsik.reach._collide import collision_description as describe

    return describe(collision)

__all__ = ["DEFAULT_MEMORY_LIMIT", "TASKS", "TASK_ROWS", "ReachSettings", "Task", "make_settings"]

Task = Literal["pose", "position", "planar"]
TASKS: tuple[str, ...] = ("pose", "position", "planar")
# rows of the geometric Jacobian [vx vy vz wx wy wz] that a task constrains; they are also the
# non-zero IK weights and the rows whose singular values the map reports
TASK_ROWS: dict[str, tuple[int, ...]] = {"pose": (0, 1, 2, 3, 4, 5), "position": (0, 1, 2), "planar": (0, 1, 5)}
_ROT_WEIGHT = 0.1  # the IK's default weight of the rotation error (shapes the path only)
DEFAULT_MEMORY_LIMIT = 8 * 2**30  # [bytes] largest map compute() agrees to build


@dataclass(frozen=True)
class ReachSettings:
    """What a map computes (see :func:`dlsik.reach.compute` for each field).

    ``resolution`` [m]: voxel edge. ``orientations``: size of the orientation set. ``task``:
    ``"pose"`` (position and orientation, uniform set on SO(3)), ``"position"`` (position
    only, one orientation) or ``"planar"`` (x, y and the rotation about z, set of rotations
    about z). ``plane`` [m]: with a value, the grid is the single layer z = plane (planar
    arms). ``attempts``: IK starts per target (the first from a configuration hashed from the
    target's index, the others the solver's seeded restarts), ``attempt_iterations`` LM
    iterations each. ``pos_tol`` [m] / ``rot_tol`` [rad]: success bounds. ``eps``: the
    damping band, a solution is "in the band" when sigma_min < eps. ``seed``: integer keying
    every start. ``chunk``: voxels per block edge (the unit of work and of storage).
    ``collision``: None, or the canonical JSON text of the collision check a solution must pass
    (:func:`dlsik.reach._collide.collision_description`: min_distance, self_collision, scene).
    """

    resolution: float
    orientations: int
    task: Task
    plane: float | None
    attempts: int
    attempt_iterations: int
    pos_tol: float
    rot_tol: float
    eps: float
    seed: int
    chunk: int
    collision: str | None = None

    @property
    def weights(self) -> tuple[float, ...]:
        """The IK task weights (6,): 1 on constrained position rows, 0.1 on rotation rows, 0 elsewhere."""
        rows = TASK_ROWS[self.task]
        return tuple((1.0 if i < 3 else _ROT_WEIGHT) if i in rows else 0.0 for i in range(6))

    @property
    def solver(self) -> dict[str, Any]:
        """Keyword arguments of :func:`dlsik.solve_ik_batch` (iteration budgets, never a clock)."""
        return {"pos_tol": self.pos_tol, "rot_tol": self.rot_tol, "restarts": self.attempts - 1,
                "max_iterations": self.attempts * self.attempt_iterations,
                "attempt_iterations": self.attempt_iterations, "seed": self.seed, "weights": self.weights}

    def as_dict(self) -> dict[str, Any]:
        """Plain JSON-able values (stored in the map's attributes); ``collision`` only when set
        (a map without it keeps the key it had before the field existed)."""
        out = asdict(self)
        if self.collision is None:
            del out["collision"]
        else:
            out["collision"] = json.loads(self.collision)
        return out


def _positive(value: Any, name: str) -> float:
    return check_scalar(value, name, low=0.0, low_open=True)


def make_settings(
    *, resolution: Any, orientations: Any, task: Any, plane: Any, attempts: Any, attempt_iterations: Any,
    pos_tol: Any, rot_tol: Any, eps: Any, seed: Any, chunk: Any, collision: Any = None,
) -> ReachSettings:
    """Validated :class:`ReachSettings` (raises InputError naming the argument, expected, got)."""
    task = check_choice(task, "task", TASKS)
    if orientations is None:
        orientations = 1 if task == "position" else 32
    orientations = check_int(orientations, "orientations", low=1)
    if task == "position" and orientations != 1:
        raise InputError(f"orientations: expected 1 for task='position' (the orientation is free), got {orientations}")
    if plane is not None:
        plane = check_scalar(plane, "plane")
    resolution = _positive(resolution, "resolution")
    return ReachSettings(
        resolution=resolution, orientations=orientations, task=task, plane=plane,
        attempts=check_int(attempts, "attempts", low=1, high=DEFAULTS["restarts"] + 1),
        attempt_iterations=check_int(attempt_iterations, "attempt_iterations", low=1),
        pos_tol=_positive(pos_tol, "pos_tol"), rot_tol=_positive(rot_tol, "rot_tol"),
        eps=_positive(eps, "eps"), seed=check_int(seed, "seed", low=0), chunk=check_int(chunk, "chunk", low=1),
        collision=collision_description(collision),
    )
