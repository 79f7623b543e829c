"""Kinematics of the two links: their angles, directions and the velocity of points on them.

Link 1 points along phi_1 = theta + alpha/2 and link 2 along phi_2 = theta - alpha/2; a point
at distance s from the hinge on link i is r + s (cos phi_i, sin phi_i).
Arrays indexed by link have a leading axis of size 2.
"""

from __future__ import annotations

from typing import NamedTuple

import jax.numpy as jnp
from jax import Array

from ..params import Geometry

#: d phi_i / d alpha: link 1 opens with +alpha/2, link 2 with -alpha/2.
SIDE = jnp.array([1.0, -1.0])


class Links(NamedTuple):
    """The geometry as arrays, one entry per link."""

    length_m: Array  #: (2,) side of each square plate [m]
    thickness_m: Array  #: (2,) plate thickness [m]
    mass_kg: Array  #: (2,) plate mass [kg]
    wave_number_per_m: Array  #: () RFT sheet wave number k [1/m]

    @classmethod
    def from_params(cls, g: Geometry) -> Links:
        return cls(
            length_m=jnp.array([g.length_1_m, g.length_2_m]),
            thickness_m=jnp.array([g.thickness_1_m, g.thickness_2_m]),
            mass_kg=jnp.array([g.mass_1_kg, g.mass_2_kg]),
            wave_number_per_m=jnp.asarray(g.wave_number_per_m),
        )


def link_angles(q: Array) -> Array:
    """(2,) phi_i = theta +/- alpha/2 [rad] for q = (x, y, theta, alpha)."""
    return q[2] + SIDE * q[3] / 2


def link_rates(qdot: Array) -> Array:
    """(2,) phidot_i [rad/s]."""
    return qdot[2] + SIDE * qdot[3] / 2


def link_frames(phi: Array) -> tuple[Array, Array]:
    """Unit vectors along (e) and across (n, e turned by +90 degrees) each link, each (2, 2)."""
    c, s = jnp.cos(phi), jnp.sin(phi)
    return jnp.stack([c, s], axis=-1), jnp.stack([-s, c], axis=-1)


def point_velocities(q: Array, qdot: Array, s: Array) -> tuple[Array, Array]:
    """Velocity along and across each link of the points at distances s (2, k) [m].

    Returns u_par (2, 1), the same for every point of a rigid link, and u_perp (2, k) [m/s]."""
    e, n = link_frames(link_angles(q))
    rdot = qdot[:2]
    u_par = jnp.sum(e * rdot, axis=1, keepdims=True)
    u_perp = jnp.sum(n * rdot, axis=1, keepdims=True) + s * link_rates(qdot)[:, None]
    return u_par, u_perp
