"""The parametric-instability tongue: where the zero state turns unstable over (detuning,
δ′), for the modal plate model (its linear Floquet multipliers against the a-priori
discrete boundary) and for the discrete trimer; the workflow behind ``chiral-plates
tongue`` (docs/steady.md)."""
from __future__ import annotations

import time

import numpy as np

from dynamics.periodic import monodromy


def _max_multiplier(model) -> float:
    """max |ρ| of the linear model over one pump period 2π/Γ (the zero state's Floquet)."""
    phi = monodromy(model, 0.0, 2 * np.pi / model.gamma, 1e-9)
    return float(np.abs(np.linalg.eigvals(phi)).max())


def zero_state_threshold(model, detuning: float = 1.0, delta_prime_max: float = 0.5,
                         par: dict | None = None) -> dict:
    """The zero state's parametric threshold δ′ at Γ/2ω1 = ``detuning`` (bisection of the
    linear model's max|ρ| = 1 over one pump period; None above ``delta_prime_max``) and
    the discrete model's boundary 2ω√(ε² + Δγ²)/δ_per (averaged theory, a-priori
    parameters of ``model``'s plate and Q)."""
    from scipy.optimize import brentq

    from reduction.parameters import discrete_parameters, pumped_delta_per_delta_prime

    linear = model.with_pump()
    linear.nonlinear = False
    par = discrete_parameters(model.sim) if par is None else par
    w1 = model.sim.omega1
    g = lambda d: np.log(_max_multiplier(  # noqa: E731
        linear.with_pump(delta_prime=d, gamma_rad_per_us=2 * w1 * detuning)))
    threshold = brentq(g, 0.0, delta_prime_max, xtol=1e-6) if g(delta_prime_max) > 0 else None
    per = pumped_delta_per_delta_prime(par)
    om, eps = par["omega"], par["epsilon"]
    return {"threshold_delta_prime": threshold, "epsilon": eps,
            "discrete_threshold_delta_prime": float(2 * om * np.hypot(eps, 2 * om * (detuning - 1))
                                                    / per)}


class ModalTongue:
    """The modal model's side of a tongue: its zero state's threshold (linear Floquet
    multipliers), the a-priori discrete boundary, and its chiral orbits by shooting
    (amplitudes in centroid nm)."""

    def __init__(self, mesh: str, modes: int | None = None, plate: dict | None = None):
        from fem.modal import modal_model
        from fem.steady import rotation_in_modes
        from reduction.parameters import discrete_parameters

        self.base = modal_model(mesh, 0.1, modes, plate=plate)
        self.par = discrete_parameters(self.base.sim)
        self.symmetry = rotation_in_modes(self.base)

    def thresholds(self, detuning: float, delta_prime_max: float) -> tuple:
        """(threshold δ′ or None, the discrete model's boundary) at Γ/2ω1 = ``detuning``."""
        zero = zero_state_threshold(self.base, detuning, delta_prime_max, self.par)
        return zero["threshold_delta_prime"], zero["discrete_threshold_delta_prime"]

    def chiral_orbit(self, detuning: float, delta_prime: float, start=None):
        """(orbit, amplitude at centroid 0 in nm) from ``start``, else the a-priori fixed
        point."""
        from fem.steady import ModalFamily
        from reduction.starts import apriori_chiral_start

        model = self.base.with_pump(delta_prime=delta_prime,
                                    gamma_rad_per_us=2 * self.base.sim.omega1 * detuning)
        z = apriori_chiral_start(model, self.par) if start is None else start
        family = ModalFamily(model, z, symmetry=self.symmetry)
        orbit = family.solve(max_iterations=12)
        return orbit, family.readout(orbit).amplitude_nm[0]


class TrimerTongue:
    """The discrete trimer's side of a tongue: δ at threshold from the Floquet multipliers
    of the full equations, the averaged closed form 2ω√(ε² + Δγ²), its chiral orbits."""

    def __init__(self, params):
        self.params = params

    def _at(self, detuning, delta):
        return self.params.with_(delta=float(delta), gamma=2 * self.params.omega * detuning)

    def thresholds(self, detuning: float, delta_max: float) -> tuple:
        """(threshold δ or None, the averaged closed form) at γ/2ω = ``detuning``."""
        from scipy.optimize import brentq

        from reduced.floquet import floquet

        g = lambda d: floquet(self._at(detuning, d)).max_abs_multiplier - 1  # noqa: E731
        threshold = brentq(g, 0.0, delta_max, xtol=1e-9) if g(delta_max) > 0 else None
        p = self.params
        return threshold, float(2 * p.omega * np.hypot(p.epsilon, 2 * p.omega * (detuning - 1)))

    def chiral_orbit(self, detuning: float, delta: float, start=None):
        """(orbit, amplitude of x_0) from ``start``, else the averaged fixed point."""
        from reduced.steady import TrimerFamily

        family = TrimerFamily(self._at(detuning, delta), guess=start)
        orbit = family.solve()
        return orbit, family.readout(orbit).amplitude[0]


def tongue(side, detunings, delta_primes, progress=None) -> dict:
    """The zero state's stability over (detuning, δ′) for ``side`` (:class:`ModalTongue`
    or :class:`TrimerTongue`): the threshold at each detuning, the discrete model's
    boundary beside it, and the chiral steady amplitude at each grid point inside the
    tongue, down each column from its largest δ′, each point started from the stable one
    above it (else the a-priori start). The stable chiral state is the one a transient
    reaches; an unstable one is kept only where no stable one is found."""
    t_wall = time.perf_counter()
    rows = []
    for det in detunings:
        threshold, discrete = side.thresholds(det, max(delta_primes))
        amps, stable, previous = {}, {}, None
        for d in sorted(delta_primes, reverse=True):
            amps[d] = stable[d] = None
            if threshold is None or d <= threshold * 1.02:
                continue
            for start in ([previous] if previous is not None else []) + [None]:
                try:
                    orbit, amps[d] = side.chiral_orbit(det, d, start)
                except (RuntimeError, ValueError, np.linalg.LinAlgError):
                    continue
                stable[d] = orbit.stable
                if orbit.stable:
                    previous = orbit.z0
                    break
        rows.append({"detuning": float(det), "threshold_delta_prime": threshold,
                     "discrete_threshold_delta_prime": float(discrete),
                     "amplitude_nm": [amps[d] for d in delta_primes],
                     "stable": [stable[d] for d in delta_primes]})
        if progress:
            progress(det, threshold)
    return {"delta_prime": [float(d) for d in delta_primes], "rows": rows,
            "wall_s": time.perf_counter() - t_wall}


def threshold_at(rows: list[dict], detuning: float = 1.0):
    """The threshold δ′ of :func:`tongue`'s ``rows`` at Γ/2ω1 = ``detuning``: the row's own
    where the grid has it, else linear between the two rows around it; None where the
    grid does not reach it or a neighbour has no threshold."""
    d = np.array([r["detuning"] for r in rows])
    t = np.array([np.nan if r["threshold_delta_prime"] is None else r["threshold_delta_prime"]
                  for r in rows], float)
    exact = np.flatnonzero(np.abs(d - detuning) <= 1e-12 * abs(detuning))
    if exact.size:
        value = t[exact[0]]
    elif d.min() < detuning < d.max():
        order = np.argsort(d)
        value = np.interp(detuning, d[order], t[order])
    else:
        return None
    return float(value) if np.isfinite(value) else None
