"""Pictures of sweep tables (``[plot] kind = …`` in SPEC.toml; ``chiral-plates sweep-plot``).

* ``basin``: which starts reach the chiral state, per δ′: start rotation within the
  degenerate pair × initial amplitude, one marker per start family, coloured by the
  end state (ccw, cw, non-chiral, decayed); the fractions in the titles and returned.
* ``amplitude``: transients' steady amplitude against δ′, over the continuation curve
  (``curve`` = a CURVE.csv of ``chiral-plates continuation``) and the paper's rule from
  the δ′ = ``fit_delta_prime`` case's own fit (and, with ``extended = true``, the
  extended discrete model's prediction from the same fit).
* ``threshold``: the modal threshold δ′ against Q next to the discrete model's.
* ``basin-radius``: p_basin against ``x`` (k by default), like Fig. basin_radius.
* ``xy``: column ``y`` against column ``x`` (``color``: one line per value).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from sweeps.table import read_table

from .figures.common import pyplot, save

STATE_COLOURS = {"chiral ccw": "tab:red", "chiral cw": "tab:blue", "non-chiral": "tab:green",
                 "decayed": "0.6", "unsettled": "tab:orange", "error": "k"}
FAMILY_MARKERS = {"mode1": "o", "mode2": "s", "mode0": "^", "random": "x", "ccw": "D", "cw": "v"}


def _num(rows, col):
    return np.array([float(r[col]) if r.get(col, "") != "" else np.nan for r in rows])


def _state(r) -> str:
    if r.get("status") == "error":
        return "error"
    s = r.get("end_state", "")
    return f"chiral {r.get('direction')}" if s == "chiral" else s


def _family(initial: str) -> str:
    return "random" if initial.startswith("random") else initial


FAMILY_X = {"mode0": 220.0, "random": 240.0}
"""Where the starts that have no rotation sit on the basin map's x axis."""


def _x_of(r) -> float:
    fam = _family(r.get("initial", "mode1"))
    if fam == "random":                   # one column per seed
        return FAMILY_X["random"] + 10 * int(r["initial"][6:])
    return FAMILY_X.get(fam, float(r.get("initial_rotation_deg") or 0.0))


def basin(rows, ax_of, plot) -> dict:
    """The basin map; returns the fraction of each end state per δ′."""
    fractions = {}
    dps = sorted({float(r["delta_prime"]) for r in rows})
    for ax, dp in zip(ax_of(len(dps)), dps):
        sub = [r for r in rows if float(r["delta_prime"]) == dp]
        states = [_state(r) for r in sub]
        fr = {s: states.count(s) / len(states) for s in sorted(set(states))}
        fractions[f"{dp:g}"] = fr
        for r, s in zip(sub, states):
            ax.scatter(_x_of(r), float(r["initial_amplitude_nm"]), c=STATE_COLOURS.get(s, "k"),
                       marker=FAMILY_MARKERS.get(_family(r.get("initial", "mode1")), "o"), s=40)
        ax.set_yscale("log")
        ticks = [0, 45, 90, 135, 180]
        ax.set_xticks(ticks + [FAMILY_X["mode0"], FAMILY_X["random"] + 15],
                      [str(t) for t in ticks] + ["mode 0", "random"])
        ax.axvline(200, color="0.8", lw=0.8)
        ax.set_xlabel("rotation of the start within the degenerate pair (°) | other starts")
        ax.set_ylabel("initial amplitude (nm)")
        ax.set_title(f"δ′ = {dp:g}: " + ", ".join(f"{s} {100 * f:.0f} %" for s, f in fr.items()),
                     fontsize=9)
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], ls="", marker="o", color=c, label=s)
               for s, c in STATE_COLOURS.items()]
    handles += [Line2D([], [], ls="", marker=m, color="k", label=f"start {f}")
                for f, m in FAMILY_MARKERS.items()
                if any(_family(r.get("initial", "mode1")) == f for r in rows)]
    ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1))
    return {"fractions": fractions}


