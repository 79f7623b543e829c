"""Fluid loads: resistive force theory with the Carreau correction, point by point.

Newtonian drag coefficients of a filament of length 2l = L and radius a = h/2 (paper eqs. 6-7);
the Carreau factor R (eqs. 9-12) evaluated at each quadrature node, so it varies along the link;
force densities per unit area -R b u k (eq. 13); loads integrated over each link (eqs. 14-16,
19) with Gauss-Legendre quadrature.
"""

from __future__ import annotations

from typing import NamedTuple

import jax.numpy as jnp
import numpy as np
from jax import Array

from ..params import Fluid
from .geometry import Links, link_angles, link_frames, point_velocities


class Medium(NamedTuple):
    """The Carreau fluid as arrays."""

    mu0_Pa_s: Array
    n: Array  #: power index [dimensionless]
    lambda_s: Array
    mu_inf_Pa_s: Array

    @classmethod
    def from_params(cls, f: Fluid) -> Medium:
        return cls(*(jnp.asarray(v) for v in (f.mu0_Pa_s, f.n, f.lambda_s, f.mu_inf_Pa_s)))


class Quadrature(NamedTuple):
    """Gauss-Legendre rule on [0, 1]."""

    nodes: Array  #: (k,)
    weights: Array  #: (k,), summing to 1

    @classmethod
    def gauss_legendre(cls, k: int) -> Quadrature:
        x, w = np.polynomial.legendre.leggauss(k)
        return cls(jnp.asarray((x + 1) / 2), jnp.asarray(w / 2))


class LinkLoads(NamedTuple):
    """Fluid loads on the two links."""

    force_N: Array  #: (2, 2) lab-frame force on each link [N]
    torque_N_m: Array  #: (2,) torque of each link's load about the hinge [N m]
    dissipation_W: Array  #: () power the fluid absorbs, >= 0 [W]
    carreau_factor: Array  #: (2, k) R at each quadrature node [dimensionless]


def drag_coefficients(medium: Medium, links: Links) -> tuple[Array, Array]:
    """Newtonian (b_par, b_perp), each (2,) [Pa s]: eqs. 6-7 with l = L/2, a = h/2."""
    log_aspect = jnp.log(4.0 * links.length_m**2 / links.thickness_m**2)  # ln(4 l^2 / a^2)
    b_par = 4.0 * jnp.pi * medium.mu0_Pa_s / (log_aspect - 1.0)
    b_perp = 8.0 * jnp.pi * medium.mu0_Pa_s / (log_aspect + 1.0)
    return b_par, b_perp


def carreau_factor(medium: Medium, links: Links, u_par: Array, u_perp: Array) -> Array:
    """Viscosity ratio R = beta + (1 - beta) R_C at each point (eqs. 9-12), broadcast shape.

    Written with u_gamma^2, not u_gamma, so R is smooth at rest: the square root's derivative
    is infinite at zero velocity, which would poison the Lie brackets with NaNs."""
    b_par, b_perp = drag_coefficients(medium, links)
    a = (links.thickness_m / 2)[:, None]
    u_gamma_sq = u_perp**2 + 2.0 * (b_par / b_perp)[:, None] ** 2 * u_par**2
    rate_per_speed = (b_perp[:, None] / (2.0 * jnp.sqrt(2.0) * a * jnp.pi * medium.mu0_Pa_s))
    # exp(p log1p(x)) rather than (1 + x)^p: the same value, but its derivatives reuse the
    # exponential instead of two more powers (one tangent through the field: 3.4 -> 2.4 us).
    shear_sq = (medium.lambda_s * rate_per_speed) ** 2 * u_gamma_sq
    r_c = jnp.exp((medium.n - 1.0) / 2 * jnp.log1p(shear_sq))
    beta = medium.mu_inf_Pa_s / medium.mu0_Pa_s
    return beta + (1.0 - beta) * r_c


def link_loads(medium: Medium, links: Links, quad: Quadrature, q: Array, qdot: Array) -> LinkLoads:
    """Fluid force, hinge torque and dissipation for state (q, qdot)."""
    length = links.length_m[:, None]
    s = length * quad.nodes  # (2, k) distance from the hinge [m]
    ds = length * quad.weights  # (2, k) quadrature weights [m]
    u_par, u_perp = point_velocities(q, qdot, s)
    r = carreau_factor(medium, links, u_par, u_perp)
    b_par, b_perp = drag_coefficients(medium, links)
    k = links.wave_number_per_m
    # Force densities per unit area [Pa], opposing the motion (eq. 13).
    f_par = -r * b_par[:, None] * u_par * k
    f_perp = -r * b_perp[:, None] * u_perp * k
    # Loads per link: width L times the integral along the length (eqs. 16, 19).
    force_par = links.length_m * jnp.sum(f_par * ds, axis=1)
    force_perp = links.length_m * jnp.sum(f_perp * ds, axis=1)
    torque = links.length_m * jnp.sum(s * f_perp * ds, axis=1)
    e, n = link_frames(link_angles(q))
    force = force_par[:, None] * e + force_perp[:, None] * n
    density = r * k * (b_par[:, None] * u_par**2 + b_perp[:, None] * u_perp**2)
    dissipation = jnp.sum(links.length_m * jnp.sum(density * ds, axis=1))
    return LinkLoads(force, torque, dissipation, r)


def generalized_force(loads: LinkLoads) -> Array:
    """(4,) fluid generalised force (Q_x, Q_y, Q_theta, Q_alpha) by virtual work:
    Q_theta = tau_1 + tau_2, Q_alpha = (tau_1 - tau_2) / 2."""
    force, torque = loads.force_N, loads.torque_N_m
    return jnp.stack([force[0, 0] + force[1, 0], force[0, 1] + force[1, 1],
                      torque[0] + torque[1], (torque[0] - torque[1]) / 2])
