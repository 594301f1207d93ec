"""Property-based tests (hypothesis) of what reads user input: the trace CSV reader and
the typed configuration (the flag validators: tests/studies/test_flag_properties.py).
Whatever the input, the answer is a correct value or the project's own one-line error,
never another exception."""
import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fem.config import SimulationConfig
from runfiles import RunFileError
from runfiles.tracecsv import LENGTH_UNITS_NM, TIME_UNITS_US, read_trace_csv

FAST = settings(max_examples=60, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture])


@FAST
@given(order=st.permutations(range(4)), t_unit=st.sampled_from(["s", "ms", "us", "ns"]),
       w_unit=st.sampled_from(["m", "um", "nm", "pm"]), comments=st.booleans(),
       seed=st.integers(0, 2 ** 16))
def test_trace_reader_finds_columns_by_name_in_any_order_and_unit(tmp_path, order, t_unit, w_unit,
                                                                 comments, seed):
    rng = np.random.default_rng(seed)
    t_us = np.sort(rng.uniform(0, 10, 20))
    w_nm = rng.standard_normal((3, 20))
    names = [f"time_{t_unit}", f"w0_{w_unit}", f"w1_{w_unit}", f"w2_{w_unit}"]
    cols = [t_us / TIME_UNITS_US[t_unit]] + [w / LENGTH_UNITS_NM[w_unit] for w in w_nm]
    lines = ([",".join(names[i] for i in order)]
             + [",".join(repr(float(cols[i][k])) for i in order) for k in range(20)])
    if comments:
        lines.insert(0, "# exported")
        lines.insert(5, "# a note in the middle")
    path = tmp_path / "x.csv"
    path.write_text("\n".join(lines) + "\n")
    t, w = read_trace_csv(path)
    assert np.allclose(t, t_us, rtol=1e-12) and np.allclose(w, w_nm, rtol=1e-12)


@FAST
@given(text=st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=200))
def test_trace_reader_refuses_junk_with_its_own_error(tmp_path, text):
    path = tmp_path / "junk.csv"
    path.write_text(text)
    try:
        t, w = read_trace_csv(path)
    except RunFileError:
        return
    assert len(t) == w.shape[1] and w.shape[0] >= 3


VALUES = st.one_of(st.none(), st.booleans(), st.integers(-10 ** 6, 10 ** 6),
                   st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8),
                   st.lists(st.integers(), max_size=2))
FIELDS = list(SimulationConfig.__dataclass_fields__)


@FAST
@given(values=st.dictionaries(st.sampled_from(FIELDS + ["bogus"]), VALUES, max_size=5))
def test_configs_from_data_are_valid_or_refused_with_a_value_error(values):
    try:
        cfg = SimulationConfig.from_dict(values)
    except ValueError:
        return
    for k, v in values.items():
        got = getattr(cfg, k)
        assert got == v and (not isinstance(got, float) or math.isfinite(got))
