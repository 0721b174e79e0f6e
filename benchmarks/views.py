"""The kernels' state views: the raw-pointer intrinsic against two supported ways to take them.

Usage: ``python benchmarks/views.py [--quick] [--json PATH | --no-json]``

The kernels carve their state arrays into blocks with ``view1`` / ``view2``
(``src/dlsik/singular/_views.py``). Compared here, each as the body of those two functions:

- "intrinsic": ``numba.carray`` over an address turned into a pointer by a small
  ``numba.extending.intrinsic`` (numba's extension API, tied to its internals): what the
  kernels used before, kept in this script as the reference;
- "slices": ``a[o : o + k]``, and ``.reshape((rows, cols))`` for a matrix (a 2-D ``a``
  reshaped to 1-D first): plain NumPy indexing, which numba compiles to reference-counted
  views;
- "cffi": ``numba.carray`` over the ``double *`` that ``cffi.FFI().from_buffer`` gives for a
  contiguous array (both are documented nopython-mode features of numba): what the kernels
  use now, the source as it is.

The question (docs/compat.md): is a supported way within 10 % of the intrinsic's speed on
the hot paths? (Yes: cffi.) One copy of the package per variant is made in a temporary folder, identical
but for those two function bodies. Each copy runs the same timing child in its own process
with its own numba cache (one process cannot hold two versions of the same compiled kernels).
After one compiling run of each, the children run in turn, round after round, so that all
see the same load from other processes; a ratio is variant / intrinsic within one round, and
the median over rounds is printed.

Timed (the thread's CPU time, the least mean over repeats of a loop of calls):

- ``dls_solve``: the compiled damped solve on its own, called from a compiled loop along 100
  IRb2000 Jacobians near the wrist singularity (InverseIteration(count=2), SigmaBand);
- ``DampedInverse.solve``: the same solves through the public Python call;
- ``Clik.step``: one CLIK cycle of the IRb2000 (no limits);
- ``servo step``: one Panda cycle with the hard limits and two null-space tasks;
- ``solve_ik``: 20 UR5 targets.

``--quick`` (``make bench-check``) times the first two only (the inverse layer's kernels, the
fewest to compile) in 2 rounds, and keeps the three copies and their caches in
``~/.cache/dlsik-bench/views/``, synced with ``src/dlsik`` file by file (an unchanged file keeps
its modification time), so that a quick run compiles only what changed since the last one. The checks are the median ratios
variant / intrinsic (time ratios, lower is better).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# the bodies of view1 and view2 as shipped (cffi), and each variant's bodies and the code it
# appends to the module ("intrinsic" is the implementation that cffi replaced, kept here as
# the reference it had to match)
VIEW1 = "return nb.carray(_FFI.from_buffer(_flat(a)[offset:]), (k,))"
VIEW2 = "return nb.carray(_FFI.from_buffer(_flat(a)[offset:]), (rows, cols))"
INTRINSIC = """
from numba.core import types
from numba.extending import intrinsic


@intrinsic
def _as_pointer(typingctx, address, like):  # a pointer to the element type of ``like``
    ptr = types.CPointer(like.dtype)
    sig = ptr(types.uintp, like)

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], context.get_value_type(ptr))

    return sig, codegen
"""
SLICES = """
from numba.extending import overload


def _flat(a):
    pass


@overload(_flat, inline="always")
def _flat_overload(a):  # a 1-D array as it is, a 2-D one reshaped (chosen at typing time)
    if a.ndim == 1:
        return lambda a: a
    return lambda a: a.reshape(a.size)
