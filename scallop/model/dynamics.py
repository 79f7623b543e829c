"""The Euler-Lagrange equations M(q) qddot + c(q, qdot) = Q solved for the accelerations.

M and c are the chain's (``chain``: the kinetic energy of uniform links; no potential
energy). With a torque drive all accelerations follow (forward dynamics); with an imposed gait
the joint accelerations are given and the body's follow from the rows of x, y and theta, the
remaining rows giving the joint torques that realise the gait (inverse dynamics).
"""

from __future__ import annotations

import jax.numpy as jnp
from jax import Array

from .chain import Chain, contract, mass_matrix, velocity_terms

#: Rows of the body coordinates x, y, theta in q.
BODY = 3


def solve_spd(matrix: Array, rhs: Array) -> Array:
    """x with matrix @ x = rhs for a small symmetric positive definite matrix.

    Up to 2 x 2 by Cramer's rule: one fused expression. Larger: Gauss-Jordan elimination
    unrolled into whole-row operations; no pivoting is needed for a positive definite
    matrix. Inside the integrator this is about twice as fast as a LAPACK call, whose dispatch
    dominates at this size; each step is still two kernels of XLA's (the pivot, the update)."""
    size = matrix.shape[0]
    if size == 1:
        return rhs / matrix[0]
    if size == 2:
        (a, b), (c, d) = matrix
        return jnp.stack([d * rhs[0] - b * rhs[1], a * rhs[1] - c * rhs[0]]) / (a * d - b * c)
    augmented = jnp.concatenate([matrix, rhs[:, None]], axis=1)
    for k in range(size):
        row = augmented[k] / augmented[k, k]
        augmented = (augmented - augmented[:, k:k + 1] * row).at[k].set(row)
    return augmented[:, -1]


def solve_mass(mass: Array, rhs: Array) -> Array:
    """x with mass @ x = rhs for a leading block of the mass matrix (at least its x, y rows).

    The x, y block is the total mass times the identity (the translations' kinetic energy),
    so those two unknowns are eliminated in closed form and only the Schur complement
    (N x N for all of M) is left to ``solve_spd``: two elimination steps fewer."""
    total = mass[0, 0]
    coupling, rest = mass[:2, 2:], mass[2:, 2:]  # (2, k), (k, k)
    schur = rest - (coupling[0, :, None] * coupling[0] + coupling[1, :, None] * coupling[1]) / total
    reduced = rhs[2:] - (coupling[0] * rhs[0] + coupling[1] * rhs[1]) / total
    rotations = solve_spd(schur, reduced)
    translations = (rhs[:2] - contract(coupling, rotations)) / total
    return jnp.concatenate([translations, rotations])


def accelerations(chain: Chain, q: Array, qdot: Array, force: Array) -> Array:
    """(n,) qddot solving M qddot = Q - c for the total generalised force Q (n,)."""
    return solve_mass(mass_matrix(chain, q), force - velocity_terms(chain, q, qdot))


def accelerations_with_shape_imposed(
    chain: Chain, q: Array, qdot: Array, fluid_force: Array, shape_accel: Array
) -> tuple[Array, Array]:
    """Inverse dynamics of the joints: their accelerations (J,) are given.

    Solves the x, y, theta rows for the body's accelerations, then the joint rows for the
    torques that realise the imposed motion. Returns (qddot (n,), joint torques (J,) [N m])."""
    mass = mass_matrix(chain, q)
    rhs = fluid_force - velocity_terms(chain, q, qdot)
    free = solve_mass(mass[:BODY, :BODY], rhs[:BODY] - contract(mass[:BODY, BODY:], shape_accel))
    qddot = jnp.concatenate([free, shape_accel])
    torques = contract(mass[BODY:], qddot) - rhs[BODY:]
    return qddot, torques
