"""The robot's collision model (``robot.collision``) and its distances (``robot.distances``).

Each link of the chain (or of every branch of a tree), and each link fixed to one (flange,
tool, hand), carries the shapes of its URDF ``<collision>`` elements: boxes, spheres and
capsules exactly, cylinders and meshes as enclosing capsules with flat ends
(:mod:`dlsik.model._mesh_fit`, :mod:`dlsik.model._mesh_pieces`), so every distance dlsik
computes is at most the true one. A link without ``<collision>`` has no shape (and says so); it is never
taken as a point.

Self-collision pairs: every two links with shapes, except links on the same body (fixed
together), adjacent links (one joint apart, by the parent array for a tree), the pairs an SRDF's ``<disable_collisions>``
lists, pairs already touching (distance <= 0) at the middle of the joint ranges, and pairs
closer than :data:`ALWAYS_NEAR` (1 cm, the default ``min_distance``) at every one of
:data:`NEAR_SAMPLES` seeded random configurations ("always near": they could never be held
apart; MoveIt's setup assistant drops pairs always in contact the same way).
``robot.collision.excluded`` gives every left-out pair with its reason.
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
from dlsik.model import _distance_fastpath as fast
from dlsik.model._collision_bounds import BOUND, CLIPPED, bound_radius
from dlsik.model._collision_urdf import CollisionSpec, LinkSpec, RawShape

__all__ = ["LinkCollision", "CollisionModel", "Distances", "PackedPairs", "build_model", "builtin_spec", "fitted_spec", "packed_pairs",
           "robot_distances"]

ALWAYS_NEAR = 0.01  # [m] a self pair closer than this at every sampled configuration is left out
NEAR_SAMPLES = 1000  # the seeded random configurations of that test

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
        flat_ends: per shape, None or ``(e_a, e_b)`` [m]: a capsule fitted to part of a mesh is
            also cut flat by the planes normal to its axis at e_a before a and e_b beyond b (the
            part's extremes); distances use that bound too (:mod:`dlsik.model._collision_bounds`).
            Empty: none for every shape.
    """

    link: str
    body: int
    shapes: tuple[Shape, ...]
    sources: tuple[str, ...]
    margins: tuple[float, ...]
    note: str = ""
    flat_ends: tuple[tuple[float, float] | None, ...] = ()

    def ends(self, k: int) -> tuple[float, float] | None:
        """Shape k's flat ends (None: a plain shape)."""
        return self.flat_ends[k] if self.flat_ends else None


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
            for k, (shape, source, margin) in enumerate(zip(lc.shapes, lc.sources, lc.margins)):
                ends = lc.ends(k)
                flat = "" if ends is None else f", flat ends {ends[0] * 1e3:.1f} / {ends[1] * 1e3:.1f} mm past a / b"
                lines.append(f"{lc.link} (body {lc.body}): {type(shape).__name__} from {source}, margin "
                             f"{margin * 1e3:.1f} mm{flat}")
        lines.append(f"self-collision pairs: {len(self.self_pairs)}; excluded: {len(self.excluded)}")
        for (a, b), why in self.excluded.items():
            if why.startswith("always near"):
                lines.append(f"excluded {a} - {b}: {why}")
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


def _distances_of(pairs: tuple[tuple[str, str], ...], distance: FloatArray) -> Distances:
    """``Distances(pairs, distance)`` without the frozen dataclass's ``__init__`` (which sets each
    field through ``object.__setattr__``: 0.5 us of a 5 us ``robot.distances`` call)."""
    out = _NEW(Distances)
    fields = out.__dict__
    fields["pairs"] = pairs
    fields["distance"] = distance
    return out


_NEW = object.__new__


