"""Random matrices with chosen singular values, some tiny or zero on purpose (shared by tests)."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st


def orthogonal(rng: np.random.Generator, k: int) -> np.ndarray:
    """A random k x k orthogonal matrix (QR of a Gaussian, signs fixed)."""
    q, r = np.linalg.qr(rng.standard_normal((k, k)))
    return q * np.sign(np.diag(r))


def with_singular_values(rng: np.random.Generator, m: int, n: int, s: np.ndarray) -> np.ndarray:
    """U diag(s) V^T (m, n) with random orthogonal U, V; s has min(m, n) entries."""
    p = min(m, n)
    U = orthogonal(rng, m)[:, :p]
    V = orthogonal(rng, n)[:, :p]
    return np.ascontiguousarray((U * s) @ V.T)


@st.composite
def near_singular(draw: st.DrawFn, max_dim: int = 7) -> tuple[np.ndarray, np.ndarray]:
    """(J (m, n), v (m,)): singular values drawn from {0, 1e-12, 1e-6, 1e-3, 0.02, ..., 3}."""
    m = draw(st.integers(1, max_dim))
    n = draw(st.integers(1, max_dim))
    p = min(m, n)
    values = st.sampled_from([0.0, 1e-12, 1e-6, 1e-3, 0.01, 0.02, 0.039, 0.04, 0.1, 0.5, 1.0, 3.0])
    s = np.sort(np.array(draw(st.lists(values, min_size=p, max_size=p))))[::-1]
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    J = with_singular_values(rng, m, n, s)
    v = rng.standard_normal(m) * draw(st.sampled_from([0.0, 1e-3, 1.0, 10.0]))
    return J, v
