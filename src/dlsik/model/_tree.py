"""A kinematic tree from the chains to its tips, and its kernels' normalised form.

A loader reads one chain per tip (base to tip, :mod:`dlsik.model.urdf`, ``mjcf``); the
chains share the joints of their common part. :func:`merge_chains` joins them into one tree:
the union of their joints, in one order, depth-first from the base, a branch's children
visited in the order of the first tip (as given) below them; so a joint's parent always
comes before it, each subtree's joints are contiguous, and ``tip=("left", "right")`` lists
the shared joints, then the left branch, then the right one. Its frames are those of every
chain (links of the paths); a frame ``(k, T)`` hangs from joint k - 1 (the base for k = 0)
at the fixed transform T from that joint's child frame, as for a chain.

:func:`normalise_tree` turns every joint axis onto z as :func:`dlsik.model._chain.normalise`
does, with each joint's fixed part taken from its parent's frame instead of the previous
joint's.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.errors import InputError, ModelInputError
from dlsik.model._chain import _motion, _z_to_axis
from dlsik.model._tree_kernels import pack_tree
from dlsik.model.joint import Joint

__all__ = ["ChainPart", "check_tip_names", "merge_chains", "normalise_tree", "check_parents"]

Frame = tuple[int, FloatArray]
# one tip's chain: (tip name, joints base to tip, frames name -> (k, T) including the tip)
ChainPart = tuple[str, Sequence[Joint], Mapping[str, Frame]]


def check_tip_names(tip: Any) -> tuple[str, ...]:
    """``tip`` as a tuple of distinct names (a str is one tip)."""
    tips = (tip,) if isinstance(tip, str) else tip
    if not isinstance(tips, (tuple, list)) or not tips or not all(isinstance(t, str) for t in tips):
        raise InputError(f"tip: expected a link name or a non-empty tuple of link names, got {tip!r}")
    tips = tuple(tips)
    twice = sorted({t for t in tips if tips.count(t) > 1})
    if twice:
        raise InputError(f"tip: each tip must be given once, got {', '.join(map(repr, twice))} more than once "
                         f"in {list(tips)}")
    return tips


def merge_chains(parts: Sequence[ChainPart]) -> tuple[tuple[Joint, ...], tuple[int, ...], dict[str, Frame]]:
    """``(joints, parents, frames)`` of the tree of the chains ``parts`` (see the module docstring).

    Raises ModelInputError for a tip that lies on the path to another tip (it is then a frame,
    not a tip).
    """
    tips = [name for name, _, _ in parts]
    for name, _, frames in parts:
        above = [t for t in tips if t != name and t in frames]
        if above:
            raise ModelInputError(
                f"tip: {above[0]!r} lies on the path from the base to {name!r} (an ancestor of another tip); "
                f"a tip must end a branch: keep {name!r} as a tip and reach {above[0]!r} with "
                f"robot.fk(q, frame={above[0]!r}); tips: {', '.join(tips)}")
    by_name: dict[str, Joint] = {}
    parent_of: dict[str, str | None] = {}
    children: dict[str | None, list[str]] = {None: []}
    for _, joints, _ in parts:
        above_name: str | None = None
        for j in joints:
            if j.name not in by_name:
                by_name[j.name] = j
                parent_of[j.name] = above_name
                children.setdefault(above_name, []).append(j.name)
                children[j.name] = []
            elif parent_of[j.name] != above_name:
                raise ModelInputError(f"tip: joint {j.name!r} has two different parents on the paths to the tips "
                                      f"{', '.join(tips)} (not a tree)")
            above_name = j.name
    order: list[str] = []
    stack = list(reversed(children[None]))
    while stack:  # depth-first, children in the order of their first tip
        name = stack.pop()
        order.append(name)
        stack.extend(reversed(children[name]))
    index = {name: i for i, name in enumerate(order)}
    parents = tuple(-1 if parent_of[name] is None else index[parent_of[name]] for name in order)  # type: ignore[index]
    frames: dict[str, Frame] = {}
    for _, joints, chain_frames in parts:
        for fname, (k, T) in chain_frames.items():
            if fname not in frames:
                frames[fname] = (0 if k == 0 else index[joints[k - 1].name] + 1, T)
    return tuple(by_name[name] for name in order), parents, frames


def check_parents(parents: Any, n: int) -> tuple[int, ...]:
    """``parents`` as n ints with -1 <= parents[i] < i (each parent listed before its child)."""
    try:
        out = tuple(int(p) for p in parents)
    except (TypeError, ValueError):
        raise InputError(f"parents: expected {n} integers, got {parents!r}") from None
    if len(out) != n:
        raise InputError(f"parents: expected one parent per joint ({n}), got {len(out)}")
    for i, p in enumerate(out):
        if not -1 <= p < i:
            raise InputError(f"parents: expected -1 (the base) or an earlier joint's index for joint {i}, got {p}")
    return out


def normalise_tree(joints: Sequence[Joint], parents: Sequence[int], base: FloatArray,
                   frames: Mapping[str, Frame], tips: Sequence[str]) -> tuple[FloatArray, IntArray, IntArray, FloatArray]:
    """``(P, tip_bodies, jtype, fix)``: the packed tree P (n + m, 4, 4) of
    :func:`dlsik.model._tree_kernels.pack_tree` (bodies in the order of ``frames``), the tips'
    body indices (k,), jtype (n,), and ``fix`` (n, 4, 4): ``fix[i]`` turns joint i's
    normalised frame back into its child frame (read-only arrays)."""
    n, names = len(joints), list(frames)
    F = np.empty((n + len(names), 4, 4))
    fix = np.empty((n, 4, 4))
    parent = np.empty(n + len(names), dtype=np.int64)
    for i, (j, p) in enumerate(zip(joints, parents)):
        Ra = np.eye(4)
        Ra[:3, :3] = _z_to_axis(j.axis)
        F[i] = (base if p < 0 else fix[p]) @ j.origin @ _motion(j, j.offset) @ Ra
        fix[i] = Ra.T
        parent[i] = p
    for b, name in enumerate(names):
        k, T = frames[name]
        F[n + b] = (fix[k - 1] if k > 0 else base) @ T
        parent[n + b] = k - 1
    jtype = np.array([1 if j.type == "prismatic" else 0 for j in joints], dtype=np.int64)
    tip_rows = np.array([names.index(t) for t in tips], dtype=np.int64)
    for a in (fix, jtype, tip_rows):
        a.setflags(write=False)
    return pack_tree(F, parent, jtype), tip_rows, jtype, fix