BASIN_FAMILIES = {
    "mode-1 rotations": lambda r, small: _family(r.get("initial", "mode1")) == "mode1"
    and float(r.get("initial_amplitude_nm") or 0.005) == small,
    "mode-1 amplitudes": lambda r, small: _family(r.get("initial", "mode1")) == "mode1"
    and float(r.get("initial_rotation_deg") or 0.0) == 0.0,
    "random fields": lambda r, small: _family(r.get("initial", "mode1")) == "random",
    "all starts": lambda r, small: True}
"""The start families of a basin fraction: mode 1 rotated in its pair at the smallest
amplitude, mode 1 unrotated at every amplitude, the seeded random fields, all of them."""


def basin_fraction(rows, ax_of, plot) -> dict:
    """The fraction of each start family's runs that end chiral against a case field
    (``x``, default ``q_factor``); returns those fractions per x."""
    ax = ax_of(1)[0]
    col = plot.get("x", "q_factor")
    xs = sorted({float(r[col]) for r in rows})
    small = min(float(r.get("initial_amplitude_nm") or 0.005) for r in rows)
    out = {}
    for (name, member), marker in zip(BASIN_FAMILIES.items(), "osx*"):
        fr = []
        for x in xs:
            sub = [r for r in rows if float(r[col]) == x and member(r, small)]
            fr.append(sum(r.get("end_state") == "chiral" for r in sub) / len(sub) if sub
                      else np.nan)
        out[name] = {f"{x:g}": f for x, f in zip(xs, fr)}
        ax.plot(xs, fr, marker=marker, lw=2.2 if name == "all starts" else 1.2,
                color="k" if name == "all starts" else None, label=name)
    ax.set_xlabel({"q_factor": "Q"}.get(col, col))
    ax.set_ylabel("fraction of starts that end chiral")
    ax.set_ylim(-0.03, 1.03)
    ax.legend(fontsize=8)
    return {"fractions": out}


def amplitude(rows, ax_of, plot) -> dict:
    """Transient end states over the continuation curve and the paper's rule."""
    ax = ax_of(1)[0]
    dp = _num(rows, "delta_prime")
    amp = np.nanmean(np.column_stack([_num(rows, f"steady_amplitude_nm_{j}") for j in range(3)]), 1)
    chiral = np.array([r.get("end_state") == "chiral" for r in rows])
    if plot.get("curve"):
        curve = read_table(plot["curve"])
        for branch, colour in (("chiral", "tab:red"), ("non-chiral", "tab:blue")):
            c = [r for r in curve if r["branch"] == branch]
            p, a = _num(c, "parameter"), _num(c, "amplitude_0")
            st = np.array([r["stable"] == "True" for r in c])
            ax.plot(p, np.where(st, a, np.nan), "-", color=colour, lw=1.2, label=f"{branch}: stable")
            ax.plot(p, np.where(~st, a, np.nan), "--", color=colour, lw=0.8,
                    label=f"{branch}: unstable")
    ax.plot(dp[chiral], amp[chiral], "ko", ms=5, label="transients: chiral end state")
    ax.plot(dp[~chiral], amp[~chiral], "kx", ms=6, label="transients: other end state")
    out = {}
    d0 = plot.get("fit_delta_prime")
    if d0 is not None:
        grid, rule, ext = _predictions(rows, float(d0), bool(plot.get("extended")))
        ax.plot(grid, rule, "k-.", lw=1.2, label=f"the paper's rule from the δ′ = {d0:g} fit")
        out["paper_rule_nm"] = _by_grid(grid, rule)
        if ext is not None:
            ax.plot(grid, ext, "m-", lw=1.2, label=f"extended model from the δ′ = {d0:g} fit")
            out["extended_nm"] = _by_grid(grid, ext)
    ax.set_xlabel("δ′")
    ax.set_ylabel("steady amplitude (nm)")
    ax.legend(fontsize=7)
    return out


