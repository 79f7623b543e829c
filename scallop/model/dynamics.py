"""The Euler-Lagrange equations M(q) qddot + c(q, qdot) = Q solved for the accelerations.

M and c are the chain's (``chain``: the kinetic energy of uniform links; no potential
energy). With a torque drive all accelerations follow (forward dynamics); with an imposed gait
the joint accelerations are given and the body's follow from the rows of x, y and theta, the
remaining rows giving the joint torques that realise the gait (inverse dynamics).
"""

from __future__ import annotations

import jax.numpy as jnp
from jax import Array

from .chain import Chain, mass_matrix, velocity_terms

#: Rows of the body coordinates x, y, theta in q.
BODY = 3


def solve_spd(matrix: Array, rhs: Array) -> Array:
    """x with matrix @ x = rhs for a small symmetric positive definite matrix.

    Gauss-Jordan elimination unrolled into whole-row operations; no pivoting is needed for a
    positive definite matrix. Inside the integrator this is about twice as fast as a LAPACK
    call, whose dispatch dominates at this size."""
    augmented = jnp.concatenate([matrix, rhs[:, None]], axis=1)
    for k in range(matrix.shape[0]):
        row = augmented[k] / augmented[k, k]
        augmented = (augmented - augmented[:, k:k + 1] * row).at[k].set(row)
    return augmented[:, -1]


def accelerations(chain: Chain, q: Array, qdot: Array, force: Array) -> Array:
    """(n,) qddot solving M qddot = Q - c for the total generalised force Q (n,)."""
    return solve_spd(mass_matrix(chain, q), force - velocity_terms(chain, q, qdot))


def accelerations_with_shape_imposed(
    chain: Chain, q: Array, qdot: Array, fluid_force: Array, shape_accel: Array
) -> tuple[Array, Array]:
    """Inverse dynamics of the joints: their accelerations (J,) are given.

    Solves the x, y, theta rows for the body's accelerations, then the joint rows for the
    torques that realise the imposed motion. Returns (qddot (n,), joint torques (J,) [N m])."""
    mass = mass_matrix(chain, q)
    rhs = fluid_force - velocity_terms(chain, q, qdot)
    free = solve_spd(mass[:BODY, :BODY], rhs[:BODY] - mass[:BODY, BODY:] @ shape_accel)
    qddot = jnp.concatenate([free, shape_accel])
    torques = mass[BODY:] @ qddot - rhs[BODY:]
    return qddot, torques
