"""Frame tasks of the servo step on a kinematic tree: which tips form which level, and the frame
slots the compiled step reads its targets from (docs/trees.md, "In the servo step").

By default every tip of the tree is in the main task (their stacked Jacobian, 6 rows per tip);
``priority=[[tip_a, tip_b], [tip_c]]`` makes the first group the main task and each further
group a lower level of frame tasks, above the user's ``tasks``. A tip named in no group is free.
A :class:`dlsik.tasks.Frame` (any link) is a lower level too, on a tree or a chain (a chain with
a Frame task runs the tree step on the chain seen as a one-tip tree).

The K slots are the main tips, then the lower groups' tips, then the Frame tasks' links; slot s
has a desired pose (4, 4) and twist (6,) in the buffers the step passes to the kernel.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.damping import Constant, SigmaBand, VelocityBound
from dlsik.errors import InputError, UnknownNameError

__all__ = ["FramePlan", "TipLevel", "plan_frames", "as_tree", "check_priority", "frame_targets"]


@dataclass(frozen=True)
class TipLevel:
    """A lower priority level of tips (internal): their stacked frame tasks, with the main task's
    gain and damping schedule."""

    links: tuple[str, ...]
    gain: tuple[float, float]
    damping: Any

    def _encode(self, robot: Any, limits: Any = None) -> tuple[int, int, FloatArray, int]:
        from dlsik.clik._levels import FRAME
        from dlsik.tasks import _frame_data

        return FRAME, 6 * len(self.links), _frame_data(self.gain[0], self.gain[1], 6, len(self.links)), 0


@dataclass(frozen=True)
class FramePlan:
    """The tree step's frame slots: ``robot`` (the tree the kernel sees), ``main`` (the main
    task's tips), ``lower`` (the lower tip levels), ``slots`` (the K slot names, in order) and
    ``tipped`` (the names a step's targets must name: the tips of all levels)."""

    robot: Any
    main: tuple[str, ...]
    lower: tuple[TipLevel, ...]
    slots: tuple[str, ...]
    tipped: tuple[str, ...]

    def bodies(self) -> FloatArray:
        """The slots' body indices (K,) in the packed tree, as floats (the kernel's ``ws``)."""
        return np.array([self.robot.body_index(s) for s in self.slots], dtype=np.float64)


def as_tree(robot: Any) -> Any:
    """A chain as a one-tip :class:`dlsik.model.tree.TreeRobot` (same joints, frames, limits; the
    tree kernels give the chain's FK and Jacobian to the bit), with the chain's collision
    description (its fitted shapes when its model is built: no mesh is read twice)."""
    from dlsik.model.collision import fitted_spec
    from dlsik.model.tree import TreeRobot

    if isinstance(robot, TreeRobot):
        return robot
    frames = dict(robot._frames)
    tip = robot.tips[0]
    if tip not in frames:
        frames[tip] = (robot.dof, robot._tool)
    return TreeRobot(robot.joints, parents=tuple(range(-1, robot.dof - 1)), frames=frames, tips=(tip,),
                     base=robot._base, name=robot.name, source=robot._source, collision=fitted_spec(robot))


def _level_schedule(inverse: Any) -> Any:
    """The main inverse's schedule when a lower level can use it, else the lower levels' default."""
    sch = getattr(inverse, "schedule", None)
    return sch if isinstance(sch, (Constant, SigmaBand, VelocityBound)) else SigmaBand(eps=0.04, lam_max=0.04)


def check_priority(priority: Any, tips: tuple[str, ...]) -> tuple[tuple[str, ...], ...]:
    """``priority`` as groups of tip names: non-empty, each tip of ``tips`` at most once."""
    if priority is None:
        return (tips,)
    if isinstance(priority, (str, bytes)) or not isinstance(priority, (list, tuple)) or not priority:
        raise InputError(f"priority: expected a non-empty list of lists of tip names, e.g. [[{tips[0]!r}]], "
                         f"got {priority!r}; tips: {', '.join(tips)}")
    groups: list[tuple[str, ...]] = []
    seen: set[str] = set()
    for i, g in enumerate(priority):
        if isinstance(g, str) or not isinstance(g, (list, tuple)) or not g:
            raise InputError(f"priority[{i}]: expected a non-empty list of tip names, got {g!r}; "
                             f"tips: {', '.join(tips)}")
        for name in g:
            if not isinstance(name, str) or name not in tips:
                raise UnknownNameError(f"priority[{i}]: {name!r} is not a tip of the robot; tips: {', '.join(tips)}")
            if name in seen:
                raise InputError(f"priority[{i}]: tip {name!r} is named twice; each tip may be in one level "
                                 f"only; tips: {', '.join(tips)}")
            seen.add(name)
        groups.append(tuple(g))
    return tuple(groups)


def plan_frames(robot: Any, priority: Any, tasks: tuple[Any, ...], gain: tuple[float, float],
                inverse: Any) -> FramePlan:
    """The frame slots of a tree step (or of a chain with Frame tasks)."""
    tree = as_tree(robot)
    groups = check_priority(priority, tree.tips)
    sch = _level_schedule(inverse)
    lower = tuple(TipLevel(g, gain, sch) for g in groups[1:])
    frames = tuple(link for t in tasks for link in getattr(t, "links", ()))
    tipped = tuple(name for g in groups for name in g)
    return FramePlan(tree, groups[0], lower, tipped + frames, tipped)


def frame_targets(value: Any, what: str, plan: FramePlan, shape: tuple[int, ...]) -> Mapping[str, Any]:
    """A step's ``{tip: array}`` checked against the tips of the plan (names only; the arrays are
    checked by the caller)."""
    if not isinstance(value, Mapping):
        raise InputError(f"{what}: expected a dict {{tip: array of shape {shape}}} for the tips "
                         f"{', '.join(plan.tipped)}, got {type(value).__name__}")
    unknown = [k for k in value if k not in plan.tipped]
    if unknown:
        tips = plan.robot.tips
        extra = (f" (tips of the robot not in priority=: {', '.join(t for t in tips if t not in plan.tipped)})"
                 if set(tips) - set(plan.tipped) else "")
        raise UnknownNameError(f"{what}: {unknown[0]!r} is not a tasked tip; expected the tips "
                               f"{', '.join(plan.tipped)}{extra}")
    missing = [t for t in plan.tipped if t not in value]
    if missing:
        raise InputError(f"{what}: expected targets for every tasked tip ({', '.join(plan.tipped)}), "
                         f"missing {', '.join(missing)}")
    return value
