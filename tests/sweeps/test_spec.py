"""SPEC.toml: expansion order, grids, lists, seeded random samples, one-line errors."""
import pytest

from sweeps import SpecError, load_spec


def write(tmp_path, text):
    p = tmp_path / "spec.toml"
    p.write_text(text)
    return p


def test_grid_list_and_random_expand_in_order(tmp_path):
    spec = load_spec(write(tmp_path, """
kind = "trimer"
[fixed]
epsilon = 0.01
[grid]
k = [0.5, 1.0]
delta = {linspace = [0.1, 0.3, 3]}
[[cases]]
delta = 0.9
[random]
n = 4
seed = 7
alpha = {log = [0.1, 10]}
"""), kinds=["trimer"])
    cases = spec.expand()
    assert len(cases) == 2 * 3 + 1 + 4
    assert cases[0] == {"epsilon": 0.01, "k": 0.5, "delta": 0.1}
    assert cases[1]["delta"] == 0.2 and cases[3]["k"] == 1.0      # last axis fastest
    assert cases[6] == {"epsilon": 0.01, "delta": 0.9}
    alphas = [c["alpha"] for c in cases[7:]]
    assert all(0.1 <= a <= 10 for a in alphas) and len(set(alphas)) == 4
    assert [c["alpha"] for c in load_spec(spec.source).expand()[7:]] == alphas   # seeded


@pytest.mark.parametrize("text, needle", [
    ('kind = "nope"\n[fixed]\nx = 1', "kind must be one of"),
    ('kind = "trimer"\n[grid]\nk = []', "grid axis 'k' is empty"),
    ('kind = "trimer"\n[grid]\nk = {linspace = [1, 2]}', "linspace takes [lo, hi, n]"),
    ('kind = "trimer"\n[grid]\nk = {logspace = [0, 2, 3]}', "logspace needs positive bounds"),
    ('kind = "trimer"\n[random]\nk = [0, 1]', "[random] needs n"),
    ('kind = "trimer"\n[random]\nn = 3\nk = [2, 1]', "must be [lo, hi]"),
    ('kind = "trimer"\nbatch = 0\n[fixed]\nk = 1', "batch must be"),
    ('kind = "trimer"\nbogus = 1', "unknown key(s) bogus"),
    ('kind = "trimer"', "no cases"),
    ('kind = "trimer"\n[grid]\nk = {linspace = [0, 1, 400]}\nd = {linspace = [0, 1, 400]}',
     "exceed"),
    ('kind = "trimer" [', "spec.toml"),
    ('kind = "trimer"\nfixed = 5', "fixed must be a table"),
    ('kind = "trimer"\ngrid = 0.1', "grid must be a table"),
    ('kind = "trimer"\nplot = "xy"\n[fixed]\nk = 1', "plot must be a table"),
])
def test_bad_specs_are_one_line_errors(tmp_path, text, needle):
    with pytest.raises(SpecError) as e:
        load_spec(write(tmp_path, text), kinds=["trimer"])
    assert needle in str(e.value) and "\n" not in str(e.value)
