"""The overdamped limit: no inertia, the fluid's force and torque balance at every instant.

With the masses neglected the Euler-Lagrange equations reduce to Q_fluid(q, qdot) + Q_drive = 0.
For an imposed gait the joint rates are given and the three body rows (x, y, theta) fix the
body velocity; for joint torques all n rows fix all n rates. In a Newtonian fluid Q_fluid =
-K(q) qdot is linear in the rates, so one linear solve gives them (the body velocity is then
-K_bb^-1 K_bs alphadot: the local connection of geometric mechanics); any other law is solved
by Newton's method from that Newtonian solution (R = 1 at rest for every law, so the Jacobian
at zero velocity is the Newtonian resistance), a fixed number of iterations so that the solve
is one traced program. The balance makes the input power equal the dissipation exactly.
"""

from __future__ import annotations

from typing import Callable

import jax
import jax.numpy as jnp
from jax import Array

from .dynamics import BODY, solve_spd
from .fluid import link_loads

#: Newton iterations after the Newtonian start for a non-Newtonian law: the residual falls
#: below 1e-13 of the drag within 6 in the laws' tests (shear-thinning n = 0.2 to thickening
#: n = 1.5), so 10 leave a margin without a data-dependent loop.
NEWTON_ITERATIONS = 10


def _solve_balance(law: str, residual: Callable[[Array], Array], size: int) -> Array:
    """v with residual(v) = 0, residual the fluid force plus the drive on the solved rows."""
    v = jnp.zeros(size)
    jac = jax.jacfwd(residual)(v)
    # -jac is the Newtonian resistance: symmetric positive definite.
    v = v + solve_spd(-jac, residual(v))
    if law == "newtonian":
        return v
    for _ in range(NEWTON_ITERATIONS):
        value, jac = residual(v), jax.jacfwd(residual)(v)
        v = v - jnp.linalg.solve(jac, value)
    return v


def body_velocity(law: str, model, q: Array, shape_rates: Array) -> Array:
    """(3,) (xdot, ydot, thetadot) for which the fluid exerts no net force and torque, given
    the joint rates (J,) [rad/s]."""

    def residual(body):
        qdot = jnp.concatenate([body, shape_rates])
        return link_loads(law, model.medium, model.resistance, model.chain, model.quad,
                          q, qdot).generalized_N[:BODY]

    return _solve_balance(law, residual, BODY)


def free_velocity(law: str, model, q: Array, drive_force: Array) -> Array:
    """(n,) qdot balancing the generalised drive force (n,) with the fluid's."""

    def residual(qdot):
        return link_loads(law, model.medium, model.resistance, model.chain, model.quad,
                          q, qdot).generalized_N + drive_force

    return _solve_balance(law, residual, q.shape[0])
