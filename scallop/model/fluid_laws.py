"""Generalised Newtonian fluid laws as a viscosity ratio R = mu(gdot) / mu0 (docs/chain.md).

Every law is a pure function of x = (lambda gdot)^2, the squared shear-rate estimate in units of
the fluid's time constant, so that the laws that are smooth at rest (Newtonian, Carreau, power
law, Carreau-Yasuda with a >= 2) stay smooth through zero velocity, where the Lie brackets of
the accessibility analysis differentiate them:

* ``newtonian``: R = 1.
* ``carreau``: R = beta + (1 - beta) (1 + x)^((n - 1) / 2), beta = mu_inf / mu0 (the paper's).
* ``carreau_yasuda``: R = beta + (1 - beta) (1 + x^(a / 2))^((n - 1) / a); a = 2 is Carreau.
* ``cross``: R = beta + (1 - beta) / (1 + x^((1 - n) / 2)), i.e. mu = mu_inf + (mu0 - mu_inf) /
  (1 + (lambda gdot)^m) with m = 1 - n, n < 1.
* ``power_law``: mu = K (gdot^2 + gdot_0^2)^((n - 1) / 2), regularised at zero shear rate by
  gdot_0 = 1 / lambda, with K = mu0 lambda^(n - 1) so that mu(0) = mu0: R = (1 + x)^((n - 1) /
  2). For gdot >> gdot_0 it is the pure power law K gdot^(n - 1), whose drag is homogeneous of
  degree n in the velocities.

n > 1 (shear-thickening) is allowed for every law but the Cross law. The Cross law and
Carreau-Yasuda with a < 2 have an infinite derivative in x at rest; their fractional powers
are written so that the derivative there is 0 instead of NaN.
"""

from __future__ import annotations

from collections.abc import Callable

import jax.numpy as jnp
from jax import Array

LAWS = ("newtonian", "carreau", "carreau_yasuda", "cross", "power_law")


def _power(x: Array, p: Array) -> Array:
    """x^p for x >= 0, 0 at x = 0, with finite derivatives there (double where)."""
    positive = x > 0
    return jnp.where(positive, jnp.exp(p * jnp.log(jnp.where(positive, x, 1.0))), 0.0)


def _newtonian(x, medium):
    return jnp.ones_like(x)


def _carreau(x, medium):
    beta = medium.mu_inf_Pa_s / medium.mu0_Pa_s
    return beta + (1.0 - beta) * _one_plus_power(x, (medium.n - 1.0) / 2)


def _one_plus_power(x: Array, p: Array) -> Array:
    """(1 + x)^p as exp(p log1p(x)): the same value, but its derivatives reuse the
    exponential instead of two more powers (one tangent through the field: 3.4 -> 2.4 us)."""
    return jnp.exp(p * jnp.log1p(x))


def _carreau_yasuda(x, medium):
    beta = medium.mu_inf_Pa_s / medium.mu0_Pa_s
    a = medium.yasuda_a
    return beta + (1.0 - beta) * (1.0 + _power(x, a / 2)) ** ((medium.n - 1.0) / a)


def _cross(x, medium):
    beta = medium.mu_inf_Pa_s / medium.mu0_Pa_s
    return beta + (1.0 - beta) / (1.0 + _power(x, (1.0 - medium.n) / 2))


def _power_law(x, medium):
    return _one_plus_power(x, (medium.n - 1.0) / 2)


_RATIO: dict[str, Callable] = {
    "newtonian": _newtonian, "carreau": _carreau, "carreau_yasuda": _carreau_yasuda,
    "cross": _cross, "power_law": _power_law,
}


def viscosity_ratio(law: str, medium, x: Array) -> Array:
    """R(x) for ``law`` (a static name of LAWS), x = (lambda gdot)^2 >= 0 (any shape)."""
    return _RATIO[law](x, medium)
