"""The internal unit system: µm, µs, pg.

Derived units: force nN (pg·µm/µs²), energy fJ (nN·µm), stress resultant
nN/µm = mN/m, pressure/stress nN/µm² = kPa, angular frequency rad/µs.
Public names and file columns carry their unit (``time_us``, ``w_nm``,
``omega_rad_per_us``); conversions from SI live here and nowhere else.
"""

M_PER_UM = 1e-6
S_PER_US = 1e-6
KG_PER_PG = 1e-15

PA_TO_INTERNAL = 1e-3          # 1 Pa = 1e-3 nN/µm²
KG_PER_M3_TO_INTERNAL = 1e-3   # 1 kg/m³ = 1e-3 pg/µm³
NM_PER_UM = 1e3
BOLTZMANN_FJ_PER_K = 1.380649e-8   # k_B = 1.380649e-23 J/K in fJ/K


def rad_per_us_to_mhz(omega):
    """Angular frequency (rad/µs) to ordinary frequency (MHz)."""
    import numpy as np

    return np.asarray(omega) / (2 * np.pi)
