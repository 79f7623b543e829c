"""Fluid loads: resistive force theory with a generalised Newtonian correction, point by point.

The Newtonian drag coefficients come either from the slenderness formula of a filament of
length 2l = L and radius a = h/2 (paper eqs. 6-7; near a plane wall, ``wall``) or are given
directly; the viscosity ratio R of the fluid law (``scallop.laws``) is evaluated at each
quadrature node from the shear-rate estimate there (eqs. 9-12), so it varies along a link. The
estimate is always the slenderness one, whether or not the drag is given: it is a property of
the link's shape and the fluid, and given coefficients only set the forces. The force per
unit length is -w R b u (w = width x k for a plate, as eq. 13 per unit area times the width;
w = 1 for a filament), integrated over each link with Gauss-Legendre quadrature (eqs. 14-16,
19) and mapped to generalised forces by virtual work.
"""

from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from ..laws import LAWS
from .chain import Chain, base_velocities, contract, link_angles, link_frames, link_rates
from .wall import shear_rate_per_speed, wall_coefficients


class Medium(NamedTuple):
    """The fluid law's parameters as arrays."""

    mu0_Pa_s: Array  #: zero-shear viscosity [Pa s]
    n: Array  #: power index [dimensionless]
    lambda_s: Array  #: time constant [s]
    mu_inf_Pa_s: Array  #: infinite-shear viscosity [Pa s]
    yasuda_a: Array  #: Carreau-Yasuda transition parameter a [dimensionless]


class Resistance(NamedTuple):
    """Newtonian RFT coefficients per link and the shear-rate estimate's scale."""

    b_par_Pa_s: Array  #: (N,) along the link [Pa s]
    b_perp_Pa_s: Array  #: (N,) across the link [Pa s]
    #: (N,) gdot / u_gamma = b_perp / (2 sqrt(2) pi a mu0) [1/m], b_perp from the slenderness
    #: (with the wall's gap in quadrature near a wall: ``wall.shear_rate_per_speed``)
    rate_per_speed_per_m: Array
    #: (N,) b_par / b_perp from the slenderness, which weighs the sliding in u_gamma
    shear_par_ratio: Array


def slender_coefficients(mu0_Pa_s, length_m, thickness_m) -> tuple[Array, Array]:
    """Newtonian (b_par, b_perp) [Pa s]: eqs. 6-7 with l = L/2, a = h/2."""
    log_aspect = jnp.log(4.0 * length_m**2 / thickness_m**2)  # ln(4 l^2 / a^2)
    b_par = 4.0 * jnp.pi * mu0_Pa_s / (log_aspect - 1.0)
    b_perp = 8.0 * jnp.pi * mu0_Pa_s / (log_aspect + 1.0)
    return b_par, b_perp


def resistance(medium: Medium, chain: Chain, given: tuple[float, float] | None = None,
               wall_m=None, reach_m=None) -> Resistance:
    """The coefficients from the slenderness formula (near a wall at ``wall_m`` [m] from the
    links' axes: ``wall.wall_coefficients``), or ``given`` (b_par, b_perp) [Pa s] for every
    link. The shear-rate estimate comes from the slenderness coefficients either way, so that
    giving the drag does not change the fluid law's shear rates (it did through b_perp / mu0
    until issue 19); near the wall the gap under each link, ``wall_m - reach_m`` (``reach_m``
    its radius, or a plate's half-width), adds its rate in quadrature."""
    a = chain.thickness_m / 2
    if wall_m is None:
        b_par, b_perp = slender_coefficients(medium.mu0_Pa_s, chain.length_m, chain.thickness_m)
        rate = b_perp / (2.0 * jnp.sqrt(2.0) * a * jnp.pi * medium.mu0_Pa_s)
    else:
        b_par, b_perp = wall_coefficients(medium.mu0_Pa_s, chain.length_m, a, wall_m)
        rate = shear_rate_per_speed(medium.mu0_Pa_s, a, b_perp, wall_m - reach_m)
    ratio = b_par / b_perp
    if given is not None:
        ones = jnp.ones_like(chain.length_m)
        b_par, b_perp = given[0] * ones, given[1] * ones
    return Resistance(b_par, b_perp, rate, ratio)


