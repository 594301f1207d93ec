"""Automatic choice of the growth, ringdown and converged windows (the paper picked them by hand).

Rules, on the filtered amplitude trace env(t):

* **converged**: R_tail = mean of env over the last 10 % of the record; the window
  starts after the last time env leaves R_tail ± 2 %, and runs to the end. It must
  span at least ten periods 2π/ω0, else the trace "never settles".
* **peak**: the largest value of env before the converged window (the overshoot).
* **ringdown**: from the peak to the start of the converged window.
* **growth**: while env climbs from max(5 % of R*, 5 × its starting value) to 30 % of
  R*, before the peak: exponential growth after the start-up transient and before the
  nonlinearity detunes the pumped mode. A trace whose envelope never climbs by a factor
  of three "never grows".
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .traces import TraceError

SETTLE_TOL = 0.02
GROWTH_LO, GROWTH_HI = 0.05, 0.30


@dataclass(frozen=True)
class Windows:
    """Growth, ringdown and converged windows and the overshoot peak (µs)."""

    growth: tuple[float, float]
    ringdown: tuple[float, float]
    converged: tuple[float, float]
    peak: float

    def to_dict(self) -> dict:
        """The three windows as [start, end] lists."""
        return {"growth": list(self.growth), "ringdown": list(self.ringdown),
                "converged": list(self.converged)}


def choose_windows(t: np.ndarray, env: np.ndarray, period: float, overrides: dict | None = None
                   ) -> Windows:
    """Windows (in the units of ``t``) by the rules above; ``overrides`` may fix any of them."""
    overrides = overrides or {}
    n = len(t)
    if env[n // 10:].max() < 3 * max(env[: max(n // 50, 3)].mean(), 1e-300):
        raise TraceError("trace never grows: its envelope does not rise by a factor of three")
    if "converged" in overrides:
        converged = tuple(overrides["converged"])
    else:
        tail = env[int(0.9 * n):].mean()
        outside = np.flatnonzero(np.abs(env - tail) > SETTLE_TOL * tail)
        if not len(outside):
            start = t[0]
        else:  # the window opens after the last excursion (empty if that is the last sample)
            start = t[min(outside[-1] + 1, n - 1)]
        converged = (float(start), float(t[-1]))
    if converged[1] - converged[0] < 10 * period:
        raise TraceError(f"trace never settles: its envelope stays within {SETTLE_TOL:.0%} of "
                         f"the final value for only {converged[1] - converged[0]:.3g} "
                         f"(need ten periods, {10 * period:.3g})")
    sel = (t >= converged[0]) & (t <= converged[1])
    r_star = env[sel].mean()
    before = t < converged[0]
    if not np.any(before):
        raise TraceError("trace never grows: it starts settled")
    i_peak = int(np.argmax(np.where(before, env, -np.inf)))
    peak = float(t[i_peak])
    ringdown = tuple(overrides.get("ringdown", (peak, converged[0])))
    if "growth" in overrides:
        growth = tuple(overrides["growth"])
    else:
        lo = max(GROWTH_LO * r_star, 5 * env[: max(n // 50, 3)].mean())
        rising = env[: i_peak + 1]
        above_lo = np.flatnonzero(rising >= lo)
        above_hi = np.flatnonzero(rising >= GROWTH_HI * r_star)
        if lo >= GROWTH_HI * r_star or not len(above_lo) or not len(above_hi):
            raise TraceError("trace never grows: no exponential stretch between "
                             f"{GROWTH_LO:.0%} and {GROWTH_HI:.0%} of the steady amplitude "
                             "(start it smaller)")
        growth = (float(t[above_lo[0]]), float(t[above_hi[0]]))
    if growth[1] - growth[0] < 2 * period:
        raise TraceError(f"growth window {growth} is shorter than two periods")
    return Windows(tuple(map(float, growth)), tuple(map(float, ringdown)),
                   tuple(map(float, converged)), peak)
