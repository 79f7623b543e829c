"""Inertia and the Euler-Lagrange equations M(q) qddot + c(q, qdot) = Q (paper eqs. 17-21).

Each link is a plate rotating about its hinge edge, with kinetic energy
T_i = m_i/2 [|rdot|^2 + L_i phidot_i (-xdot sin phi_i + ydot cos phi_i) + L_i^2 phidot_i^2/3]
(MODEL.md section 2). There is no potential energy.
"""

from __future__ import annotations

import jax.numpy as jnp
from jax import Array

from .geometry import Links, link_angles, link_jacobian, link_rates

#: Generalised force of a unit actuation torque, equal and opposite on the two links [1/(N m)].
ACTUATION = jnp.array([0.0, 0.0, 0.0, 1.0])
#: Generalised forces of a unit torque on link 1 alone and on link 2 alone (MODEL.md section 7).
LINK_TORQUES = jnp.array([[0.0, 0.0, 1.0, 0.5], [0.0, 0.0, 1.0, -0.5]])


def _link_inertia(links: Links, q: Array) -> Array:
    """(2, 3, 3): each link's inertia in its own velocities (xdot, ydot, phidot_i)."""
    phi = link_angles(q)
    m, length = links.mass_kg, links.length_m
    half_s, half_c = -length * jnp.sin(phi) / 2, length * jnp.cos(phi) / 2
    one, zero = jnp.ones(2), jnp.zeros(2)
    rows = [
        jnp.stack([one, zero, half_s], -1),
        jnp.stack([zero, one, half_c], -1),
        jnp.stack([half_s, half_c, length**2 / 3], -1),
    ]
    return m[:, None, None] * jnp.stack(rows, axis=1)


def mass_matrix(links: Links, q: Array) -> Array:
    """(4, 4) generalised mass matrix M(q) [kg, kg m, kg m^2 by entry]."""
    b = link_jacobian()
    # B^T A B summed over links, by broadcasting: XLA fuses it, whereas a dot_general on
    # arrays this small costs a library call each time the vector field is evaluated.
    terms = b[:, :, None, :, None] * _link_inertia(links, q)[:, :, :, None, None] * b[:, None, :, None, :]
    return jnp.sum(terms, axis=(0, 1, 2))


def velocity_terms(links: Links, q: Array, qdot: Array) -> Array:
    """(4,) c(q, qdot) = Mdot qdot - dT/dq.

    Only the centripetal pull of each plate's centre on the hinge survives; the
    velocity-product terms in the theta and alpha equations cancel in pairs."""
    phi, rate = link_angles(q), link_rates(qdot)
    pull = links.mass_kg * links.length_m * rate**2 / 2
    return jnp.array(
        [-jnp.sum(pull * jnp.cos(phi)), -jnp.sum(pull * jnp.sin(phi)), 0.0, 0.0]
    )


def kinetic_energy(links: Links, q: Array, qdot: Array) -> Array:
    """T(q, qdot) [J]."""
    return 0.5 * qdot @ mass_matrix(links, q) @ qdot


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


def accelerations(links: Links, q: Array, qdot: Array, force: Array) -> Array:
    """(4,) qddot solving M qddot = Q - c for the total generalised force Q (4,)."""
    return solve_spd(mass_matrix(links, q), force - velocity_terms(links, q, qdot))


def accelerations_with_alpha_imposed(
    links: Links, q: Array, qdot: Array, fluid_force: Array, alpha_ddot: Array
) -> tuple[Array, Array]:
    """Inverse dynamics of the opening angle: alpha's acceleration is given.

    Solves the x, y, theta rows for their accelerations, then the alpha row for the actuation
    torque that realises the imposed motion. Returns (qddot (4,), torque [N m])."""
    mass = mass_matrix(links, q)
    rhs = fluid_force - velocity_terms(links, q, qdot)
    free = solve_spd(mass[:3, :3], rhs[:3] - mass[:3, 3] * alpha_ddot)
    qddot = jnp.append(free, alpha_ddot)
    torque = mass[3] @ qddot - rhs[3]
    return qddot, torque
