"""Langevin transients of a model with M = I: thermal force noise consistent with its damping.

    ẍ + C ẋ + f(x, t) = ξ(t),    ⟨ξ(t) ξ(t′)ᵀ⟩ = 2 k_B T C δ(t − t′)

(fluctuation–dissipation: the noise the damping's bath exerts, so that at equilibrium
⟨x xᵀ⟩ = k_B T K⁻¹ and ⟨ẋ ẋᵀ⟩ = k_B T I). The step splits f(x, t) = K0 x + g(x, t) with
K0 a constant linear stiffness (the unpumped plate's): the linear Ornstein–Uhlenbeck part
ż = A z + noise, A = [[0, I], [−K0, −C]], is propagated exactly over a step h, its mean
by e^{Ah} and its noise by a Gaussian of the exact covariance Q_h = ∫₀ʰ e^{As} B Bᵀ e^{Aᵀs} ds
(Van Loan's block exponential); the rest g (pump modulation, nonlinearity, drives) enters
as half-step kicks on either side (Strang splitting). At δ′ = 0 and small amplitudes the
step is exact for any h, so the stiff high modes cost nothing; the splitting error is of
order (h ω)² times g's share of the stiffness.
"""
from __future__ import annotations

import numpy as np
from scipy.linalg import expm

from .protocol import SecondOrderModel, as_dense, identity_mass


def ou_step(stiffness: np.ndarray, damping: np.ndarray, step: float,
            thermal_energy: float) -> tuple[np.ndarray, np.ndarray]:
    """(e^{Ah}, L) of the linear part over one step h: z ← e^{Ah} z + L ξ, ξ standard
    normal, L Lᵀ = Q_h the exact covariance the noise adds over the step."""
    n = stiffness.shape[0]
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-stiffness, -damping]])
    q = np.zeros((2 * n, 2 * n))
    q[n:, n:] = 2 * thermal_energy * damping
    # Van Loan: expm([[−A, Q], [0, Aᵀ]] h) = [[·, e^{−Ah} Q_h], [0, e^{Aᵀh}]]
    big = expm(np.block([[-a, q], [np.zeros_like(a), a.T]]) * step)
    phi = big[2 * n:, 2 * n:].T
    cov = phi @ big[:2 * n, 2 * n:]
    cov = 0.5 * (cov + cov.T)
    w, v = np.linalg.eigh(cov)
    return phi, v * np.sqrt(np.clip(w, 0.0, None))


def output_step(interval: float, steps_per_period: float, omega: float) -> float:
    """The largest step h ≤ 2π/(ω · ``steps_per_period``) that divides the output
    ``interval`` into whole steps (:func:`langevin` samples only between steps)."""
    return interval / np.ceil(interval * steps_per_period * omega / (2 * np.pi))


def langevin(model: SecondOrderModel, z0, t_out, thermal_energy: float, step: float,
             stiffness, seed: int = 0, t0: float | None = None) -> np.ndarray:
    """States (2n, len(t_out)), or (2n, R, len(t_out)) for R runs at once, of a
    Langevin transient sampled at ``t_out``.

    Parameters
    ----------
    model
        The model (M = I), drives included (:class:`dynamics.drive.Driven`).
    z0
        (x, ẋ) at ``t0`` (default ``t_out[0]``): (2n,), or (2n, R) for R independent runs
        (the model's force then takes positions (n, R)).
    thermal_energy
        k_B T in the model's energy unit (0: the deterministic splitting).
    step
        The time step h; ``t_out``'s spacing must be a whole number of steps.
    stiffness
        K0, the constant part of the stiffness propagated exactly.
    seed
        The noise's seed: a run repeats bit for bit.
    """
    if not identity_mass(model):
        raise ValueError("the Langevin integrator needs a model with identity mass")
    if not (step > 0 and np.isfinite(step)):
        raise ValueError(f"the step must be positive, got {step}")
    t_out = np.asarray(t_out, float)
    t = float(t_out[0] if t0 is None else t0)
    k0, n = as_dense(stiffness), model.mass.shape[0]
    phi, chol = ou_step(k0, as_dense(model.damping), step, thermal_energy)
    rng = np.random.default_rng(seed)
    z = np.array(z0, float)

    def perturbation(x, t):
        return model.force(x, t) - k0 @ x

    out = np.empty(z.shape + (len(t_out),))
    g = perturbation(z[:n], t)
    for i, t_next in enumerate(t_out):
        steps = int(round((t_next - t) / step))
        if steps < 0 or abs(t + steps * step - t_next) > 1e-6 * step:
            raise ValueError("the output times must be increasing whole numbers of steps "
                             "from the start")
        noise = rng.standard_normal((steps,) + z.shape) if thermal_energy > 0 else None
        for s in range(steps):
            z[n:] -= 0.5 * step * g
            z = phi @ z
            if noise is not None:
                z += chol @ noise[s]
            t += step
            g = perturbation(z[:n], t)
            z[n:] -= 0.5 * step * g
        t = t_next          # no drift of t over many steps
        out[..., i] = z
    return out
