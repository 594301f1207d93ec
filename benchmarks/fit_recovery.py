"""The fit against known truth: traces of the discrete trimer itself (fitting/synthetic.py)
fitted by the paper's windowed procedure and both global fits; the table of
docs/fitting.md ("Recovered against true parameters") and each fit's wall time.

    python benchmarks/fit_recovery.py          # prints the markdown table, one JSON line last
"""
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dynamics.linsolve import backend_name  # noqa: E402

CASES = {
    "plate-like, Floquet start": {},
    "plate-like, one resonator displaced, noise 0.01 nm": {"initial": "single", "noise_nm": 0.01},
    "stronger pump δ = 0.17": {"delta": 0.17},
    "lighter damping ε = 0.007": {"epsilon": 0.007},
}


def main():
    from fitting import fit_traces
    from fitting.synthetic import synthetic_traces, true_alpha_in_r_star_units

    print("| case | parameter | true | windowed (paper) | global, three oscillators | "
          "global, reduced equation |\n|---|---|---|---|---|---|")
    rows = []
    for name, kw in CASES.items():
        traces, truth = synthetic_traces(**kw)
        t0 = time.perf_counter()
        fit = fit_traces(traces)
        wall = time.perf_counter() - t0
        true = {"alpha": true_alpha_in_r_star_units(truth, fit.R_star_nm), "delta": truth["delta"],
                "epsilon": truth["epsilon"]}
        windowed = {"alpha": fit.windowed.alpha, "delta": fit.windowed.delta,
                    "epsilon": fit.windowed.epsilon}
        for p in ("alpha", "delta", "epsilon"):
            cells = [windowed[p], fit.trimer.values[p], fit.reduced.values[p]]
            print(f"| {name} | {p} | {true[p]:.5g} | " + " | ".join(
                f"{v:.5g} ({100 * (v / true[p] - 1):+.2f} %)" for v in cells) + " |")
            rows.append({"case": name, "parameter": p, "true": true[p], "windowed": cells[0],
                         "global": cells[1], "global_reduced": cells[2]})
        rows[-1]["fit_s"] = round(wall, 2)
    print(json.dumps({"benchmark": "fit_recovery", "sparse_solver": backend_name(), "rows": rows}))


if __name__ == "__main__":
    main()