"""
VARIANTS = {
    "intrinsic": ("return nb.carray(_as_pointer(a.ctypes.data + a.itemsize * offset, a), (k,))",
                  "return nb.carray(_as_pointer(a.ctypes.data + a.itemsize * offset, a), (rows, cols))",
                  INTRINSIC),
    "slices": ("return _flat(a)[offset : offset + k]",
               "return _flat(a)[offset : offset + rows * cols].reshape((rows, cols))", SLICES),
    "cffi": None,  # the source as it is
}


def _copy(dest: Path, variant: str) -> Path:
    """A copy of src/dlsik under dest with the views of ``variant``; returns dest."""
    shutil.copytree(ROOT / "src" / "dlsik", dest / "dlsik",
                    ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
    change = VARIANTS[variant]
    if change is not None:
        path = dest / "dlsik" / "singular" / "_views.py"
        text = path.read_text()
        if VIEW1 not in text or VIEW2 not in text:
            raise SystemExit(f"{path}: the view bodies changed; update VIEW1/VIEW2 in {__file__}")
        path.write_text(text.replace(VIEW1, change[0]).replace(VIEW2, change[1]) + change[2])
    return dest


def _child(quick: bool) -> dict[str, float]:
    """Run in a copy's process: {case: seconds per call}."""
    import numba as nb
    import numpy as np

    import dlsik
    from dlsik.inverse._kernels import dls_solve

    if not Path(dlsik.__file__).resolve().is_relative_to(Path.cwd().resolve()):
        raise SystemExit(f"the child imported {dlsik.__file__}, not the copy in {Path.cwd()}")
    loops, repeats = (5, 3) if quick else (20, 7)
    irb = dlsik.load_robot("irb2000")
    qs = [np.array([0.2, 0.3, 0.1, 0.4, 0.02 * t, 0.1]) for t in np.linspace(1, -1, 50)]
    Js = np.array([irb.jacobian(q) for q in qs + qs[::-1]])
    v = np.array([0.1, -0.2, 0.05, 0.3, 0.1, -0.1])
    inv = dlsik.DampedInverse(schedule=dlsik.damping.SigmaBand(eps=0.04, lam_max=0.04),
                              estimator=dlsik.singular.InverseIteration(count=2))
    sig = inv.solve(Js[0], v).sigma_est.copy()
    dq = np.empty(6)

    @nb.njit(cache=False)
    def solve_loop(Js, v, ibuf, buf, dq, sig, loops):  # noqa: ANN001, ANN202
        acc = 0.0
        for _ in range(loops):
            for k in range(Js.shape[0]):
                acc += dls_solve(Js[k], v, ibuf, buf, dq, sig)
        return acc

    if quick:  # build only what the quick cases use: nothing else is compiled
        cases = {
            "dls_solve (compiled loop)": (lambda: solve_loop(Js, v, inv._ibuf, inv._buf, dq, sig, loops),
                                          loops * len(Js)),
            "DampedInverse.solve": (lambda: [inv.solve(J, v) for _ in range(loops) for J in Js], loops * len(Js)),
        }
        return _best(cases, repeats)
    clik = dlsik.Clik(irb, inverse=inv, gain=(100.0, 100.0), dt=1e-3, limits=None)
    poses = [irb.fk(q) for q in qs]
    panda = dlsik.load_robot("panda")
    qp = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
    servo = dlsik.Clik(panda, tasks=[dlsik.tasks.SingularityAvoidance(), dlsik.tasks.Posture()])
    qps = [qp + 0.01 * np.sin(np.arange(7) + t) for t in range(50)]
    pposes = [panda.fk(q + 0.002) for q in qps]
    ur5 = dlsik.load_robot("ur5")
    targets = ur5.fk(ur5.random_configurations(20, seed=3))
    zero = np.zeros(6)
    cases = {
        "dls_solve (compiled loop)": (lambda: solve_loop(Js, v, inv._ibuf, inv._buf, dq, sig, loops), loops * len(Js)),
        "DampedInverse.solve": (lambda: [inv.solve(J, v) for _ in range(loops) for J in Js], loops * len(Js)),
        "Clik.step (IRb2000)": (lambda: [clik.step(q, T, zero) for _ in range(loops)
                                         for q, T in zip(qs, poses, strict=True)], loops * len(qs)),
        "servo step (Panda, limits + 2 tasks)": (lambda: [servo.step(q, T, zero) for _ in range(loops)
                                                          for q, T in zip(qps, pposes, strict=True)],
                                                 loops * len(qps)),
        "solve_ik (UR5)": (lambda: [dlsik.solve_ik(ur5, T, seed=0) for T in targets], len(targets)),
    }
    return _best(cases, repeats)


def _best(cases: dict, repeats: int) -> dict[str, float]:
    best = {}
    for name, (fn, calls) in cases.items():
        fn()  # compile or load, first-call costs
        t = float("inf")
        for _ in range(repeats):
            t0 = time.thread_time()
            fn()
            t = min(t, (time.thread_time() - t0) / calls)
        best[name] = t
    return best


