"""The near-wall logarithms of a slender link, written once for NumPy and JAX
(docs/actuation.md, "A plane wall").

A link is a filament of length L = 2l and radius a whose axis lies parallel to a no-slip
plane wall at distance h; its resistive-force coefficients are b = c pi mu0 / Lambda (c = 2
along, 4 across, ``model.wall``), with

* unbounded fluid (the paper's eqs. 6-7): Lambda_par = ln(L/a) - 1/2, Lambda_perp = ln(L/a)
  + 1/2;
* close to the wall, a << h << l (Katz, Blake & Paveri-Fontana 1975, J. Fluid Mech. 72:529,
  as summarised by Brennen & Winet 1977, Annu. Rev. Fluid Mech. 9:339): Lambda_par =
  Lambda_perp = ln(2h/a), so b_perp / b_par = 2;
* far from it, h >> l: the first reflection Lambda_k(inf) - kappa_k l / h, kappa_par = 3/8,
  kappa_perp = 3/4 (Katz et al.; De Mestre & Russel 1975, J. Eng. Math. 9:81);

joined by Lambda_k(h) = Lambda_k(inf) - 1/2 ln(1 + 2 kappa_k x + exp(2 C_k) x^2), x = l / h,
C_k the constant of Lambda_k(inf) - ln(L/a): analytic in h > 0, tending to both asymptotes,
monotone, never above Lambda(inf). The parameter checks evaluate it with NumPy on floats (no
JAX when reading parameters), the model with jax.numpy on traced values.
"""

from __future__ import annotations

import numpy as np

#: C_k: Lambda_k(inf) = ln(L / a) + C_k, the paper's unbounded logarithms (eqs. 6-7).
FREE_OFFSET = (-0.5, 0.5)
#: kappa_k: the first wall reflection Lambda_k(inf) - kappa_k l / h, = 3 c_k / 16.
FAR_REFLECTION = (3.0 / 8.0, 3.0 / 4.0)


def free_logs(length_m, radius_m, xp=np):
    """(Lambda_par, Lambda_perp) of the unbounded fluid: ln(L/a) -+ 1/2 [dimensionless]."""
    log_aspect = xp.log(length_m / radius_m)
    return log_aspect + FREE_OFFSET[0], log_aspect + FREE_OFFSET[1]


def wall_logs(length_m, radius_m, wall_distance_m, xp=np):
    """(Lambda_par, Lambda_perp) at distance h [m] of the filament's axis from the wall: the
    blend of the module docstring; h = inf gives ``free_logs``. ``xp``: numpy or jax.numpy.

    Meaningful for a << h and a << L; it reaches zero, an infinite drag, only where the
    filament is not slender (a comparable with L): the parameters refuse that."""
    x = (length_m / 2.0) / wall_distance_m
    free = free_logs(length_m, radius_m, xp)
    return tuple(
        log - 0.5 * xp.log1p(2.0 * kappa * x + np.exp(2.0 * offset) * x**2)
        for log, kappa, offset in zip(free, FAR_REFLECTION, FREE_OFFSET))
