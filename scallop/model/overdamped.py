"""The overdamped limit: no inertia, the fluid's force and torque balance at every instant.

With the masses neglected the Euler-Lagrange equations reduce to Q_fluid(q, qdot) + Q_other = 0,
Q_other the drive's, the external load's and the joints' springs and dampers (the dampers'
-C alphadot linear in the rates, so inside the solve: ``balanced_velocity`` takes the other
forces as a function of the rates). For joint torques all n rows fix all n rates; with
coordinates imposed (an imposed gait's joint angles, a filament's end) their rates are given
and the other rows fix the rest (for an imposed gait the three body rows fix the body
velocity). In a Newtonian fluid Q_fluid = -K(q) qdot is linear in the rates, so one linear
solve gives them (the body velocity of an imposed gait is then -K_bb^-1 K_bs alphadot: the
local connection of geometric mechanics); any other law is solved
iteratively from that Newtonian solution (R = 1 at rest for every law, so the Jacobian at
zero velocity is the Newtonian resistance): safeguarded Newton steps, a fixed number so that
the solve is one traced program. The balance makes the input power equal the dissipation exactly.

The solve's derivatives are taken by the implicit function theorem, not through its steps
(``jax.custom_jvp``): at the balanced rates v*, r(v*, p) = 0 for the free rows' residual r,
so dv* = -(dr/dv)^-1 (dr/dp) dp along any tangent dp of the configuration, the parameters,
the known forces and the imposed rates. One Jacobian dr/dv (the resistance: n tangent
evaluations of the loads) serves every tangent, each then costing one evaluation of r's
tangent and a solve: the Jacobian of the whole overdamped field (an implicit method's, the
sensitivities') costs O(n) evaluations of the loads instead of O(n^2) through the steps.
A 40-link pitched filament's field Jacobian (its whole state's): 15.3 ms through the steps,
1.1 ms so, back to back in one process, the two within 2.2e-10 of the largest entry.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial

import jax
import jax.numpy as jnp
from jax import Array, lax

from ..hydrodynamics import Hydrodynamics
from .dynamics import solve_spd
from .elastic import elastic_force
from .fluid import chain_loads
from .state import Partition

#: Iterations after the Newtonian start for a non-Newtonian law. Each takes the better (by
#: the residual) of a Newton step and a frozen-viscosity step (Kachanov's iteration: R held
#: at the current velocities, the then linear balance solved exactly). Newton alone diverges
#: in strongly shear-thinning fluids (n = 0.2), where the drag nearly saturates; the frozen
#: step always contracts there, and Newton then finishes quadratically. In the laws' tests
#: (down to n = 0.1 with lambda gdot ~ 1e3) the residual falls to rounding within 8.
ITERATIONS = 10


def _solve_balance(linear: bool, balance: Callable[[Array, object], tuple[Array, object]],
                   size: int, weight: Array) -> Array:
    """v with balance(v, None)[0] = 0. ``balance(v, frozen)`` is (the fluid force, with what
    makes it nonlinear held at ``frozen`` if given, plus the drive on the solved rows; that
    value at v: the viscosity ratios at the nodes); ``linear``: the fluid force is linear in
    v (the hydrodynamic model's ``LINEAR``); ``weight`` makes the rows comparable (1 for
    forces, 1/L for torques)."""

    def with_value(u):  # the residual, and (the residual, R) again as jacfwd's aux
        value, ratio = balance(u, None)
        return value, (value, ratio)

    def size_of(u):
        return jnp.sum((weight * balance(u, None)[0]) ** 2)

    def iterate(_, v):
        jac, (value, ratio) = jax.jacfwd(with_value, has_aux=True)(v)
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
    if linear:
        return _linear_balance(lambda u: balance(u, None)[0], size)[1]
    return lax.fori_loop(0, 1 + ITERATIONS, iterate, jnp.zeros(size))


def _linear_balance(residual: Callable[[Array], Array], size: int) -> tuple[Array, Array]:
    """(the Jacobian of ``residual`` at rest, the rates where it vanishes) for a residual
    linear in the rates: -jac is the resistance, and the one step from rest is exact."""
    jac, value = jax.jacfwd(lambda u: (residual(u),) * 2, has_aux=True)(jnp.zeros(size))
    return jac, jnp.zeros(size) + solve_spd(-jac, value)


def _weights(chain, rows: int) -> Array:
    """1 for the force rows, 1 / L_1 for the torque rows."""
    inv_length = 1.0 / chain.length_m[0]
    return jnp.concatenate([jnp.ones(2), jnp.full(rows - 2, inv_length)])


def _free_size(partition: Partition | None, q: Array) -> int:
    """How many rates the balance solves for: the free coordinates (every one without a
    partition)."""
    return q.shape[0] if partition is None else len(partition.free)


def balanced_velocity(fluid: type[Hydrodynamics], model, q: Array, memory: Array,
                      known: Array, partition: Partition | None = None,
                      imposed_rates: Array | None = None) -> Array:
    """(n,) qdot for which the fluid's generalised force, the springs' and dampers'
    (``elastic.elastic_force``: the dampers linear in the rates) and the ``known`` force (n,)
    (the drive's, the external load's) balance on the free rows of ``partition``, the
    imposed coordinates moving at ``imposed_rates`` (None: every coordinate free), the fluid
    model's own state ``memory``. Differentiated implicitly (module docstring)."""
    rates = jnp.zeros(0) if imposed_rates is None else imposed_rates
    free = _free_rates(fluid, partition, model.chain, model.fluid, q, memory, known, rates)
    return _full(partition, free, rates)


