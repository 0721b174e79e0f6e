"""The compiled kernels stay inside their arrays: the tests marked ``boundscheck`` run again in a
subprocess with numba's bounds checking on (``NUMBA_BOUNDSCHECK=1``), where an index outside
an array raises IndexError instead of reading or writing other memory.

The subprocess compiles into its own cache (bounds-checked code must not meet the ordinary
cache in either direction), a folder in the temporary directory named by a hash of the
sources and of the numba and Python versions: a later run reuses it, a change to any source
file gets a fresh one (numba's own cache index watches only the file of each compiled
function, not the inlined helpers it uses from other files).

What it runs (``-m boundscheck`` on RUN): the servo step with lower levels of every shape
(tests/unit/test_servo_shapes.py), zero-width limits, overflowing input and two threads
(tests/unit/test_servo_edges.py), the seeded short servo fuzz of random arms and task shapes
(tests/fuzz/test_servo_fuzz.py), and the canary below, which proves that bounds checking is
really on in that run. The servo step is one compiled kernel family (FK and Jacobian, bounds,
SNS, lower levels, gradient), so these cover every kernel it calls.
"""

from __future__ import annotations

import hashlib
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numba as nb
import numpy as np
import pytest

import dlsik

ROOT = Path(__file__).resolve().parents[2]
RUN = ["tests/unit/test_boundscheck.py", "tests/unit/test_servo_shapes.py", "tests/unit/test_servo_edges.py",
       "tests/fuzz/test_servo_fuzz.py"]
INSIDE = os.environ.get("NUMBA_BOUNDSCHECK", "") == "1"


def _cache_dir() -> Path:
    """A cache folder for bounds-checked code, named by the sources it was compiled from."""
    h = hashlib.sha256(f"{sys.version} numba {nb.__version__} numpy {np.__version__}".encode())
    src = Path(dlsik.__file__).resolve().parent
    for path in sorted(src.rglob("*.py")):
        h.update(str(path.relative_to(src)).encode())
        h.update(path.read_bytes())
    return Path(tempfile.gettempdir()) / f"dlsik-boundscheck-{h.hexdigest()[:16]}"


@pytest.mark.boundscheck
@pytest.mark.skipif(not INSIDE, reason="runs inside the bounds-checked subprocess only")
def test_bounds_checking_is_on_in_this_run() -> None:
    @nb.njit
    def past_the_end(a: np.ndarray) -> float:
        return a[a.shape[0]]

    with pytest.raises(IndexError):
        past_the_end(np.zeros(3))


# the servo kernel family compiled again with bounds checks into a fresh cache (about 2 minutes
# of one core on a quiet machine, the longest test of the suite): coverage no other test gives,
# so CI runs it (make test skips it)
@pytest.mark.slow
@pytest.mark.skipif(INSIDE, reason="this is the bounds-checked run")
def test_kernels_stay_in_bounds_with_bounds_checking_on() -> None:
    env = dict(os.environ, NUMBA_BOUNDSCHECK="1", NUMBA_CACHE_DIR=str(_cache_dir()),
               PYTHONPATH=os.pathsep.join([str(Path(dlsik.__file__).resolve().parents[1]),
                                           os.environ.get("PYTHONPATH", "")]))
    cmd = [sys.executable, "-m", "pytest", "-o", "addopts=", "-q", "-m", "boundscheck", "-p", "no:cacheprovider",
           *RUN]
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=3600)
    tail = (proc.stdout[-6000:] + proc.stderr[-3000:]).strip()
    assert proc.returncode == 0, f"the bounds-checked run failed (exit {proc.returncode}):\n{tail}"
    passed = re.search(r"(\d+) passed", proc.stdout.strip().splitlines()[-1])
    assert passed is not None and int(passed.group(1)) > 1, tail  # the canary and the kernels' tests
