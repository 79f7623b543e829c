"""Inertia and the Euler-Lagrange equations M(q) qddot + c(q, qdot) = Q (paper eqs. 17-21).

Each link is a plate rotating about its hinge edge, with kinetic energy
T_i = m_i/2 [|rdot|^2 + L_i phidot_i (-xdot sin phi_i + ydot cos phi_i) + L_i^2 phidot_i^2/3]
(docs/physics.md). There is no potential energy.
"""

from __future__ import annotations

import jax.numpy as jnp
from jax import Array

from .geometry import Links, link_angles, link_rates

#: Generalised force of a unit actuation torque, equal and opposite on the two links [1/(N m)].
ACTUATION = jnp.array([0.0, 0.0, 0.0, 1.0])
#: Generalised forces of a unit torque on link 1 alone and on link 2 alone.
LINK_TORQUES = jnp.array([[0.0, 0.0, 1.0, 0.5], [0.0, 0.0, 1.0, -0.5]])


def mass_matrix(links: Links, q: Array) -> Array:
    """(4, 4) generalised mass matrix M(q) [kg, kg m, kg m^2 by entry]: the Hessian of T in
    qdot, written out entry by entry (each link's inertia (m, m L/2 first moment, m L^2/3
    about the hinge) mapped through phidot_i = thetadot +/- alphadot/2). Written out rather
    than assembled with matrix products: inside the integrator this is a quarter faster."""
    phi = link_angles(q)
    m, length = links.mass_kg, links.length_m
    first = m * length / 2  # first moments about the hinge, per link
    second = m * length**2 / 3  # second moments about the hinge, per link
    a = -first * jnp.sin(phi)  # d(xdot)/d(phidot_i) coupling
    b = first * jnp.cos(phi)
    total = jnp.sum(m)
    x_th, x_al = a[0] + a[1], (a[0] - a[1]) / 2
    y_th, y_al = b[0] + b[1], (b[0] - b[1]) / 2
    th_th, th_al = second[0] + second[1], (second[0] - second[1]) / 2
    al_al = (second[0] + second[1]) / 4
    zero = jnp.zeros(())
    return jnp.array([
        [total, zero, x_th, x_al],
        [zero, total, y_th, y_al],
        [x_th, y_th, th_th, th_al],
        [x_al, y_al, th_al, al_al],
    ])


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
