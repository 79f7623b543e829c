"""The fluid-law protocol: a generalised Newtonian law as a viscosity ratio R = mu(gdot) / mu0.

A law is one module of this package with one class, a subclass of ``Law``: its name, the
fluid parameters it depends on (``PARAMETERS``: the keys the sensitivities differentiate by;
the others have no effect), the checks its parameters must pass beyond the fluid section's own
(``check``, pure Python), and ``ratio(x, medium)``, R as a pure function of x = (lambda gdot)^2,
the squared shear-rate estimate in units of the fluid's time constant (traced; it imports JAX
when called, so that reading parameters never does). Written in x, not gdot, so that the laws
that are smooth at rest stay smooth through zero velocity, where the Lie brackets of the
accessibility analysis differentiate them.
"""

from __future__ import annotations

from typing import ClassVar


class Law:
    """A generalised Newtonian law (module docstring)."""

    name: ClassVar[str] = ""
    #: the fluid parameters R depends on (keys of ``params.Fluid``)
    PARAMETERS: ClassVar[tuple[str, ...]] = ()
    #: R = 1 identically: the model skips the shear-rate estimate
    NEWTONIAN: ClassVar[bool] = False

    @staticmethod
    def check(fluid) -> None:
        """Raise a ParameterError (via ``fluid._require``) if ``fluid`` does not suit the law."""

    @staticmethod
    def ratio(x, medium):  # pragma: no cover - each law gives its own
        """R(x) [dimensionless], x = (lambda gdot)^2 >= 0 (any shape; traced)."""
        raise NotImplementedError


def power(x, p):
    """x^p for x >= 0, 0 at x = 0, with finite derivatives there (double where)."""
    import jax.numpy as jnp

    positive = x > 0
    return jnp.where(positive, jnp.exp(p * jnp.log(jnp.where(positive, x, 1.0))), 0.0)


def one_plus_power(x, p):
    """(1 + x)^p as exp(p log1p(x)): the same value, but its derivatives reuse the
    exponential instead of two more powers (one tangent through the field: 3.4 -> 2.4 us)."""
    import jax.numpy as jnp

    return jnp.exp(p * jnp.log1p(x))


def plateau(medium):
    """beta = mu_inf / mu0, the infinite-shear plateau as a fraction of mu0."""
    return medium.mu_inf_Pa_s / medium.mu0_Pa_s
