"""The robot's collision model (``robot.collision``) and its distances (``robot.distances``).

Each link of the chain, and each link fixed to it (flange, tool, hand), carries the shapes of
its URDF ``<collision>`` elements: boxes, spheres and capsules exactly, cylinders and meshes
as enclosing capsules (:mod:`dlsik.model._mesh_fit`), so every distance dlsik computes is at
most the true one. A link without ``<collision>`` has no shape (and says so); it is never
taken as a point.

Self-collision pairs: every two links with shapes, except links on the same body (fixed
together), adjacent links (one joint apart), the pairs an SRDF's ``<disable_collisions>``
lists, and pairs already touching (distance <= 0) at the middle of the joint ranges.
"""

from __future__ import annotations

import threading
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.errors import UnknownNameError, UrdfError
from dlsik.geometry import Box, Capsule, Scene, Sphere
from dlsik.geometry.shapes import Shape
from dlsik.model import _collision_kernels as CK
from dlsik.model._collision_urdf import CollisionSpec, LinkSpec, RawShape

__all__ = ["LinkCollision", "CollisionModel", "Distances", "build_model", "builtin_spec", "robot_distances"]

NO_SHAPE = "no <collision> element: no shape (never treated as a point)"


@dataclass(frozen=True, eq=False)
class LinkCollision:
    """One link's collision shapes.

    Attributes:
        link: the link name.
        body: it moves with the first ``body`` joints (0: the base).
        shapes: the shapes in the link's frame.
        sources: per shape, what it stands for (``"box"``, ``"mesh link3.stl -> capsule"``, ...).
        margins: per shape, the mean gap [m] between the shape and what it encloses (0 exact).
        note: empty, or why the link has no shape.
    """

    link: str
    body: int
    shapes: tuple[Shape, ...]
    sources: tuple[str, ...]
    margins: tuple[float, ...]
    note: str = ""


@dataclass(frozen=True, eq=False)
class CollisionModel:
    """``robot.collision``: the links' shapes, the self-collision pairs kept and those left out.

    Attributes:
        links: one :class:`LinkCollision` per link of the chain and each link fixed to it.
        self_pairs: the link pairs checked for self-collision.
        excluded: the link pairs left out, with the reason.
        shapes: the kernels' :class:`dlsik.model._collision_kernels.RobotShapes` (S shapes).
        shape_link: (S,) index into ``links`` of each shape.
        self_table: shape pairs and their group (index into ``self_pairs``).
    """

    links: tuple[LinkCollision, ...]
    self_pairs: tuple[tuple[str, str], ...]
    excluded: Mapping[tuple[str, str], str]
    shapes: CK.RobotShapes
    shape_link: IntArray
    self_table: CK.PairTable
    _lock: Any = field(default_factory=threading.Lock, repr=False)

    def link(self, name: str) -> LinkCollision:
        for lc in self.links:
            if lc.link == name:
                return lc
        raise UnknownNameError(f"link: unknown link {name!r}; links: {', '.join(lc.link for lc in self.links)}")

    def __str__(self) -> str:
        lines = []
        for lc in self.links:
            if not lc.shapes:
                lines.append(f"{lc.link} (body {lc.body}): {lc.note}")
            for shape, source, margin in zip(lc.shapes, lc.sources, lc.margins):
                lines.append(f"{lc.link} (body {lc.body}): {type(shape).__name__} from {source}, margin {margin * 1e3:.1f} mm")
        lines.append(f"self-collision pairs: {len(self.self_pairs)}; excluded: {len(self.excluded)}")
        return "\n".join(lines)


@dataclass(frozen=True, eq=False)
class Distances:
    """``robot.distances(q, scene)``: pairs and their signed distances.

    Attributes:
        pairs: ``(name_a, name_b)``: two link names (self-collision) or a link and an obstacle.
        distance: (P,) or (B, P) signed distances [m], the smallest over the two links' shapes
            (negative: overlapping, by minus the penetration depth).
    """

    pairs: tuple[tuple[str, str], ...]
    distance: FloatArray


