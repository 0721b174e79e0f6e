"""ik_result: the per-call constructor of IKResult gives the object the dataclass gives."""

from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest

from dlsik.ik.result import IKResult, ik_result


def test_ik_result_equals_the_dataclass_constructor() -> None:
    """Same fields, repr, dict form and pickle round trip as IKResult(...), and still frozen."""
    q = np.array([0.1, -0.2, 0.3])
    values = (q, True, 1e-6, 2e-5, 7, 1, "converged", 1.5e-5, None)
    fast, slow = ik_result(*values), IKResult(*values)
    assert type(fast) is IKResult
    assert [getattr(fast, f.name) is getattr(slow, f.name) for f in dataclasses.fields(IKResult)] == [True] * 9
    assert repr(fast) == repr(slow)
    assert fast.to_dict() == slow.to_dict()
    back = pickle.loads(pickle.dumps(fast))
    assert repr(back) == repr(slow)
    with pytest.raises(dataclasses.FrozenInstanceError, match="success"):
        fast.success = False  # type: ignore[misc]
