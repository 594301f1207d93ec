"""Model-independent numerics for M ẍ + C ẋ + f(x, t) = 0: the model protocol, sparse
direct solves, implicit time integrators (and, above them, periodic orbits and
continuation). No physics package sits below this one: it imports numpy and scipy only.
"""
from .protocol import SecondOrderModel, first_order_rhs, identity_mass

__all__ = ["SecondOrderModel", "first_order_rhs", "identity_mass"]
