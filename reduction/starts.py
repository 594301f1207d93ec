"""Where the plate's orbit solvers start, and what the three-oscillator model says of a
plate, a priori: the averaged fixed point of the a-priori discrete trimer
(eq:trimerfp) as a chiral state of the modal model, and the paper's rule along δ′ on the a-priori
parameters."""
from __future__ import annotations

import numpy as np

from dynamics.orbits import BelowThreshold
from fem.steady import ModalFamily, chiral_start
from reduced.averaging import fixed_point_amplitude, fixed_point_phase
from reduced.model import TrimerParams

from .parameters import discrete_parameters, pumped_delta_per_delta_prime


def apriori_trimer(model, par: dict | None = None) -> TrimerParams:
    """The a-priori discrete trimer of a modal model at its own pump and damping: δ the
    own region's pump minus the neighbours' leak, ε the pumped mode's damping rate
    (:class:`fem.damping.RayleighDamping`), Γ at the model's detuning. ``par``: the
    a-priori parameters (:func:`~reduction.parameters.discrete_parameters`), computed if
    not given."""
    par = discrete_parameters(model.sim) if par is None else par
    delta = model.delta_prime * pumped_delta_per_delta_prime(par)
    w0, w1 = par["omega0_rad_per_us"], par["omega1_rad_per_us"]
    tp = TrimerParams.from_omega(par["omega"], epsilon=model.rayleigh.epsilon(w1, w0),
                                 delta=delta, alpha=par["alpha"],
                                 n=int(par.get("resonators", 3)))
    return tp.with_(gamma=tp.omega * model.gamma / w1)


def apriori_chiral_start(model, par: dict | None = None) -> np.ndarray:
    """The averaged fixed point (r*, c*) of :func:`apriori_trimer`, as a ccw state of the
    modal model. Raises ValueError below the parametric threshold."""
    tp = apriori_trimer(model, par)
    r, c = fixed_point_amplitude(tp), fixed_point_phase(tp)
    if not np.isfinite(r):
        raise BelowThreshold(f"no chiral steady state at δ′ = {model.delta_prime}: below the "
                             "parametric threshold")
    return chiral_start(model, r, c)


def apriori_chiral_orbit(model, par: dict | None = None):
    """The modal model's chiral steady orbit, solved from :func:`apriori_chiral_start`
    with the space-time symmetry (:func:`modal_family`)."""
    return modal_family(model, par=par).solve()


def apriori_paper_rule(model, delta_primes, r0_nm: float, delta_prime0: float) -> np.ndarray:
    """The paper's prediction R*(δ′) = R*₀ r*(δ′)/r*(δ′₀) (eq:newFEMfp) with the a-priori
    discrete parameters of ``model``: the curve the three-oscillator model draws."""
    par = discrete_parameters(model.sim)
    per = pumped_delta_per_delta_prime(par)

    def r_star(d):
        return fixed_point_amplitude(TrimerParams.from_omega(
            par["omega"], epsilon=par["epsilon"], delta=per * d, alpha=par["alpha"],
            n=int(par.get("resonators", 3))))
    return np.array([r0_nm * r_star(d) / r_star(delta_prime0) for d in delta_primes])


def modal_family(model, parameter: str = "delta-prime", par: dict | None = None):
    """The modal model's chiral family along ``parameter``
    (:class:`fem.steady.ModalFamily`), started from :func:`apriori_chiral_start`."""
    return ModalFamily(model, apriori_chiral_start(model, par), parameter)
