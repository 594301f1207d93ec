"""The paper plate's trimer and A1 singlets on the scale of R* = 2.54 nm (the global fit
and ``modal-parameters`` on `paper`), shared by the extended-model tests."""
from reduced.extended import Singlet
from reduced.model import TrimerParams

TRIMER = TrimerParams.from_omega(1.0492, epsilon=0.0105, delta=0.0915, alpha=0.0587)
MODE30 = Singlet(3.0515, 0.0105, 2.71e-4 * 2.54 ** 2, 0.0329 * 2.54 ** 2, 0.22, 0.0260, -0.0138)
MODE33 = Singlet(3.1704, 0.0105, 1.67e-4 * 2.54 ** 2, 0.0365 * 2.54 ** 2, 0.028, -0.0315, 0.0082)