def _by_grid(grid, values) -> dict:
    """δ′ → value for the JSON summary; null where a predictor has no answer (below the
    threshold, or past the fold its branch ends at)."""
    return {f"{g:.4g}": (float(v) if np.isfinite(v) else None) for g, v in zip(grid, values)}


def _predictions(rows, d0: float, extended: bool):
    """eq:newFEMfp (and the extended model) from the fit of the case run at δ′ = d0 (its
    own run files), at every δ′ of the table."""
    from reduction.parameters import run_internal_resonance
    from fitting import fit_traces, load_traces, predict_steady_amplitude
    from fitting.predict import fit_parameters

    from reduction.prediction import extended_prediction

    row = next(r for r in rows if float(r["delta_prime"]) == d0 and r.get("end_state") == "chiral")
    prefix = Path(row["folder"]) / "run"
    traces = load_traces(prefix)
    found = run_internal_resonance(prefix) if extended else None
    entries = found["internal_resonance"] if found else []
    fit = fit_traces(traces, internal_resonance=entries, delta_prime=d0).to_dict()
    params = fit_parameters(fit)
    grid = np.unique(_num(rows, "delta_prime"))
    rule, ext = [], []
    for d in grid:
        try:
            rule.append(predict_steady_amplitude(fit["R_star_nm"], params, {"delta": d / d0})["R_star_nm"])
        except ValueError:          # below the threshold: no steady state
            rule.append(np.nan)
        if extended:
            try:
                ext.append(extended_prediction({**fit, "extended": found}, d / d0)["R_star_nm"])
            except (ValueError, RuntimeError):    # below threshold, or no orbit near there
                ext.append(np.nan)
    return grid, np.array(rule), (np.array(ext) if extended else None)


