"""Two-parameter maps: the labels carried along the curves (synthetic branches with a
loop and a cusp), and ``chiral-plates map`` on the ring, against the threshold's closed
form and its own sample transients."""
import json

import numpy as np
import pytest

from studies.maps import StateMap, curve_at, stretches


def _rows(xs, stable):
    return [{"parameter": x, "stable": s} for x, s in zip(xs, stable)]


def _loop_map():
    """A chiral branch born at x = 0.1 that is stable to an upper fold at 0.5, unstable
    back to a lower fold at 0.3, then stable to the edge; the folds meet at y = 2 (a cusp:
    both fold curves end there), the threshold is x = 0.1 at every y."""
    xs = [0.1, 0.2, 0.4, 0.5, 0.45, 0.35, 0.3, 0.4, 0.6, 1.0]
    rows = _rows(xs, [True, True, True, True, False, False, True, True, True, True])
    m = StateMap(None, "q-factor", (0.0, 1.0), (0.0, 3.0))
    m.curves = {"threshold": {"points": [[0.1, 0.0], [0.1, 3.0]]},
                "loop_upper_fold": {"points": [[0.5, 0.0], [0.4, 2.0]]},
                "loop_lower_fold": {"points": [[0.3, 0.0], [0.4, 2.0]]}}
    m.stretches = {"chiral": stretches(rows, {0: "threshold", 3: "loop_upper_fold",
                                              6: "loop_lower_fold"})}
    return m


def test_the_labels_follow_the_curves_and_the_loop_closes_at_its_cusp():
    m = _loop_map()
    assert [(s["from"], s["to"]) for s in m.stretches["chiral"]] == \
        [("threshold", "loop_upper_fold"), ("loop_lower_fold", None)]
    assert m.label(0.05, 0.0) == ("zero",)
    assert m.label(0.2, 0.0) == ("chiral",)
    assert m.label(0.4, 0.0) == ("chiral", "chiral loop")
    assert m.label(0.8, 0.0) == ("chiral loop",)
    assert m.label(0.36, 1.0) == ("chiral", "chiral loop")      # folds at 0.45 and 0.35
    assert m.label(0.8, 2.5) == ("chiral",)          # past the cusp: one stable branch
    assert m.label(0.2, 2.5) == ("chiral",)


def test_a_curve_that_leaves_the_map_puts_its_stretch_at_the_edge():
    assert curve_at([[0.5, 0.0], [0.99995, 1.0]], 2.0, (0.0, 1.0)) == 1.0
    assert np.isnan(curve_at([[0.5, 0.0], [0.6, 1.0]], 2.0, (0.0, 1.0)))
    assert curve_at([[0.5, 0.0], [0.6, 1.0]], 0.5, (0.0, 1.0)) == pytest.approx(0.55)
    rows = _rows([0.2, 0.3, 0.4], [True, False, True])      # a stability change, no fold
    assert stretches(rows, {})[0]["to"] == {"bifurcation": 0.2}


@pytest.mark.slow
def test_the_ring_map_over_the_detuning_has_the_tongue_and_the_bistable_wedge(tmp_path, cli_here):
    """The ring (ε = 0.01, ω = 2) over (δ, γ/2ω): the threshold curve is the tongue's
    averaged closed form 2ω√(ε² + (2ω(d − 1))²), the subcritical branch above resonance
    folds at δ = 2ωε = 0.04 (averaged theory: independent of d), between the two the
    zero and the chiral state are both stable, and every settled sample transient ends
    in a state of its region."""
    r = cli_here("map", "--model", "trimer", "--y", "detuning", "--x-range", "0.02", "0.3",
                 "--y-range", "0.99", "1.01", "-o", tmp_path / "m", "--json", "--workers", "2")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    xs, ds = np.array(out["threshold"]).T
    assert np.allclose(xs, 4 * np.hypot(0.01, 4 * (ds - 1)), rtol=2e-2)
    fx, fd = np.array(out["chiral_fold_1"]).T
    assert np.allclose(fx, 0.04, rtol=2e-2) and fd.min() > 0.999 and fd.max() >= 1.01 - 1e-9
    labels = {r["label"] for r in out["regions"]}
    assert {"chiral", "chiral + zero", "zero"} <= labels
    assert out["samples_disagree"] == 0 and out["samples_agree"] >= 12
    assert json.loads((tmp_path / "m.json").read_text())["threshold"] == out["threshold"]
    assert (tmp_path / "m.png").stat().st_size > 10_000
    assert (tmp_path / "m.csv").read_text().startswith("curve,delta_prime,detuning")
