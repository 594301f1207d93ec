"""What the two compiled ensemble kernels (RK45 in reduced/ensemble.py, DOP853 in
reduced/dop853.py) share: the ring's equation of motion, eq:trimereomwithalpha for each
oscillator (the one home of its arithmetic is :func:`reduced.model.oscillator_acceleration`)
with the A1 singlets of the extended model (reduced/extended.py); scipy's initial-step
rule and step-size controller; the exit statuses."""
import numpy as np
from numba import njit

from .model import oscillator_acceleration

SUCCESS, TOO_SMALL_STEP, NOT_FINITE, MAX_STEPS = 0, 1, 2, 3   # a kernel's exit status

acceleration = njit(cache=True)(oscillator_acceleration)   # the one equation of motion


@njit(cache=True, fastmath=False)
def ring_rhs(t, y, p, n, out):
    """dy/dt into ``out`` at time ``t``: ``y`` = (x_0 … x_{n−1}, z_0 … z_{m−1}, their
    velocities), ``p`` the row of ``as_array`` (TrimerParams or ExtendedParams)."""
    # y = (x_0 … x_{n−1}, z_0 … z_{m−1}, their velocities); p = (ε, δ, k, γ, α) and six
    # numbers per singlet z_s of reduced/extended.py: Ω², ε_z, g, h, δ′C_own, δ′C_nb
    eps, dlt, k, gam, alp = p[0], p[1], p[2], p[3], p[4]
    m = (p.size - 5) // 6
    dof = n + m
    for j in range(n):
        out[j] = y[dof + j]
        out[dof + j] = acceleration(t, 2 * np.pi * j / n, y[j], y[dof + j], y[(j + 1) % n],
                                     y[(j + n - 1) % n], eps, dlt, k, gam, alp)
    if m == 0:
        return
    sum_c, sum_x, sum_x2, sum_x3, cx = 0.0, 0.0, 0.0, 0.0, 0.0    # cx = Σ_j c_j x_j
    for j in range(n):
        cj = np.cos(gam * t + 2 * np.pi * j / n)
        sum_c += cj
        sum_x += y[j]
        sum_x2 += y[j] * y[j]
        sum_x3 += y[j] * y[j] * y[j]
        cx += cj * y[j]
    for j in range(n):
        cj = np.cos(gam * t + 2 * np.pi * j / n)
        for s in range(m):
            g, h, c_own, c_nb = p[7 + 6 * s], p[8 + 6 * s], p[9 + 6 * s], p[10 + 6 * s]
            z = y[n + s]
            out[dof + j] -= (4 * g * z * y[j] * y[j] + (2 / 3) * h * z * z * y[j]
                             + z * (c_nb * sum_c + (c_own - c_nb) * cj))
    for s in range(m):
        w2, ez, g, h = p[5 + 6 * s], p[6 + 6 * s], p[7 + 6 * s], p[8 + 6 * s]
        c_own, c_nb = p[9 + 6 * s], p[10 + 6 * s]
        z = y[n + s]
        out[n + s] = y[dof + n + s]
        out[dof + n + s] = -(ez * y[dof + n + s] + w2 * z + (4 / 3) * g * sum_x3
                             + (2 / 3) * h * z * sum_x2 + c_nb * sum_c * sum_x
                             + (c_own - c_nb) * cx)


@njit(cache=True)
def rms_norm(v):
    """√(mean v²): the error norm of scipy's Runge–Kutta controllers."""
    s = 0.0
    for i in range(v.size):
        s += v[i] * v[i]
    return np.sqrt(s / v.size)


@njit(cache=True)
def initial_step(t0, y, f, p, n, t1, rtol, atol, order):
    """scipy's ``select_initial_step`` (Hairer, Nørsett & Wanner II.4) for an error
    estimator of ``order``: the first step size of both kernels."""
    interval = abs(t1 - t0)
    scale = atol + np.abs(y) * rtol
    d0 = rms_norm(y / scale)
    d1 = rms_norm(f / scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, interval)
    f1 = np.empty(y.size)
    ring_rhs(t0 + h0, y + h0 * f, p, n, f1)
    d2 = rms_norm((f1 - f) / scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1 / (order + 1))
    return min(100 * h0, h1, interval)


@njit(cache=True)
def step_factor(error_norm, exponent, rejected):
    """scipy's Runge–Kutta step-size controller: (accepted, factor for |h|) from a step's
    error norm, ``exponent`` = −1/(error estimator order + 1), ``rejected`` whether this
    step was already shrunk (then an accepted one may not grow)."""
    if error_norm < 1:
        factor = 10.0 if error_norm == 0 else min(10.0, 0.9 * error_norm ** exponent)
        return True, min(1.0, factor) if rejected else factor
    return False, max(0.2, 0.9 * error_norm ** exponent)