def _shape(raw: RawShape) -> list[tuple[Shape, str, float]]:
    """[(shape in the link frame, source, margin)] of one raw ``<collision>`` element."""
    from dlsik.model import _mesh_fit as fit

    T = raw.origin
    R, p = T[:3, :3], T[:3, 3]
    v = raw.values
    if raw.kind == "shape":
        return [(raw.shape, raw.where or "given", raw.values[0] if raw.values else 0.0)]
    if raw.kind == "box":
        return [(Box(T, v), "box", 0.0)]
    if raw.kind == "sphere":
        return [(Sphere(p, v[0]), "sphere", 0.0)]
    if raw.kind == "capsule":
        return [(Capsule(p - 0.5 * v[1] * R[:, 2], p + 0.5 * v[1] * R[:, 2], v[0]), "capsule", 0.0)]
    if raw.kind == "cylinder":
        h, r, margin = fit.cylinder_capsule(v[0], v[1])
        return [(Capsule(p - h * R[:, 2], p + h * R[:, 2], r), "cylinder -> capsule", margin)]
    if raw.path is None:
        raise UrdfError(f"urdf: {raw.where}: {raw.problem}")
    pieces = fit.fitted_mesh(raw.path, raw.values, raw.where)
    name = raw.path.replace("\\", "/").rsplit("/", 1)[-1]
    count = len(pieces)
    return [(Capsule(R @ a + p, R @ b + p, r), f"mesh {name} -> capsule" + (f" {k + 1}/{count}" if count > 1 else ""),
             margin) for k, (a, b, r, margin) in enumerate(pieces)]


def _links(spec: CollisionSpec | None) -> list[tuple[LinkCollision, tuple[int, FloatArray]]]:
    """Each link's collision shapes with its frame (k, T)."""
    if spec is None:
        return []
    out = []
    for ls in spec.resolved():
        made = [m for raw in ls.shapes for m in _shape(raw)]
        out.append((LinkCollision(ls.name, ls.frame[0], tuple(m[0] for m in made), tuple(m[1] for m in made),
                                  tuple(m[2] for m in made), "" if made else NO_SHAPE), ls.frame))
    return out


def builtin_spec(joint_names: tuple[str, ...], rows: tuple[tuple[Any, ...], ...],
                 disabled: tuple[tuple[str, str], ...], source: str) -> CollisionSpec:
    """The collision description of a built-in robot: ``rows`` of ``(link, frame, a, b,
    radius, margin, mesh)``, a capsule in the frame ``"base"`` or of a joint (its child frame),
    fitted to ``mesh``; ``disabled``: pairs left out of self-collision (the arm's SRDF)."""
    identity = np.eye(4)
    links: dict[str, list[RawShape]] = {}
    frames: dict[str, tuple[int, FloatArray]] = {}
    for link, frame, a, b, radius, margin, mesh in rows:
        k = 0 if frame == "base" else joint_names.index(frame) + 1
        frames[link] = (k, identity)
        where = f"mesh {mesh} -> capsule (fitted, built in)"
        links.setdefault(link, []).append(RawShape("shape", identity, (margin,), shape=Capsule(a, b, radius), where=where))
    specs = tuple(LinkSpec(link, frames[link], tuple(shapes)) for link, shapes in links.items())
    return CollisionSpec(specs, disabled=frozenset(frozenset(p) for p in disabled), source=source)


def _body_transform(robot: Any, frame: tuple[int, FloatArray]) -> FloatArray:
    """Link frame -> body frame of the kernels' chain (see dlsik.model._frames)."""
    k, T = frame
    return (robot._frame_fix[k - 1] if k > 0 else robot._base) @ T


def _table(pairs: list[tuple[int, int]], groups: list[int]) -> CK.PairTable:
    p = np.array(pairs, dtype=np.int64).reshape(-1, 2)
    return CK.PairTable(p, np.array(groups, dtype=np.int64))


