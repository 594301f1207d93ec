"""One full-trimer trajectory with the paper's read-outs (app:methods)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dynamics.bounds import NotConverged
from dynamics.readouts import classify_end_state, delta_phi_max

from .averaging import fixed_point_amplitude, fixed_point_phase
from .chirality import chirality_parameter, phase_steps
from .ensemble import integrate_ensemble, uniform_times
from .floquet import amplified_mode
from .model import TrimerModel, TrimerParams, chiral_state


@dataclass
class Trajectory:
    """Samples ``y`` (2N, m) at ``t`` (m,) and the steady-state read-outs."""

    params: TrimerParams
    t: np.ndarray
    y: np.ndarray
    window: float

    @property
    def _tail(self):
        sel = self.t >= self.t[-1] - self.window
        return self.t[sel], self.y[:, sel]

    @property
    def steady_amplitude(self) -> np.ndarray:
        """Max of each x_j over the last ``window`` time units (the paper's amplitude)."""
        return self._tail[1][: self.params.n].max(axis=1)

    @property
    def chirality(self) -> float:
        """𝒞 over the final window (app:chirality)."""
        return chirality_parameter(*self._tail, self.params.omega, self.params.n)

    @property
    def delta_phi_max(self) -> float:
        """Δφ_max over the final window."""
        return delta_phi_max(self.chirality)

    @property
    def phase_steps(self) -> np.ndarray:
        """Mean phase steps arg(A_{j+1}/A_j) over the final window (rad)."""
        return phase_steps(*self._tail, self.params.omega, self.params.n)

    @property
    def end_state(self) -> dict:
        """The class of the final state (chiral ccw/cw, non-chiral, decayed, unsettled)."""
        t, y = self._tail
        return classify_end_state(t, y[: self.params.n], self.params.gamma_value / 2, 1.0)

    def summary(self) -> dict:
        """The JSON of ``trimer trajectory`` (no chirality for a state that decayed: its
        phases mean nothing)."""
        r_star = fixed_point_amplitude(self.params)
        end = self.end_state
        phases = end["state"] != "decayed"
        return {
            "steady_amplitude": [float(a) for a in self.steady_amplitude],
            "r_star": None if not np.isfinite(r_star) else r_star,
            "delta_phi_max": self.delta_phi_max if phases else None,
            "chirality": self.chirality if phases else None,
            "phase_steps_rad": [float(p) for p in self.phase_steps] if phases else None,
            "end_state": end,
            "t_end": float(self.t[-1]),
            "params": self.params.to_dict(),
        }


def initial_state(params: TrimerParams, kind: str = "floquet", norm: float = 0.1,
                  rng=None) -> np.ndarray:
    """``floquet``: the amplified Floquet mode; ``random``: a random direction; of norm
    ``norm``; ``chiral``: the chiral state of eq:ansatz at ``norm`` times r*."""
    if kind == "floquet":
        return amplified_mode(params, norm)
    if kind == "random":
        rng = np.random.default_rng(0) if rng is None else rng
        d = rng.standard_normal(2 * params.n)
        return norm * d / np.linalg.norm(d)
    if kind == "chiral":
        r = fixed_point_amplitude(params)
        if not np.isfinite(r):
            raise ValueError("no chiral fixed point at these parameters for the chiral start")
        return chiral_state(norm * r, fixed_point_phase(params), params)
    raise ValueError(f"unknown initial condition '{kind}' (floquet, random or chiral)")


def trajectory(params: TrimerParams, y0=None, t_end: float = 10000.0, dt: float = 0.05,
               window: float = 200.0, rtol: float = 1e-6, atol: float = 1e-9, drives=(),
               thermal_energy: float = 0.0, seed: int = 0,
               steps_per_period: int = 50) -> Trajectory:
    """Integrate the full trimer (eq:trimereomwithalpha) from ``y0`` (default: Floquet, 0.1).

    ``drives`` (:class:`dynamics.drive.Drive`, F cos ωt on oscillator j) are integrated by
    DOP853; at a ``thermal_energy`` k_B T > 0 (the ring's units) the run is a Langevin
    transient (:func:`dynamics.langevin.langevin`, ``steps_per_period`` steps per 2π/ω,
    noise from ``seed``)."""
    if not t_end > 0:
        raise ValueError(f"t_end must be positive, got {t_end}")
    y0 = initial_state(params) if y0 is None else np.asarray(y0, float)
    t = uniform_times(0.0, t_end, dt)
    if drives or thermal_energy > 0:
        return Trajectory(params, t, _driven(params, y0, t, drives, thermal_energy, seed,
                                             steps_per_period, rtol), min(window, t_end))
    res = integrate_ensemble(y0[None], params, (0.0, t_end), t, rtol=rtol, atol=atol)
    if not res.success[0]:
        raise NotConverged(f"integration failed (status {res.status[0]})")
    return Trajectory(params, t, res.y[0], min(window, t_end))


def _driven(params, y0, t, drives, thermal_energy, seed, steps_per_period, rtol):
    """States at ``t`` of the driven or Langevin trimer (:func:`trajectory`)."""
    from scipy.integrate import solve_ivp

    from dynamics.drive import Driven
    from dynamics.langevin import langevin, output_step
    from dynamics.protocol import first_order_rhs

    model = TrimerModel(params)
    driven = Driven(model, drives, model.ports().loads) if drives else model
    if thermal_energy > 0:
        step = output_step(t[1] - t[0], steps_per_period, params.omega)
        unpumped = TrimerModel(params.with_(delta=0.0)).tangent(np.zeros(params.n), 0.0)
        return langevin(driven, y0, t, thermal_energy, step, unpumped, seed)
    sol = solve_ivp(first_order_rhs(driven), (t[0], t[-1]), y0, method="DOP853", t_eval=t,
                    rtol=rtol, atol=rtol * 1e-6)
    if not sol.success:
        raise NotConverged(f"integration failed: {sol.message}")
    return sol.y


def sweep_steady_amplitudes(params_list, t_end: float = 10000.0, window: float = 200.0,
                            dt: float = 0.05, norm: float = 0.1, rtol=1e-6, atol=1e-9):
    """Steady amplitudes (m, N) and Δφ_max (m,) for many parameter sets, each from its Floquet mode."""
    y0 = np.array([amplified_mode(p, norm) for p in params_list])
    t = uniform_times(t_end - window, t_end, dt)
    res = integrate_ensemble(y0, list(params_list), (0.0, t_end), t, rtol=rtol, atol=atol)
    n = params_list[0].n
    amp = res.y[:, :n].max(axis=2)
    dphi = np.array([delta_phi_max(chirality_parameter(t, res.y[i], p.omega, n))
                     for i, p in enumerate(params_list)])
    amp[~res.success] = np.nan
    return amp, dphi