def _shape(raw: RawShape) -> list[tuple[Shape, str, float, tuple[float, float] | None]]:
    """[(shape in the link frame, source, margin, flat ends)] of one raw ``<collision>`` element
    (a ready ``"shape"`` carries ``values = (margin,)`` or ``(margin, e_a, e_b)``)."""
    from dlsik.model import _mesh_fit as fit

    T = raw.origin
    R, p = T[:3, :3], T[:3, 3]
    v = raw.values
    if raw.kind == "shape":
        ends = (float(v[1]), float(v[2])) if len(v) == 3 else None
        return [(raw.shape, raw.where or "given", v[0] if v else 0.0, ends)]
    if raw.kind == "box":
        return [(Box(T, v), "box", 0.0, None)]
    if raw.kind == "sphere":
        return [(Sphere(p, v[0]), "sphere", 0.0, None)]
    if raw.kind == "capsule":
        return [(Capsule(p - 0.5 * v[1] * R[:, 2], p + 0.5 * v[1] * R[:, 2], v[0]), "capsule", 0.0, None)]
    if raw.kind == "cylinder":
        h, r, margin = fit.cylinder_capsule(v[0], v[1])
        return [(Capsule(p - h * R[:, 2], p + h * R[:, 2], r), "cylinder -> capsule", margin, _cylinder_ends(h, r, v[1]))]
    if raw.path is None:
        raise UrdfError(f"urdf: {raw.where}: {raw.problem}")
    pieces = fit.fitted_mesh(raw.path, raw.values, raw.where)
    name = raw.path.replace("\\", "/").rsplit("/", 1)[-1]
    count = len(pieces)
    return [(Capsule(R @ a + p, R @ b + p, r), f"mesh {name} -> capsule" + (f" {k + 1}/{count}" if count > 1 else ""),
             margin, ends) for k, (a, b, r, ends, margin) in enumerate(pieces)]


def _cylinder_ends(h: float, r: float, length: float) -> tuple[float, float] | None:
    """A cylinder's capsule (half segment h, radius r) is cut flat at the cylinder's end faces."""
    if h <= 0.0:
        return None
    e = min(max(0.5 * length - h, 0.0) + 1e-9, r)
    return e, e


def _links(spec: CollisionSpec | None) -> list[tuple[LinkCollision, tuple[int, FloatArray]]]:
    """Each link's collision shapes with its frame (k, T)."""
    if spec is None:
        return []
    out = []
    for ls in spec.resolved():
        made = [m for raw in ls.shapes for m in _shape(raw)]
        ends = tuple(m[3] for m in made)
        out.append((LinkCollision(ls.name, ls.frame[0], tuple(m[0] for m in made), tuple(m[1] for m in made),
                                  tuple(m[2] for m in made), "" if made else NO_SHAPE,
                                  ends if any(e is not None for e in ends) else ()), ls.frame))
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


def fitted_spec(robot: Any) -> CollisionSpec | None:
    """The robot's description with its fitted shapes ready (no mesh to read again): what a
    pickled robot carries once its model was built, so that workers never refit."""
    spec = robot._collision_spec
    model = robot._cache.get("collision")
    if model is None or spec is None or spec.urdf is None:
        return spec
    frames = dict(spec.frames)
    links = tuple(LinkSpec(lc.link, frames[lc.link], tuple(
        RawShape("shape", np.eye(4), (margin,) if lc.ends(k) is None else (margin, *lc.ends(k)), shape=shape, where=source)
        for k, (shape, source, margin) in enumerate(zip(lc.shapes, lc.sources, lc.margins)))) for lc in model.links)
    return CollisionSpec(links, disabled=spec.disabled, source=spec.source)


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
        for k, shape in enumerate(lc.shapes):
            kind, row = shape.placed(L).encode()
            row = np.array(row, dtype=np.float64)
            ends = lc.ends(k)
            if ends is not None:
                row[CLIPPED], row[CLIPPED + 1], row[CLIPPED + 2] = 1.0, ends[0], ends[1]
            row[BOUND] = bound_radius(kind, row)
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
            elif _adjacent(robot, a.body, b.body):
                excluded[key] = "adjacent (one joint apart)"
            elif frozenset(key) in disabled:
                excluded[key] = "disabled in the SRDF"
            else:
                candidates.append((i, j))
    table = _pairs_of(candidates, shape_link_a)
    if candidates:
        ci, cf = CK.pack(shapes, table, len(candidates))
        st = CK.new_work(robot.dof, len(kinds), table.pairs.shape[0], len(candidates))
        empty_k, empty_r = np.zeros(0, dtype=np.int64), np.zeros((0, 16))
        kernel_single(robot, np.ascontiguousarray(robot.mid_configuration(), dtype=np.float64), ci, cf, empty_k,
                      empty_r, st)
        group = CK.work_views(st, robot.dof, len(kinds), table.pairs.shape[0], len(candidates)).group
        kept = []
        for g, (i, j) in enumerate(candidates):
            if group[g] <= 0.0:
                excluded[(links[i].link, links[j].link)] = "touching at the mid-range configuration"
            else:
                kept.append((i, j))
        candidates = _drop_always_near(robot, kept, shapes, shape_link_a, links, excluded)
        table = _pairs_of(candidates, shape_link_a)
    self_pairs = tuple((links[i].link, links[j].link) for i, j in candidates)
    return CollisionModel(links, self_pairs, MappingProxyType(excluded), shapes, shape_link_a, table)


