"""Inexact Newton–Krylov (dynamics/newton_krylov.py) on small systems: it converges
with its preconditioner, and its contraction monitor stops a Newton that goes nowhere."""
import numpy as np
from scipy.sparse.linalg import aslinearoperator

from dynamics.newton_krylov import newton_krylov

N = 30
RNG = np.random.default_rng(3)
A = np.diag(np.linspace(1.0, 20.0, N)) + 0.05 * RNG.standard_normal((N, N))
B = RNG.standard_normal(N)


def residual(x):
    """A x + x³ − b: a mildly nonlinear system with one root near A⁻¹ b."""
    return A @ x + x ** 3 - B


def jacobian(x):
    return aslinearoperator(A + np.diag(3 * x ** 2))


def preconditioner(x):
    inv = np.linalg.inv(np.diag(np.diag(A)))         # Jacobi on the linear part
    return lambda r: inv @ r


def test_it_converges_and_the_contraction_monitor_lets_a_good_newton_be():
    plain = newton_krylov(residual, jacobian, preconditioner, np.zeros(N), scale=1.0, tol=1e-10)
    watched = newton_krylov(residual, jacobian, preconditioner, np.zeros(N), scale=1.0,
                            tol=1e-10, max_contraction=0.5)
    assert plain.converged and np.linalg.norm(residual(plain.x)) < 1e-9
    assert watched.converged and watched.iterations == plain.iterations
    assert np.array_equal(watched.x, plain.x)


def test_a_newton_that_contracts_slowly_stops_at_its_first_slow_step():
    """A Jacobian ten times too stiff: each step does a tenth of its work, the residual of
    the linear R(x) = x − b shrinks by 0.9 a step. The monitor (0.5) stops it after one
    step, not converged; without it Newton runs on to its iteration limit."""
    def lin(x):
        return x - B

    def stiff(x):
        return aslinearoperator(10.0 * np.eye(N))

    def exact(x):
        return lambda r: r / 10.0

    slow = newton_krylov(lin, stiff, exact, np.zeros(N), scale=1.0, tol=1e-10,
                         max_iterations=8, max_contraction=0.5)
    assert not slow.converged and slow.iterations == 1
    assert np.isclose(slow.history[1] / slow.history[0], 0.9)
    free = newton_krylov(lin, stiff, exact, np.zeros(N), scale=1.0, tol=1e-10,
                         max_iterations=8)
    assert not free.converged and free.iterations == 8
