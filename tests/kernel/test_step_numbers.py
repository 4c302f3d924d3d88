"""The STEP number check's fast path says what parsing every number says."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from brepmatch.kernel.io import STEP_NUMBER_LIMIT, bad_step_tuple


def _reference(numbers: bytes) -> bool:
    try:
        return any(not abs(float(x)) <= STEP_NUMBER_LIMIT for x in numbers.split(b","))
    except ValueError:
        return True


_NUMBER = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64).map(lambda v: repr(v)),
    st.floats(-2e6, 2e6).map(lambda v: f"{v:.6E}"),
    st.floats(-2e6, 2e6).map(lambda v: f"{v:.4f}"),
    st.integers(-(10**8), 10**8).map(lambda v: f"{v}."),
    st.sampled_from(
        ["1.E+000", "0.E+00", "-1.5E6", "1000000.", "1000000.1", "12345.E2", "9.99999E5", "$", "", "1.2.3"]
    ),
)


@settings(max_examples=400, deadline=None)
@given(st.lists(_NUMBER, min_size=1, max_size=3), st.sampled_from([",", ", ", ",\n  "]))
def test_the_fast_path_equals_parsing_every_number(values, sep):
    text = sep.join(values).encode()
    assert bad_step_tuple(text) == _reference(text)