class Quadrature(NamedTuple):
    """Gauss-Legendre rule on [0, 1]."""

    nodes: Array  #: (k,)
    weights: Array  #: (k,), summing to 1

    @classmethod
    @lru_cache(maxsize=8)  # NumPy's solve for the nodes: about 0.4 ms, twice a sweep point
    def gauss_legendre(cls, k: int) -> Quadrature:
        x, w = np.polynomial.legendre.leggauss(k)
        # Concrete arrays even when first asked for inside a trace (a sensitivity solve as a
        # process's first computation): a cached tracer would leak into every later call.
        with jax.ensure_compile_time_eval():
            return cls(jnp.asarray((x + 1) / 2), jnp.asarray(w / 2))


class LinkLoads(NamedTuple):
    """Fluid loads on the links."""

    force_N: Array  #: (N, 2) lab-frame force on each link [N]
    torque_N_m: Array  #: (N,) torque of each link's load about its base point [N m]
    generalized_N: Array  #: (n,) generalised force (Q_x, Q_y [N], Q_theta, Q_alpha [N m])
    dissipation_W: Array  #: () power the fluid absorbs, >= 0 [W]
    viscosity_ratio: Array  #: (N, k) R at each quadrature node [dimensionless]


def shear_ratio(law: str, medium: Medium, res: Resistance, u_par: Array, u_perp: Array) -> Array:
    """R at each point (eqs. 9-12), from u_gamma^2 = u_perp^2 + 2 (b_par / b_perp)^2 u_par^2.

    Written with u_gamma^2, not u_gamma, so R is smooth at rest: the square root's derivative
    is infinite at zero velocity, which would poison the Lie brackets with NaNs."""
    if LAWS[law].NEWTONIAN:
        return jnp.ones(jnp.broadcast_shapes(u_par.shape, u_perp.shape))
    u_gamma_sq = u_perp**2 + 2.0 * res.shear_par_ratio[:, None] ** 2 * u_par**2
    x = (medium.lambda_s * res.rate_per_speed_per_m[:, None]) ** 2 * u_gamma_sq
    return LAWS[law].ratio(x, medium)


def link_loads(law: str, medium: Medium, res: Resistance, chain: Chain, quad: Quadrature,
               q: Array, qdot: Array, ratio: Array | None = None) -> LinkLoads:
    """Fluid forces, torques, generalised force and dissipation for the state (q, qdot).

    ``ratio`` (N, k), if given, replaces the law's R at the nodes (a frozen viscosity, which
    makes the loads linear in qdot: the overdamped solve iterates on it)."""
    length = chain.length_m[:, None]
    s = length * quad.nodes  # (N, k) distance from each link's base point [m]
    ds = length * quad.weights  # (N, k) quadrature weights [m]
    e, n = link_frames(link_angles(chain, q))
    rates = link_rates(chain, qdot)
    pdot = base_velocities(chain, qdot, n, rates)
    u_par = jnp.sum(e * pdot, axis=1)  # (N,): the same along a rigid link
    u_base = jnp.sum(n * pdot, axis=1)  # (N,) across the link at its base point
    u_perp = u_base[:, None] + s * rates[:, None]
    r = shear_ratio(law, medium, res, u_par[:, None], u_perp) if ratio is None else ratio
    # The loads are linear in u_par and u_perp = u_base + s phidot, so three moments of R
    # along each link, int R s^p ds for p = 0, 1, 2, carry them all: one reduction over the
    # nodes instead of one each for the forces, the torque and the dissipation.
    m0, m1, m2 = (jnp.sum(r * ds, axis=1), jnp.sum(r * s * ds, axis=1),
                  jnp.sum(r * s * s * ds, axis=1))
    # Forces and torques opposing the motion (eq. 13 times the width, integrated).
    w_par = chain.drag_width * res.b_par_Pa_s
    w_perp = chain.drag_width * res.b_perp_Pa_s
    force_par = -w_par * u_par * m0
    force_perp = -w_perp * (u_base * m0 + rates * m1)
    torque = -w_perp * (u_base * m1 + rates * m2)
    force = force_par[:, None] * e + force_perp[:, None] * n
    # Virtual work: a link's force acts through its base point, which moves with the angles
    # of the links between it and the base joint (A), and its torque through its own angle.
    carried = torque + chain.length_m * jnp.sum(n * contract(chain.base_map.T, force), axis=1)
    generalized = jnp.concatenate([jnp.sum(force, axis=0),
                                   contract(chain.angle_jacobian.T, carried)])
    # The power the loads take from the links: each force on its base point's velocity,
    # each torque on its link's rate.
    dissipation = -jnp.sum(force_par * u_par + force_perp * u_base + torque * rates)
    return LinkLoads(force, torque, generalized, dissipation, r)
