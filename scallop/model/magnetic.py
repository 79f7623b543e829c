"""Permanent magnetic moments on the links: energy, loads and power (docs/actuation.md).

Link i carries a moment of magnitude m_i [A m^2] at the angle beta_i [rad] in its own frame, at
its centre c_i, so that in the lab it points along phi_i + beta_i (phi_i the link's direction,
``chain.link_angles``). In a field B(r, t) [T] the moments have the energy

    U(q, t) = -sum_i m_i (cos(phi_i + beta_i), sin(phi_i + beta_i)) . B(c_i, t)   [J],

and the load on the chain is the generalised force Q = -dU/dq, taken by automatic
differentiation through the link poses: a uniform field turns the links (the torque
m_i x B on each) and exerts no net force; a field gradient adds the force grad(m_i . B) at
each centre. Only B's components in the plane of motion enter (the moments lie in it).

The functions take arrays and callables only and import nothing from scallop, and JAX only
inside the functions, so that they can serve a load module below the model layer.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

#: field(t, points) -> B at the points: t [s], points (N, 2) [m] -> (N, 2) [T].
Field = Callable


class LinkMagneticLoads(NamedTuple):
    """The field's loads on each link, computed directly (not through U)."""

    torque_N_m: object  #: (N,) m_i x B(c_i), counter-clockwise positive [N m]
    force_N: object  #: (N, 2) grad(m_i . B) at c_i, the moment held fixed [N]


def moment_vectors(moment_A_m2, moment_angle_rad, link_angle_rad):
    """(N, 2) lab-frame moments [A m^2]: m_i along phi_i + beta_i."""
    import jax.numpy as jnp

    direction = link_angle_rad + moment_angle_rad
    return jnp.asarray(moment_A_m2)[:, None] * jnp.stack(
        [jnp.cos(direction), jnp.sin(direction)], axis=-1)


def energy_J(moments_A_m2, field_T):
    """U = -sum_i m_i . B_i [J] for moments (N, 2) [A m^2] in the fields B_i (N, 2) [T]."""
    import jax.numpy as jnp

    return -jnp.sum(moments_A_m2 * field_T)


def field_energy(field: Field, moment_A_m2, moment_angle_rad, t, centres_m, link_angle_rad):
    """U(t) [J] of the moments at the link centres (N, 2) [m] with directions phi (N,) [rad]."""
    return energy_J(moment_vectors(moment_A_m2, moment_angle_rad, link_angle_rad),
                    field(t, centres_m))


def link_loads(field: Field, moment_A_m2, moment_angle_rad, t, centres_m, link_angle_rad
               ) -> LinkMagneticLoads:
    """The torque m x B and the force grad(m . B) on each link, from B and its gradient at
    the centres (forward-mode Jacobian of the field in position)."""
    import jax

    moments = moment_vectors(moment_A_m2, moment_angle_rad, link_angle_rad)
    b = field(t, centres_m)
    torque = moments[:, 0] * b[:, 1] - moments[:, 1] * b[:, 0]

    def one(m, c):  # grad_r (m . B(r)) at r = c
        return jax.jacfwd(lambda r: field(t, r[None])[0])(c).T @ m

    return LinkMagneticLoads(torque, jax.vmap(one)(moments, centres_m))


def generalized_force(energy: Callable, q):
    """Q = -dU/dq [N, N m by entry] of a potential energy U(q) [J]."""
    import jax

    return -jax.grad(energy)(q)


def power_W(generalized_force_N, qdot):
    """Q . qdot [W]: the power the field delivers to the chain."""
    import jax.numpy as jnp

    return jnp.sum(generalized_force_N * qdot)