def _sync(dest: Path, variant: str) -> Path:
    """Bring the kept copy ``dest`` of ``variant`` up to date with src/dlsik, touching only what changed.

    Unchanged files keep their modification time (copied with it), so numba's cache of the
    copy stays valid for them; the variant's ``_views.py`` is rewritten only when its text
    changes, with the source's modification time."""
    src = ROOT / "src" / "dlsik"
    keep = set()
    for p in src.rglob("*"):
        if not p.is_file() or "__pycache__" in p.parts or p.suffix in (".nbi", ".nbc"):
            continue
        rel = p.relative_to(src)
        keep.add(rel)
        target = dest / "dlsik" / rel
        text = p.read_bytes()
        change = VARIANTS[variant]
        if change is not None and rel == Path("singular") / "_views.py":
            body = text.decode()
            if VIEW1 not in body or VIEW2 not in body:
                raise SystemExit(f"{p}: the view bodies changed; update VIEW1/VIEW2 in {__file__}")
            text = (body.replace(VIEW1, change[0]).replace(VIEW2, change[1]) + change[2]).encode()
        if not target.is_file() or target.read_bytes() != text:
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(text)
            shutil.copystat(p, target)
    for p in (dest / "dlsik").rglob("*"):
        if p.is_file() and "__pycache__" not in p.parts and p.relative_to(dest / "dlsik") not in keep:
            p.unlink()
    return dest


def _kept_copies() -> Path:
    """~/.cache/dlsik-bench/views with the three copies, synced with src/dlsik (see :func:`_sync`)."""
    folder = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "dlsik-bench" / "views"
    for name in VARIANTS:
        _sync(folder / name, name)
    return folder


def _run(copy: Path, cache: Path, quick: bool) -> dict[str, float]:
    env = dict(os.environ, PYTHONPATH=str(copy), NUMBA_CACHE_DIR=str(cache), DLSIK_COMPILE_NOTICE="0")
    cmd = [sys.executable, __file__, "--child"] + (["--quick"] if quick else [])
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=copy)
    if done.returncode != 0:
        raise SystemExit(f"the {copy.name} child failed:\n{done.stderr}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer loops, repeats and rounds")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--json", metavar="PATH", default=None, help="write the results here")
    parser.add_argument("--no-json", action="store_true", help="write no results file")
    args = parser.parse_args()
    if args.child:
        print(json.dumps(_child(args.quick)))
        return
    import numba
    import numpy as np

    from _common import output_path  # the child needs neither
    from dlsik.bench.results import Results

    rounds = 2 if args.quick else 7
    res = Results("views", args.quick, dists=("dlsik", "numpy", "numba", "cffi"))
    with tempfile.TemporaryDirectory(prefix="dlsik-views-") as tmp:
        if args.quick:
            kept = _kept_copies()
            sides = {name: (kept / name, kept / f"cache-{name}") for name in VARIANTS}
        else:
            sides = {name: (_copy(Path(tmp) / name, name), Path(tmp) / f"cache-{name}") for name in VARIANTS}
        if not args.quick:  # compile each copy into its own cache (quick: the kept caches, and
            for copy, cache in sides.values():  # each child's timing leaves its first calls out)
                _run(copy, cache, True)
        runs: dict[str, list[dict[str, float]]] = {name: [] for name in sides}
        for _ in range(rounds):
            for name, (copy, cache) in sides.items():
                runs[name].append(_run(copy, cache, args.quick))
    load = os.getloadavg()[0]
    print(f"machine: {platform.platform()}, {platform.machine()}, {os.cpu_count()} CPUs, load average {load:.1f}")
    print(f"versions: python {platform.python_version()}, numba {numba.__version__}, numpy {np.__version__}")
    others = [name for name in VARIANTS if name != "intrinsic"]
    print(f"{'us per call':40s} {'intrinsic':>10s}" + "".join(f" {n:>9s} {'ratio':>6s}" for n in others))
    res.figures = {"rounds": rounds, "rows": []}
    for case in runs["intrinsic"][0]:
        a = [r[case] for r in runs["intrinsic"]]
        line = f"{case:40s} {min(a) * 1e6:10.2f}"
        row = {"case": case, "intrinsic_us": min(a) * 1e6}
        for name in others:
            b = [r[case] for r in runs[name]]
            ratio = float(np.median([y / x for x, y in zip(a, b, strict=True)]))
            line += f" {min(b) * 1e6:9.2f} {ratio:6.3f}"
            row.update({f"{name}_us": min(b) * 1e6, f"{name}_ratio": ratio})
            key = case.split(" (")[0].replace(".", "_").replace(" ", "_").lower()
            res.check(f"{key}.{name}_over_intrinsic", ratio, better="lower", unit="time ratio", peer="intrinsic",
                      what=f"{case}: views by {name} / by the raw-pointer intrinsic (<= 1.10)")
        res.figures["rows"].append(row)
        print(line)
    print("ratio: variant / intrinsic, the median over rounds; a variant may replace the intrinsic "
          "if every ratio is <= 1.10")
    res.write(output_path(args, "views"))


if __name__ == "__main__":
    main()
