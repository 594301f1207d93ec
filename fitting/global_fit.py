"""Global least-squares fits of the discrete model to the whole record.

``fit_trimer`` integrates the three coupled oscillators themselves
(eq:trimereomwithalpha, the k of ω, γ = 2ω) from the state measured at the start of
the record and compares each oscillator's envelope with the data's, processed
identically (peaks of the samples, linear interpolation), so sampling and
peak-picking biases cancel. Free: α, δ, ε and a scale s of the initial state (the
amplified component of a start-up transient is not exactly the measured state).

``fit_extended`` does the same with the extended model (reduced/extended.py): the
trimer's α, δ, ε with the plate's A1 singlets a priori, read at the centroids.

``fit_reduced`` does the same with the single reduced equation (eq:reducedeom) against
the filtered amplitude trace: the paper's model, reported beside it; it misses by a
few per cent because the reduced equation is not the three-oscillator dynamics.

Uncertainties: the standard errors from the Jacobian at the optimum,
cov = s² (JᵀJ)⁻¹ with s² the residual variance.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from reduced.averaging import integrate_reduced
from reduced.ensemble import integrate_ensemble
from reduced.model import TrimerParams

from .envelope import envelopes_at, oscillator_peaks, oscillator_windows
from .traces import TraceError

NAMES = ("alpha", "delta", "epsilon", "log_scale")
MAX_EVALUATIONS = 400     # of the model, per global fit (a fit takes ~60)
RING_RTOL, RING_ATOL = 1e-11, 1e-14
"""The ring's integration tolerances inside a fit. The residual must be smooth far below
the parameters' standard errors, or the finite-difference Jacobian is wrong and the trust
region collapses short of the optimum, where the traces' last digits (the thread count
of the run that made them) decide the answer: at the paper's rtol 1e-6 the step choices
put steps of ~1e-6 into the residual. The model's peaks are read in the data's windows
(``envelopes_at``) for the same reason."""
RING_DIFF_STEP = 1e-5     # relative; √ of the residual's noise (~1e-10 with RK45 at rtol 1e-9)
RING_METHOD = "DOP853"
"""The ring's integrator inside a fit (reduced/dop853.py). At RING_RTOL it takes 1.6
(trimer) to 2.1 (extended model) times fewer evaluations than RK45 at rtol 1e-9 and the
fit ends within 1.5e-8 of RK45's; at rtol 1e-10 or 3e-11 its fits stopped 2e-7 short of
the optimum (on reproduce --quick's δ′ = 0.1 run), hence the tighter tolerance."""


@dataclass(frozen=True)
class GlobalFit:
    """Values, standard errors and residual of one global fit."""

    model: str
    values: dict
    stderr: dict
    rms_residual: float
    evaluations: int

    def to_dict(self) -> dict:
        """α, δ, ε with standard errors, and the fit's model, scale and residual."""
        out = {k: {"value": self.values[k], "stderr": self.stderr[k]}
               for k in ("alpha", "delta", "epsilon")}
        out.update(model=self.model, rms_residual=self.rms_residual, evaluations=self.evaluations)
        if "log_scale" in self.values:
            out["initial_scale"] = float(np.exp(self.values["log_scale"]))
        return out


def initial_state(tau: np.ndarray, x: np.ndarray, periods: float = 2.0) -> np.ndarray:
    """(x_j(0), ẋ_j(0)): ẋ from a quintic interpolating spline through the first periods."""
    from scipy.interpolate import make_interp_spline

    sel = tau <= tau[0] + periods * 2 * np.pi
    if sel.sum() < 12:
        raise TraceError("too few samples per period to estimate the initial velocity")
    v = [make_interp_spline(tau[sel], xj[sel], k=5).derivative()(tau[0]) for xj in x]
    return np.concatenate([x[:, 0], v])


def _stats(res, names):
    dof = max(res.fun.size - len(names), 1)
    s2 = 2 * res.cost / dof
    try:
        cov = np.linalg.inv(res.jac.T @ res.jac) * s2
        err = np.sqrt(np.maximum(np.diag(cov), 0))
    except np.linalg.LinAlgError:
        err = np.full(len(names), np.nan)
    return ({n: float(v) for n, v in zip(names, res.x)},
            {n: float(e) for n, e in zip(names, err)}, float(np.sqrt(2 * res.cost / res.fun.size)))


STEADY_DIGITS = 1e-9
"""A fit ends when two iterations in a row change α, δ and ε by less than this, relative
(far inside any standard error of a plate's traces, ≥ 1e-5 relative), or by the usual
ftol/xtol tests. Traces without noise (synthetic) reach the residual's noise floor in a
few iterations, where ftol and xtol never hold: there the fit would run to its cap."""


RESTARTS = 1
"""Each fit is solved again from where least_squares stopped, once. Its trust region
can shrink onto a spot the cost's finite differences cannot leave: two δ′ = 0.1 traces of
reproduce --quick 3.5e-10 nm apart (round-off of the modal operators) gave fits 0.003σ
apart (α 1.6e-7 relative) with costs 0.5 % apart; restarted once they agree to 2.7e-9
(α 1e-9), at +23 % and +49 % evaluations."""


def _settled(rtol: float):
    """A least_squares callback that stops once α, δ, ε (the first three unknowns) settle."""
    state = {"x": None, "quiet": 0}

    def callback(intermediate_result):
        x = np.asarray(intermediate_result.x[:3], float)
        prev, state["x"] = state["x"], x.copy()
        if prev is not None:
            quiet = np.all(np.abs(x - prev) <= rtol * np.abs(prev))
            state["quiet"] = state["quiet"] + 1 if quiet else 0
        if state["quiet"] >= 2:
            raise StopIteration          # how least_squares is told to stop
    return callback


def _least_squares(residual, start: dict, diff_step: float, model: str, count,
                   extra: int = 0, names=NAMES, batch=None) -> GlobalFit:
    """Bounded least squares over (α, δ, ε, …) from the windowed values; ``extra``
    nuisance parameters (unbounded, starting at 0, of order 1e-2) follow α, δ, ε.
    ``batch(thetas)``, where given, evaluates the residuals of the finite-difference
    Jacobian's columns in one call (least_squares' ``workers``, a map over them)."""
    lo = np.array([1e-6, 1e-6, 0.0] + [-np.inf] * extra)
    hi = np.full(3 + extra, np.inf)
    x0 = np.concatenate([np.clip([start["alpha"], start["delta"], start["epsilon"]], 2e-6, None),
                         np.zeros(extra)])
    scale = np.concatenate([np.abs(x0[:3]) + [0, 0, 1e-3], np.full(extra, 1e-2)])

    def solve(x):
        return least_squares(residual, x, bounds=(lo, hi), x_scale=scale, diff_step=diff_step,
                             xtol=1e-10, ftol=1e-10, max_nfev=MAX_EVALUATIONS,
                             callback=_settled(STEADY_DIGITS),
                             workers=None if batch is None else (lambda _, xs: batch(list(xs))))
    res = solve(x0)
    for _ in range(RESTARTS):      # again from where it stopped, with a fresh trust region
        again = solve(res.x)
        if again.cost >= res.cost:
            break
        res = again
    values, err, rms = _stats(res, names)
    return GlobalFit(model, values, err, rms, count[0])


def fit_trimer(tau, x, omega: float, start: dict, grid) -> GlobalFit:
    """Fit (α, δ, ε, log s) of the full trimer to the per-oscillator envelopes.

    ``tau`` (m,) dimensionless sample times starting at 0, ``x`` (N, m) in R* units;
    the data's own refined maxima between ``grid[0]`` and ``grid[-1]`` are compared with
    the model's envelope at the same times: one residual per measured peak, so the
    residuals are independent and the standard errors scale with the noise.
    """
    def model(alpha, delta, eps):
        return TrimerParams.from_omega(omega, epsilon=eps, delta=delta, alpha=alpha, n=len(x))

    return _fit_ring(tau, x, omega, start, grid, model,
                     "trimer (eq:trimereomwithalpha), per-oscillator envelopes")


def fit_extended(tau, x, omega: float, start: dict, grid, singlets, delta_prime: float
                 ) -> GlobalFit:
    """:func:`fit_trimer` for the extended model (reduced/extended.py): the trimer's α, δ,
    ε fitted with the A1 ``singlets`` (lengths in R*) a priori, the run's ``delta_prime``
    setting their pump coupling, the singlets starting at rest, and the model read at
    the centroids as the plate is, x_j + Σ w_z z (so its 3ω content enters the peaks)."""
    from reduced.extended import ExtendedParams

    def model(alpha, delta, eps):
        trimer = TrimerParams.from_omega(omega, epsilon=eps, delta=delta, alpha=alpha, n=len(x))
        return ExtendedParams(trimer, tuple(singlets), delta_prime)

    return _fit_ring(tau, x, omega, start, grid, model,
                     "extended trimer (reduced/extended.py), centroid envelopes")


def _fit_ring(tau, x, omega, start, grid, model, name) -> GlobalFit:
    """The global fit of :func:`fit_trimer` for any ``model(α, δ, ε)`` the ensemble
    integrator takes: extra coordinates start at rest, ``centroid_readout`` (where the
    parameters have one) maps the state to the measured traces."""
    if not omega >= 1:
        raise TraceError(f"ω = ω1/ω0 = {omega:.6g} < 1: not a trimer spectrum")
    windows = oscillator_windows(tau, x)
    peaks = oscillator_peaks(tau, x, grid[0], grid[-1], windows)
    times, data = [tp for tp, _ in peaks], np.concatenate([xp for _, xp in peaks])
    n = len(x)
    y_est = initial_state(tau, x)
    # the initial state is fitted too, y0 = y_est + s ⊙ p, s the size of its positions and
    # of its velocities (a noisy first sample would otherwise bias every parameter)
    s = np.repeat([np.abs(y_est[:n]).max(), np.abs(y_est[n:]).max()], n) + 1e-300
    extra = getattr(model(start["alpha"], start["delta"], start["epsilon"]), "dof", n) - n
    rest = np.zeros(extra)
    count = [0]
    max_steps = int(200 * (1 + extra) * tau[-1]) + 10_000   # ~1250 steps a period: a bound

    def residuals(thetas):
        # one ensemble call for all of them: each trajectory is integrated on its own,
        # so a batch gives each the numbers it gets alone, and its threads share the work
        count[0] += len(thetas)
        ps = [model(*theta[:3]) for theta in thetas]
        y0 = np.array([np.concatenate([y[:n], rest, y[n:], rest])
                       for y in (y_est + s * theta[3:] for theta in thetas)])
        res = integrate_ensemble(y0, ps, (0.0, tau[-1]), tau, rtol=RING_RTOL,
                                 atol=RING_ATOL, max_steps=max_steps, method=RING_METHOD)
        out = []
        for i, p in enumerate(ps):
            if not res.success[i]:
                out.append(np.full(data.size, 1e3))
                continue
            readout = getattr(p, "centroid_readout", None)
            w = readout(res.y[i]) if readout else res.y[i][:n]
            out.append(envelopes_at(tau, w, times, windows) - data)
        return out

    names = NAMES[:3] + tuple(f"initial_{k}" for k in range(2 * n))
    return _least_squares(lambda theta: residuals([theta])[0], start, RING_DIFF_STEP, name,
                          count, extra=2 * n, names=names, batch=residuals)


def fit_reduced(tau, x, omega: float, start: dict, grid, env) -> GlobalFit:
    """Fit (α, δ, ε, log s) of the reduced equation |2A| to the amplitude trace ``env``."""
    y0 = initial_state(tau, x)
    a0 = 0.5 * (y0[0] - 1j * y0[len(x)] / omega)
    count = [0]

    def residual(theta):
        count[0] += 1
        alpha, delta, eps, log_s = theta
        p = TrimerParams.from_omega(omega, epsilon=eps, delta=delta, alpha=alpha, n=len(x))
        amp = 2 * np.abs(integrate_reduced(p, a0 * np.exp(log_s), np.concatenate([[0.0], grid])))
        return amp[1:] - env

    return _least_squares(residual, start, 1e-5,
                          "reduced equation (eq:reducedeom), amplitude trace", count, extra=1)
