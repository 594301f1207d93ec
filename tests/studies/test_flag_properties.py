"""Property-based tests (hypothesis) of the numeric flag validators: whatever the text,
a finite value in range or the project's own one-line error, never another exception."""
import argparse
import math

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from studies.commands.common import number

FAST = settings(max_examples=60, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture])


@FAST
@given(text=st.one_of(st.text(max_size=12), st.floats().map(repr), st.integers().map(str)),
       kind=st.sampled_from([float, int]), lo=st.sampled_from([None, 0, 3]),
       open_=st.booleans())
def test_numeric_validators_return_finite_values_in_range_or_refuse(text, kind, lo, open_):
    parse = number(kind, lo=lo, lo_open=open_, hi=1e6)
    try:
        v = parse(text)
    except argparse.ArgumentTypeError as exc:
        assert str(exc) and "\n" not in str(exc)
        return
    assert isinstance(v, kind) and math.isfinite(v) and v <= 1e6
    assert lo is None or (v > lo if open_ else v >= lo)