def build_model(robot: Any, spec: CollisionSpec | None) -> CollisionModel:
    """The fitted collision model of ``robot`` from its description ``spec``."""
    made = _links(spec)
    links = tuple(lc for lc, _ in made)
    kinds, body, local, shape_link = [], [], [], []
    for li, (lc, frame) in enumerate(made):
        L = _body_transform(robot, frame)
        for shape in lc.shapes:
            kind, row = shape.placed(L).encode()
            kinds.append(kind)
            body.append(lc.body)
            local.append(row)
            shape_link.append(li)
    shapes = CK.RobotShapes(np.array(kinds, dtype=np.int64), np.array(body, dtype=np.int64),
                            np.array(local, dtype=np.float64).reshape(-1, 16))
    shape_link_a = np.array(shape_link, dtype=np.int64)
    excluded: dict[tuple[str, str], str] = {}
    candidates = []
    disabled = spec.disabled if spec is not None else frozenset()
    with_shapes = [i for i, lc in enumerate(links) if lc.shapes]
    for x, i in enumerate(with_shapes):
        for j in with_shapes[x + 1:]:
            a, b = links[i], links[j]
            key = (a.link, b.link)
            if a.body == b.body:
                excluded[key] = "same body (fixed together)"
            elif abs(a.body - b.body) == 1:
                excluded[key] = "adjacent (one joint apart)"
            elif frozenset(key) in disabled:
                excluded[key] = "disabled in the SRDF"
            else:
                candidates.append((i, j))
    table = _pairs_of(candidates, shape_link_a)
    if candidates:
        work = CK.new_work(robot.dof, len(kinds), table.pairs.shape[0], len(candidates))
        empty_k, empty_r = np.zeros(0, dtype=np.int64), np.zeros((0, 16))
        CK.distances(robot._F, robot._jtype, np.ascontiguousarray(robot.mid_configuration(), dtype=np.float64), shapes,
                     empty_k, empty_r, table, work)
        kept = []
        for g, (i, j) in enumerate(candidates):
            if work.group[g] <= 0.0:
                excluded[(links[i].link, links[j].link)] = "touching at the mid-range configuration"
            else:
                kept.append((i, j))
        candidates = kept
        table = _pairs_of(candidates, shape_link_a)
    self_pairs = tuple((links[i].link, links[j].link) for i, j in candidates)
    return CollisionModel(links, self_pairs, MappingProxyType(excluded), shapes, shape_link_a, table)


def _pairs_of(link_pairs: list[tuple[int, int]], shape_link: IntArray) -> CK.PairTable:
    pairs, groups = [], []
    for g, (i, j) in enumerate(link_pairs):
        for s in np.flatnonzero(shape_link == i):
            for t in np.flatnonzero(shape_link == j):
                pairs.append((int(s), int(t)))
                groups.append(g)
    return _table(pairs, groups)


def _full_table(model: CollisionModel, scene: Scene | None) -> tuple[CK.PairTable, tuple[tuple[str, str], ...]]:
    """Self pairs, then every link with shapes against every obstacle."""
    pairs = [tuple(p) for p in model.self_table.pairs.tolist()]
    groups = model.self_table.group.tolist()
    names = list(model.self_pairs)
    S = model.shapes.kinds.shape[0]
    if scene is not None:
        for m, obstacle in enumerate(scene.names):
            for li, lc in enumerate(model.links):
                if not lc.shapes:
                    continue
                g = len(names)
                names.append((lc.link, obstacle))
                for s in np.flatnonzero(model.shape_link == li):
                    pairs.append((int(s), S + m))
                    groups.append(g)
    return _table(pairs, groups), tuple(names)


def robot_distances(robot: Any, q: Any, scene: Scene | None) -> Distances:
    """``robot.distances``: see :meth:`dlsik.Robot.distances`."""
    from dlsik.validation import check_finite

    model = robot.collision
    if scene is not None and not isinstance(scene, Scene):
        from dlsik.errors import InputError

        raise InputError(f"scene: expected a dlsik.Scene or None, got {type(scene).__name__}")
    key = ("collision_table", None if scene is None else scene.names)
    hit = robot._cache.get(key)
    if hit is None:
        table, names = _full_table(model, scene)
        hit = robot._cache[key] = (table, names, CK.new_work(robot.dof, model.shapes.kinds.shape[0],
                                                             table.pairs.shape[0], len(names)), threading.Lock())
    table, names, work, lock = hit
    sk, sr = (np.zeros(0, dtype=np.int64), np.zeros((0, 16))) if scene is None else scene.arrays()
    qa = robot._check_q(q)
    check_finite(qa, "q")
    if qa.ndim == 2:
        D = np.empty((qa.shape[0], len(names)))
        if D.size:
            CK.distances_batch(robot._F, robot._jtype, qa, model.shapes, sk, sr, table, D)
        return Distances(names, D)
    if not lock.acquire(blocking=False):  # another thread has the cached work: use a fresh one
        work = CK.new_work(robot.dof, model.shapes.kinds.shape[0], table.pairs.shape[0], len(names))
        CK.distances(robot._F, robot._jtype, qa, model.shapes, sk, sr, table, work)
        return Distances(names, work.group.copy())
    try:
        CK.distances(robot._F, robot._jtype, qa, model.shapes, sk, sr, table, work)
        return Distances(names, work.group.copy())
    finally:
        lock.release()
