"""Every cached kernel has a numba cache entry of its own (no two share an index file).

numba names a kernel's on-disk cache entry by the module, qualified name and line of its Python
function, not by its compile flags: a serial copy made as ``njit(...)(parallel_kernel.py_func)``
would share the parallel kernel's entry, and each would load the other's code from the cache.
"""

from __future__ import annotations

import importlib
import pkgutil
from collections import defaultdict

import numba as nb

import dlsik


def _dispatchers() -> dict[str, list[str]]:
    """Index file -> the dotted names of the cached dispatchers that use it, over dlsik's modules."""
    seen: dict[int, str] = {}
    for info in pkgutil.walk_packages(dlsik.__path__, "dlsik."):
        if info.name.endswith("__main__"):  # runs the command line
            continue
        try:
            module = importlib.import_module(info.name)
        except ImportError:  # a module of an optional extra that is not installed
            continue
        for name, value in vars(module).items():
            if isinstance(value, nb.core.registry.CPUDispatcher) and getattr(value, "_cache", None) is not None:
                seen.setdefault(id(value), f"{info.name}.{name}")
                seen[id(value)] = min(seen[id(value)], f"{info.name}.{name}")
                _BY_ID[id(value)] = value
    by_index: dict[str, list[str]] = defaultdict(list)
    for key, name in seen.items():
        cache_file = getattr(_BY_ID[key]._cache, "_cache_file", None)
        if cache_file is not None:  # a NullCache (cache=False) has none
            by_index[cache_file._index_path].append(name)
    return by_index


_BY_ID: dict[int, object] = {}


def test_no_two_cached_kernels_share_a_cache_entry() -> None:
    by_index = _dispatchers()
    assert len(by_index) > 100  # the walk found the kernels
    shared = {path: names for path, names in by_index.items() if len(names) > 1}
    assert not shared, f"kernels sharing a numba cache entry: {sorted(shared.values())}"


def test_the_serial_map_kernels_have_their_own_entries() -> None:
    from dlsik.reach import _collide, _kernels

    pairs = [(_kernels.solve_and_measure, _kernels.solve_and_measure_serial), (_collide.solve_keep, _collide.solve_keep_serial),
             (_collide.resume, _collide.resume_serial), (_collide.measure_list, _collide.measure_list_serial)]
    for parallel, serial in pairs:
        assert parallel.targetoptions.get("parallel") and not serial.targetoptions.get("parallel")
        assert parallel._cache._cache_file._index_path != serial._cache._cache_file._index_path
