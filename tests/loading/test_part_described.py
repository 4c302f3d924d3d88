"""``inspect``'s numbers: rounded in numpy as Python's ``round`` rounds one number at a time."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from brepmatch.loading.part import _rounded


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(allow_nan=False, allow_infinity=False, min_value=-1e7, max_value=1e7), min_size=1))
def test_rounding_all_at_once_is_rounding_each_to_within_one_step(values):
    """At most one step of 1e-9 apart (the two may break a tie in the last digit apart)."""
    fast = _rounded(np.array(values))
    each = [round(v, 9) for v in values]
    assert all(isinstance(x, float) for x in fast)
    assert np.allclose(fast, each, rtol=1e-15, atol=1.0001e-9)


def test_rows_round_to_rows_of_floats():
    assert _rounded(np.array([[1.0000000004, 2.0], [-0.1234567891, 3.5]])) == [[1.0, 2.0], [-0.123456789, 3.5]]