def threshold(rows, ax_of, plot) -> dict:
    """Threshold δ′ against Q: the modal model's and the discrete model's."""
    ax = ax_of(1)[0]
    q = _num(rows, "q_factor")
    order = np.argsort(q)
    ax.plot(q[order], _num(rows, "threshold_delta_prime")[order], "o-", label="modal: linear Floquet")
    ax.plot(q[order], _num(rows, "discrete_threshold_delta_prime")[order], "r--",
            label="discrete model: δ > 2ωε (a-priori parameters)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("Q")
    ax.set_ylabel("threshold δ′")
    ax.legend(fontsize=8)
    return {}


def basin_radius(rows, ax_of, plot) -> dict:
    """p_basin against a parameter (k by default)."""
    ax = ax_of(1)[0]
    x = plot.get("x", "k")
    v = _num(rows, x)
    order = np.argsort(v)
    ax.plot(v[order], _num(rows, "p_basin")[order], "o-", color="tab:blue")
    ax.set_xlabel(x)
    ax.set_ylabel("p_basin")
    return {}


def xy(rows, ax_of, plot) -> dict:
    """Column ``y`` against column ``x``, one line per value of ``color``."""
    ax = ax_of(1)[0]
    groups = sorted({r.get(plot["color"], "") for r in rows}) if plot.get("color") else [None]
    for g in groups:
        sub = [r for r in rows if g is None or r.get(plot["color"], "") == g]
        x, y = _num(sub, plot["x"]), _num(sub, plot["y"])
        o = np.argsort(x)
        ax.plot(x[o], y[o], "o-", label=None if g is None else f"{plot['color']} = {g}")
    ax.set_xlabel(plot["x"])
    ax.set_ylabel(plot["y"])
    if plot.get("color"):
        ax.legend(fontsize=8)
    return {}


KINDS = {"basin": basin, "basin-fraction": basin_fraction, "amplitude": amplitude,
         "threshold": threshold, "basin-radius": basin_radius, "xy": xy}
KEYS = {"basin": (), "basin-fraction": ("x",),
        "amplitude": ("curve", "fit_delta_prime", "extended"), "threshold": (),
        "basin-radius": ("x",), "xy": ("x", "y", "color")}
"""The keys each kind reads besides ``kind`` and ``title``."""


TABLE_COLUMNS = ("case", "key", "status", "folder", "error")
"""The columns the sweep itself adds to each row (sweeps/run.py)."""


def _check_columns(plot: dict, cases: list[dict], results) -> None:
    """x, y and color name a case field, a table column or one of ``results`` (as it is,
    or flattened: ``steady_amplitude_0``, ``end_state_state``)."""
    fields = set(TABLE_COLUMNS).union(*(c.keys() for c in cases))
    for axis in ("x", "y", "color"):
        name = plot.get(axis)
        if name is None or name in fields or any(
                name == r or name.startswith(f"{r}_") for r in results):
            continue
        raise ValueError(f"[plot] {axis} = {name!r} names no column this sweep writes "
                         f"(its fields: {', '.join(sorted(fields))}; its results: "
                         f"{', '.join(results)})")


def check_plot(plot: dict, cases: list[dict], results=None) -> None:
    """A ``[plot]`` section a sweep of ``cases`` can draw, or ValueError naming what is
    wrong: checked before the sweep runs, ``results`` the names its kind's runner
    returns (``studies.sweepcases.RESULTS``; None: the columns are not checked here,
    :func:`plot_table` checks them on the table)."""
    kind = plot.get("kind")
    if kind not in KINDS:
        raise ValueError(f"[plot] kind must be one of {', '.join(KINDS)}, got {kind!r}")
    unknown = sorted(set(plot) - {"kind", "title", *KEYS[kind]})
    if unknown:
        raise ValueError(f"[plot] kind = {kind!r} reads no {', '.join(unknown)} "
                         f"(it reads {', '.join(('title',) + KEYS[kind])})")
    if kind == "xy" and not {"x", "y"} <= set(plot):
        raise ValueError("[plot] kind = 'xy' needs x and y (column names)")
    for key in ("x", "y", "color", "title", "curve"):
        if key in plot and not (isinstance(plot[key], str) and plot[key].strip()):
            raise ValueError(f"[plot] {key} must be a non-empty string")
    if "extended" in plot and not isinstance(plot["extended"], bool):
        raise ValueError("[plot] extended must be true or false")
    if "curve" in plot and not Path(plot["curve"]).is_file():
        raise ValueError(f"[plot] curve = {plot['curve']!r}: no such file (a CURVE.csv of "
                         "chiral-plates continuation)")
    if "fit_delta_prime" in plot:
        d0 = plot["fit_delta_prime"]
        if not any(isinstance(d0, (int, float)) and not isinstance(d0, bool)
                   and c.get("delta_prime") == d0 for c in cases):
            raise ValueError(f"[plot] fit_delta_prime = {d0!r} is the δ′ of no case")
    if results is not None:
        _check_columns(plot, cases, results)


def plot_table(rows: list[dict], plot: dict, path) -> dict:
    """Draw ``rows`` (table.csv rows) as ``plot['kind']`` into the PNG ``path``; returns
    the numbers the picture shows (e.g. the basin fractions)."""
    kind = plot.get("kind")
    if kind not in KINDS:
        raise ValueError(f"[plot] kind must be one of {', '.join(KINDS)}, got {kind!r}")
    ok = [r for r in rows if r.get("status") != "error"] if kind != "basin" else rows
    if not ok:
        raise ValueError("the table has no finished case to plot")
    for axis in ("x", "y", "color"):      # a column the picture needs and the table lacks
        if axis in plot and plot[axis] not in ok[0]:
            raise ValueError(f"[plot] {axis} = {plot[axis]!r} names no column of the table "
                             f"(columns: {', '.join(sorted(ok[0]))})")
    plt = pyplot()
    fig = plt.figure(figsize=(11 if kind == "basin" else 8, 5))

    def ax_of(n):
        return [fig.add_subplot(1, n, i + 1) for i in range(n)]
    summary = KINDS[kind](ok, ax_of, plot)
    if plot.get("title"):
        fig.suptitle(plot["title"], fontsize=10)
    fig.tight_layout()
    save(fig, path)
    return summary
