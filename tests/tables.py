"""Comparing result tables in tests: structured arrays field by field, NaN equal to NaN."""
from __future__ import annotations

import numpy as np


def assert_same_table(a, b) -> None:
    """Assert that two arrays, structured or not, hold the same values (NaN == NaN).

    ``np.testing.assert_array_equal`` counts NaN as equal in float arrays but not inside
    the records of a structured array (a band table's law shares are NaN for one law).
    """
    a, b = np.asarray(a), np.asarray(b)
    assert a.dtype == b.dtype and a.shape == b.shape, (a.dtype, b.dtype, a.shape, b.shape)
    if a.dtype.names is None:
        np.testing.assert_array_equal(a, b)
        return
    for name in a.dtype.names:
        assert_same_table(a[name], b[name])
