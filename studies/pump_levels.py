"""The pump levels of ``reproduce --device``: the paper's δ′ = 0.1 and 0.2, or, where 0.1
is less than twice a device's a-priori threshold, the multiples of its threshold that the
paper's two runs are of the paper's trimer's (docs/reproduce.md, "Pump levels").

The threshold is the discrete ring's at resonance, δ′_th = 2ωε/δ_per (averaged theory,
:func:`studies.tongues.zero_state_threshold`), from the device's a-priori parameters. Above
threshold the standing start grows at the rate (ε/2)(δ′/δ′_th − 1) ω0: at twice the
threshold a third of the paper's, too slow for a 30 µs run to grow and settle in.
"""
from __future__ import annotations

from dataclasses import dataclass

PAPER_MULTIPLE = 4.0
"""The paper's δ′ = 0.1 over its trimer's a-priori threshold, rounded (δ′_th = 0.02449 on
`paper`: 4.08; tests/studies/test_pump_levels.py checks it); its δ′ = 0.2 is twice that."""

NEAR = 2.0
"""δ′ = 0.1 is kept where it is at least this multiple of the device's threshold."""


@dataclass(frozen=True)
class PumpLevels:
    """The two δ′ of a reproduce run and why.

    Attributes
    ----------
    delta_prime_from, delta_prime_to
        The fitted run's δ′ and the predicted one's.
    threshold_delta_prime
        The device's a-priori threshold δ′_th = 2ωε/δ_per.
    rule
        ``"paper"`` (0.1 and 0.2) or ``"threshold multiple"`` (PAPER_MULTIPLE δ′_th and
        twice that).
    """

    delta_prime_from: float
    delta_prime_to: float
    threshold_delta_prime: float
    rule: str

    def to_dict(self) -> dict:
        """The report's ``pump_levels`` entry."""
        return {"delta_prime_from": self.delta_prime_from, "delta_prime_to": self.delta_prime_to,
                "threshold_delta_prime": self.threshold_delta_prime, "rule": self.rule,
                "paper_multiple": PAPER_MULTIPLE, "near": NEAR}


def discrete_threshold(par: dict) -> float:
    """δ′_th = 2ωε/δ_per of :func:`reduction.parameters.discrete_parameters`' ``par``."""
    from reduction.parameters import pumped_delta_per_delta_prime

    return 2.0 * par["omega"] * par["epsilon"] / pumped_delta_per_delta_prime(par)


def pump_levels(threshold: float, delta_prime_from: float = 0.1,
                delta_prime_to: float = 0.2) -> PumpLevels:
    """The paper's levels where ``delta_prime_from`` ≥ NEAR × ``threshold``, else
    PAPER_MULTIPLE × threshold and twice that. ValueError where those reach δ′ = 1 (the
    prestress would go slack)."""
    if delta_prime_from >= NEAR * threshold:
        return PumpLevels(delta_prime_from, delta_prime_to, threshold, "paper")
    low = float(f"{PAPER_MULTIPLE * threshold:.3g}")
    if 2 * low >= 1.0:
        raise ValueError(f"the device's threshold δ′_th = {threshold:.3g} is too high for the "
                         f"paper's workflow: {PAPER_MULTIPLE:g} and {2 * PAPER_MULTIPLE:g} times "
                         "it reach δ′ = 1 (raise Q or lower the damping)")
    return PumpLevels(low, 2 * low, threshold, "threshold multiple")
