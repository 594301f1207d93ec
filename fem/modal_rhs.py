"""The modal transient's right-hand side, compiled: ż = (q̇, −C q̇ − K(t) q − f_nl(q)) of
:class:`fem.modal.ModalModel` for DOP853.

A modal run evaluates it ~10⁵ times (124,277 for 30 µs on `coarse`). One evaluation is a
``dsymv`` on the quartic (fem/quartic.py) and a dozen small numpy operations around it,
which cost as much again; here they are two compiled loops around the same ``dsymv``
(benchmarks/modal_force.py). numba is imported on first use: a command that never runs a
modal transient does not pay for it.
"""
from __future__ import annotations

import functools

import numpy as np
from scipy.linalg.blas import dsymv


def compiled_rhs(model):
    """F(t, z) equal to ``model.rhs`` to round-off (the same terms, summed in another
    order), for a nonlinear :class:`~fem.modal.ModalModel` with one state z = (q, q̇)."""
    pair_products, assemble = _kernels()
    left, right, weight, blas = model.stretch.packed_arrays()
    c, k0 = np.ascontiguousarray(model.c), np.ascontiguousarray(model.k0)
    kc = np.ascontiguousarray(model.delta_prime * model.kc)
    ks = np.ascontiguousarray(model.delta_prime * model.ks)
    phase = model.pump_phase

    def rhs(t, z):
        g = phase(t)
        s = dsymv(1.0, blas, pair_products(z, left, right, weight))
        return assemble(z, s, left, right, c, k0, kc, ks, np.cos(g), np.sin(g))
    return rhs


@functools.cache
def _kernels():
    """The two loops, compiled once and cached on disk."""
    from numba import njit

    @njit(cache=True)
    def pair_products(z, left, right, weight):
        # w_p q_l q_m of the packed pairs p = (l, m), q = z[:n]
        out = np.empty(len(left))
        for p in range(len(left)):
            out[p] = z[left[p]] * z[right[p]] * weight[p]
        return out

    @njit(cache=True)
    def assemble(z, s, left, right, c, k0, kc, ks, cos_g, sin_g):
        # (q̇, −C q̇ − [K0 + δ′(cos Γt K_c − sin Γt K_s)] q − 2 Σ_m S[k, m] q_m), S[l, m]
        # = S[m, l] = s_p of the pair p = (l, m)
        n = len(k0)
        out = np.empty(2 * n)
        acc = np.zeros(n)
        for p in range(len(s)):
            l, m = left[p], right[p]
            if l == m:
                acc[l] += 2.0 * s[p] * z[l]
            else:
                acc[l] += 2.0 * s[p] * z[m]
                acc[m] += 2.0 * s[p] * z[l]
        for k in range(n):
            out[k] = z[n + k]
            f = acc[k]
            for j in range(n):
                f += c[k, j] * z[n + j] + (k0[k, j] + cos_g * kc[k, j] - sin_g * ks[k, j]) * z[j]
            out[n + k] = -f
        return out
    return pair_products, assemble
