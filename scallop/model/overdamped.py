"""The overdamped limit: no inertia, the fluid's force and torque balance at every instant.

With the masses neglected the Euler-Lagrange equations reduce to Q_fluid(q, qdot) + Q_drive = 0.
For an imposed gait the joint rates are given and the three body rows (x, y, theta) fix the
body velocity; for joint torques all n rows fix all n rates. In a Newtonian fluid Q_fluid =
-K(q) qdot is linear in the rates, so one linear solve gives them (the body velocity is then
-K_bb^-1 K_bs alphadot: the local connection of geometric mechanics); any other law is solved
iteratively from that Newtonian solution (R = 1 at rest for every law, so the Jacobian at
zero velocity is the Newtonian resistance): safeguarded Newton steps, a fixed number so that
the solve is one traced program. The balance makes the input power equal the dissipation exactly.
"""

from __future__ import annotations

from collections.abc import Callable

import jax
import jax.numpy as jnp
from jax import Array, lax

from .dynamics import BODY, solve_spd
from .fluid import link_loads

#: Iterations after the Newtonian start for a non-Newtonian law. Each takes the better (by
#: the residual) of a Newton step and a frozen-viscosity step (Kachanov's iteration: R held
#: at the current velocities, the then linear balance solved exactly). Newton alone diverges
#: in strongly shear-thinning fluids (n = 0.2), where the drag nearly saturates; the frozen
#: step always contracts there, and Newton then finishes quadratically. In the laws' tests
#: (down to n = 0.1 with lambda gdot ~ 1e3) the residual falls to rounding within 8.
ITERATIONS = 10


def _solve_balance(law: str, balance: Callable[[Array, Array | None], tuple[Array, Array]],
                   size: int, weight: Array) -> Array:
    """v with balance(v, None)[0] = 0. ``balance(v, R)`` is (the fluid force, with the node
    viscosity ratios R frozen if given, plus the drive on the solved rows; the law's R at v);
    ``weight`` makes the rows comparable (1 for forces, 1/L for torques)."""

    def with_value(u):  # the residual, and (the residual, R) again as jacfwd's aux
        value, ratio = balance(u, None)
        return value, (value, ratio)

    def size_of(u):
        return jnp.sum((weight * balance(u, None)[0]) ** 2)

    def iterate(_, v):
        jac, (value, ratio) = jax.jacfwd(with_value, has_aux=True)(v)
        if law == "newtonian":  # linear: -jac is the resistance, the one step exact
            return v + solve_spd(-jac, value)
        newton = v - jnp.linalg.solve(jac, value)
        # Linear in u, and -frozen is the resistance with R frozen: symmetric positive
        # definite, so solved without LAPACK's pivoting (and its call). With R frozen at v's
        # own ratios the residual at v is ``value``.
        frozen = jax.jacfwd(lambda u: balance(u, ratio)[0])(v)
        kachanov = v + solve_spd(-frozen, value)
        sizes = jax.vmap(size_of)(jnp.stack([newton, kachanov]))
        return jnp.where(sizes[0] < sizes[1], newton, kachanov)

    # The first step, from rest, is Newtonian whatever the law (R = 1 and dR/dv = 0 there):
    # both trial steps give the Newtonian solution, and for a Newtonian fluid it is exact.
    # Then ITERATIONS more, in a loop, not as copies, each tracing the loads three times (the
    # value with its Jacobian, the frozen Jacobian, both trial residuals at once), not
    # seven: the copies took the two-link overdamped torque run's programs 84 s to trace
    # (docs/speed.md, "Cost with N").
    if law == "newtonian":
        return iterate(0, jnp.zeros(size))
    return lax.fori_loop(0, 1 + ITERATIONS, iterate, jnp.zeros(size))


def _weights(model, rows: int) -> Array:
    """1 for the force rows, 1 / L_1 for the torque rows."""
    inv_length = 1.0 / model.chain.length_m[0]
    return jnp.concatenate([jnp.ones(2), jnp.full(rows - 2, inv_length)])


def _loads(law, model, q, qdot, ratio=None):
    return link_loads(law, model.medium, model.resistance, model.chain, model.quad, q, qdot,
                      ratio)


def body_velocity(law: str, model, q: Array, shape_rates: Array,
                  body_force: Array | None = None) -> Array:
    """(3,) (xdot, ydot, thetadot) for which the fluid's net force and torque balance
    ``body_force`` (3,) (an external load's; none by default), given the joint rates (J,)
    [rad/s]."""

    def full(body):
        return jnp.concatenate([body, shape_rates])

    def balance(body, ratio):
        loads = _loads(law, model, q, full(body), ratio)
        fluid = loads.generalized_N[:BODY]
        return (fluid if body_force is None else fluid + body_force), loads.viscosity_ratio

    return _solve_balance(law, balance, BODY, _weights(model, BODY))


def free_velocity(law: str, model, q: Array, drive_force: Array) -> Array:
    """(n,) qdot balancing the generalised drive force (n,) with the fluid's."""

    def balance(qdot, ratio):
        loads = _loads(law, model, q, qdot, ratio)
        return loads.generalized_N + drive_force, loads.viscosity_ratio

    return _solve_balance(law, balance, q.shape[0], _weights(model, q.shape[0]))