def _drop_always_near(robot: Any, candidates: list[tuple[int, int]], shapes: CK.RobotShapes, shape_link: IntArray,
                      links: tuple[LinkCollision, ...], excluded: dict[tuple[str, str], str]) -> list[tuple[int, int]]:
    """The candidate pairs without those closer than :data:`ALWAYS_NEAR` at every one of
    :data:`NEAR_SAMPLES` seeded random configurations (as MoveIt's setup assistant leaves out
    pairs it finds in contact at every sample): such a pair can never be held ``min_distance``
    apart, so it would put every start inside the constraint. Each one dropped is listed in
    ``excluded`` with its largest sampled distance."""
    if not candidates or robot.dof == 0:
        return candidates
    table = _pairs_of(candidates, shape_link)
    ci, cf = CK.pack(shapes, table, len(candidates))
    Q = np.ascontiguousarray(robot.random_configurations(NEAR_SAMPLES, seed=0), dtype=np.float64)
    D = np.empty((NEAR_SAMPLES, len(candidates)))
    sk, sr = np.zeros(0, dtype=np.int64), np.zeros((0, 16))
    tree = getattr(robot, "tree", None)  # one thread: no threading layer to start for this
    if tree is None:
        CK._batch_rows(robot._F, robot._jtype, Q, ci, cf, sk, sr, D, 0, NEAR_SAMPLES)
    else:
        CK._tree_batch_rows(tree, Q, ci, cf, sk, sr, D, 0, NEAR_SAMPLES)
    largest = D.max(axis=0)
    kept = []
    for g, (i, j) in enumerate(candidates):
        if largest[g] < ALWAYS_NEAR:
            excluded[(links[i].link, links[j].link)] = (
                f"always near: closer than {ALWAYS_NEAR * 1e3:.0f} mm at every one of {NEAR_SAMPLES} sampled "
                f"configurations (at most {largest[g] * 1e3:.1f} mm)")
        else:
            kept.append((i, j))
    return kept


def _adjacent(robot: Any, a: int, b: int) -> bool:
    """Bodies a and b are one joint apart: joint b-1 hangs from body a, or joint a-1 from b
    (a chain: |a - b| = 1; a tree: by its parent array)."""
    parents = getattr(robot, "parents", None)
    if parents is None:
        return abs(a - b) == 1
    return (b >= 1 and parents[b - 1] == a - 1) or (a >= 1 and parents[a - 1] == b - 1)


def kernel_single(robot: Any, q: FloatArray, ci: IntArray, cf: FloatArray, sk: IntArray, sr: FloatArray,
                  st: FloatArray) -> bool:
    """The compiled group minima of one configuration, for a chain or a tree."""
    tree = getattr(robot, "tree", None)
    if tree is None:
        return bool(CK.group_minima(robot._F, robot._jtype, q, ci, cf, sk, sr, st))
    return bool(CK.tree_group_minima(tree, q, ci, cf, sk, sr, st))


def kernel_batch(robot: Any, Q: FloatArray, ci: IntArray, cf: FloatArray, sk: IntArray, sr: FloatArray,
                 D: FloatArray) -> None:
    """The compiled distances of a batch (every core), for a chain or a tree."""
    tree = getattr(robot, "tree", None)
    if tree is None:
        CK.distances_batch(robot._F, robot._jtype, Q, ci, cf, sk, sr, D)
    else:
        CK.tree_distances_batch(tree, Q, ci, cf, sk, sr, D)


def _pairs_of(link_pairs: list[tuple[int, int]], shape_link: IntArray) -> CK.PairTable:
    pairs, groups = [], []
    for g, (i, j) in enumerate(link_pairs):
        for s in np.flatnonzero(shape_link == i):
            for t in np.flatnonzero(shape_link == j):
                pairs.append((int(s), int(t)))
                groups.append(g)
    return _table(pairs, groups)


