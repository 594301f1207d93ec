"""The one failure of a bounded iterative solver: :class:`NotConverged`.

Every iterative solver of the project (shooting Newton and its flows, the continuation's
correctors, harmonic balance, the averaged fixed points) stops within a bound on its work
(iterations, right-hand-side evaluations, a residual that no longer falls) and raises
this, naming the solver, the bound and where it stood. The command line reports it as a
one-line answer, exit code 2 (``studies/cli.py``): the parameters given have no state
that the solver reaches from its start (docs/reliability.md).
"""
from __future__ import annotations


class NotConverged(RuntimeError):
    """An iterative solver stopped at its bound without converging (a RuntimeError, so
    a continuation step that meets it is shortened like any failed corrector)."""