def _full(partition: Partition | None, free: Array, imposed: Array) -> Array:
    return free if partition is None else partition.merge(free, imposed)


def _residual(fluid, partition, chain, arrays, q, memory, known, imposed, v, frozen=None):
    """The free rows of the total generalised force at free rates v, and what makes the
    fluid's loads nonlinear there."""
    qdot = _full(partition, v, imposed)
    loads = chain_loads(fluid, arrays, chain, q, qdot, memory, frozen)
    total = loads.generalized_N + known + elastic_force(chain, q, qdot)
    return (total if partition is None else partition.take(total, "free")), loads.frozen


@partial(jax.custom_jvp, nondiff_argnums=(0, 1))
def _free_rates(fluid, partition, chain, arrays, q, memory, known, imposed):
    """The balanced free rates (``_solve_balance``)."""
    weights = _weights(chain, q.shape[0])
    weights = weights if partition is None else partition.take(weights, "free")

    def balance(v, frozen):
        return _residual(fluid, partition, chain, arrays, q, memory, known, imposed, v, frozen)

    return _solve_balance(fluid.LINEAR, balance, _free_size(partition, q), weights)


@_free_rates.defjvp
def _free_rates_tangent(fluid, partition, primals, tangents):
    def residual(*args):
        return _residual(fluid, partition, *args)[0]

    if fluid.LINEAR:
        # The resistance does not depend on the rates: the one Jacobian at rest gives both
        # the balanced rates (the primal's own step) and the inverse below, so that the rule
        # traces and evaluates the loads' Jacobian once, not twice.
        size = _free_size(partition, primals[2])
        jac, v = _linear_balance(lambda u: residual(*primals, u), size)
    else:
        v = _free_rates(fluid, partition, *primals)
        jac = jax.jacfwd(lambda u: residual(*primals, u))(v)
    _, moved = jax.jvp(lambda *p: residual(*p, v), primals, tangents)
    # The inverse resistance from the primals alone: under a batch of tangents (a Jacobian,
    # the sensitivities' directions) it is computed once, and each tangent costs a product.
    # For a nonlinear law -jac is the tangent resistance, not symmetric but with a positive
    # definite symmetric part (the drag opposes the motion): no pivoting needed either.
    inverse = solve_spd(-jac, jnp.eye(v.shape[0]))
    return v, inverse @ moved