@dataclass(frozen=True, eq=False)
class PackedPairs:
    """A robot's pair list against one scene layout, packed for the kernels (see
    :func:`dlsik.model._collision_kernels.unpack_state`): ``ci``, ``cf``, a work array ``st``
    (one caller at a time: ``lock``), the pair ``names`` per group, the ``table`` and the sizes."""

    ci: IntArray
    cf: FloatArray
    st: FloatArray
    names: tuple[tuple[str, str], ...]
    table: CK.PairTable
    dof: int
    shapes: int
    bodies: IntArray  # (P, 2): the bodies of each shape pair's two shapes, -1 for an obstacle
    lock: Any = field(default_factory=threading.Lock, repr=False)
    groups: int = 0  # len(names)
    tree: Any = None  # a TreeRobot's packed tree (its kernels), None for a chain
    minima: Any = None  # the view of st's group minima (G,), which robot.distances copies out

    def work(self, st: FloatArray | None = None) -> CK.Work:
        """Named views of the work array (``st``: another one of the same layout)."""
        return CK.work_views(self.st if st is None else st, self.dof, self.shapes, self.table.pairs.shape[0],
                             len(self.names))

    def new_work(self) -> FloatArray:
        return CK.new_work(self.dof, self.shapes, self.table.pairs.shape[0], len(self.names))


def packed_pairs(robot: Any, scene: Scene | None) -> PackedPairs:
    """The robot's packed pair list for ``scene``'s names (built once per layout, kept)."""
    key = ("collision_table", None if scene is None else scene.names)
    hit = robot._cache.get(key)
    if hit is None:
        model = robot.collision
        table, names = _full_table(model, scene)
        ci, cf = CK.pack(model.shapes, table, len(names))
        S = model.shapes.kinds.shape[0]
        body = np.concatenate([model.shapes.body, [-1]]).astype(np.int64)
        bodies = body[np.minimum(table.pairs, S)]  # an obstacle's index j >= S reads the -1
        st = CK.new_work(robot.dof, S, table.pairs.shape[0], len(names))
        hit = robot._cache[key] = PackedPairs(ci, cf, st, names, table, robot.dof, S, bodies, groups=len(names),
                                              tree=getattr(robot, "tree", None), minima=st[st.shape[0] - len(names):])
    return hit


_NO_KINDS = np.zeros(0, dtype=np.int64)
_NO_ROWS = np.zeros((0, 16))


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


_F64 = np.dtype(np.float64)


def robot_distances(robot: Any, q: Any, scene: Scene | None) -> Distances:
    """``robot.distances``: see :meth:`dlsik.Robot.distances`."""
    if type(q) is np.ndarray and q.dtype is _F64 and q.ndim == 1:
        # the fast path (model/_distance_fastpath.py): a kept pair list, straight into the
        # compiled kernel, which checks q; any status but 0 takes the validating path below
        packed = robot._cache.get(("collision_table", None if scene is None else scene.names)) \
            if scene is None or type(scene) is Scene else None
        if packed is not None and packed.lock.acquire(blocking=False):
            try:
                sk, sr = (_NO_KINDS, _NO_ROWS) if scene is None else scene.arrays()
                if packed.tree is None:
                    status = fast.CHAIN(robot._F, robot._jtype, q, packed.ci, packed.cf, sk, sr, packed.st)
                else:
                    status = fast.TREE(packed.tree, q, packed.ci, packed.cf, sk, sr, packed.st)
                if status == 0:
                    return _distances_of(packed.names, packed.minima.copy())
            finally:
                packed.lock.release()
    return _checked_distances(robot, q, scene)


def _checked_distances(robot: Any, q: Any, scene: Scene | None) -> Distances:
    from dlsik.validation import check_finite

    if scene is not None and not isinstance(scene, Scene):
        from dlsik.errors import InputError

        raise InputError(f"scene: expected a dlsik.Scene or None, got {type(scene).__name__}")
    packed = packed_pairs(robot, scene)
    sk, sr = (_NO_KINDS, _NO_ROWS) if scene is None else scene.arrays()
    qa = robot._check_q(q)
    if qa.ndim == 2:
        check_finite(qa, "q")
        D = np.empty((qa.shape[0], len(packed.names)))
        if D.size:
            kernel_batch(robot, qa, packed.ci, packed.cf, sk, sr, D)
        return Distances(packed.names, D)
    mine = packed.lock.acquire(blocking=False)  # else another thread has the kept work array
    st = packed.st if mine else packed.new_work()
    try:
        if not kernel_single(robot, qa, packed.ci, packed.cf, sk, sr, st):
            check_finite(qa, "q")
        return Distances(packed.names, st[st.shape[0] - len(packed.names):].copy())
    finally:
        if mine:
            packed.lock.release()
