"""Weak forms of the prestressed Kirchhoff plate, ρh ẅ + D Δ²w − ∇·(N0 ∇w) = 0.

Each form carries unit coefficients; material constants multiply the assembled
matrices (:mod:`fem.operators`), so one assembly serves every material and
prestress.
"""
from skfem import BilinearForm
from skfem.helpers import dd, ddot, dot, grad, trace


@BilinearForm
def mass(u, v, w):
    """∫ u v  (times ρh: kinetic energy)."""
    return u * v


@BilinearForm
def hessian_product(u, v, w):
    """∫ ∇∇u : ∇∇v  (the (1 − ν) part of the bending energy)."""
    return ddot(dd(u), dd(v))


@BilinearForm
def laplacian_product(u, v, w):
    """∫ Δu Δv  (the ν part of the bending energy)."""
    return trace(dd(u)) * trace(dd(v))


@BilinearForm
def geometric_stiffness(u, v, w):
    """∫ χ ∇u · ∇v for a given weight χ (``w.chi``: unit tension on a region)."""
    return w.chi * dot(grad(u), grad(v))


def bending_stiffness_matrix(hess, lap, bending_stiffness, poisson_ratio):
    """K_b = D [(1 − ν) ∫∇∇u:∇∇v + ν ∫ΔuΔv]."""
    return bending_stiffness * ((1 - poisson_ratio) * hess + poisson_ratio * lap)
