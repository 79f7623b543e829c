"""The equations of motion closed by the drive: the vector field the integrator sees.

A torque drive gives forward dynamics; an imposed gait gives inverse dynamics of the opening
angle, with the torque that realises it. The state is q (4), qdot (4), then the running input
work and fluid dissipation [J], which make the power balance checkable to solver tolerance.
"""

from __future__ import annotations

from typing import NamedTuple

import jax.numpy as jnp
from jax import Array

from ..params import TWO_PI, RunParams
from .drive import gait_motion, square_wave_torque
from .dynamics import ACTUATION, accelerations, accelerations_with_alpha_imposed, kinetic_energy
from .fluid import LinkLoads, Medium, Quadrature, drag_coefficients, generalized_force, link_loads
from .geometry import Links

STATE_NAMES = ("x_m", "y_m", "theta_rad", "alpha_rad",
               "xdot_m_per_s", "ydot_m_per_s", "thetadot_rad_per_s", "alphadot_rad_per_s")
WORK, DISSIPATED = 8, 9


class Model(NamedTuple):
    """Everything the vector field needs besides the drive, as arrays."""

    links: Links
    medium: Medium
    quad: Quadrature

    @classmethod
    def from_params(cls, params: RunParams) -> Model:
        return cls(
            Links.from_params(params.geometry),
            Medium.from_params(params.fluid),
            Quadrature.gauss_legendre(params.solver.quadrature_nodes),
        )


class Response(NamedTuple):
    """The motion the drive and the fluid produce at one instant."""

    q: Array  #: (4,) configuration actually used (alpha imposed for a prescribed gait)
    qdot: Array  #: (4,)
    qddot: Array  #: (4,)
    torque_N_m: Array  #: actuation torque
    loads: LinkLoads


def respond(kind: str, model: Model, drive, t: Array, q: Array, qdot: Array) -> Response:
    """Close the equations of motion with the drive: forward dynamics for a torque, inverse
    dynamics of the opening angle for an imposed gait."""
    if kind == "torque":
        loads = link_loads(model.medium, model.links, model.quad, q, qdot)
        torque = square_wave_torque(drive, t)
        force = generalized_force(loads) + torque * ACTUATION
        return Response(q, qdot, accelerations(model.links, q, qdot, force), torque, loads)
    alpha, rate, accel = gait_motion(drive, t)
    q, qdot = q.at[3].set(alpha), qdot.at[3].set(rate)
    loads = link_loads(model.medium, model.links, model.quad, q, qdot)
    qddot, torque = accelerations_with_alpha_imposed(
        model.links, q, qdot, generalized_force(loads), accel
    )
    return Response(q, qdot, qddot, torque, loads)


def state_scale(model: Model) -> Array:
    """(10,) the unit each state component is integrated in: the link length for positions,
    1 rad for angles, and the drag energy b_perp k L^4 (1/s) for work, so that one absolute
    tolerance suits every component."""
    length = model.links.length_m[0]
    _, b_perp = drag_coefficients(model.medium, model.links)
    energy = b_perp[0] * model.links.wave_number_per_m * length**4
    one = jnp.ones(())
    return jnp.stack([length, length, one, one, length, length, one, one, energy, energy])


def vector_field(kind: str):
    def field(t, ys, args):
        model, drive, scale = args
        y = ys * scale
        r = respond(kind, model, drive, t, y[:4], y[4:8])
        dy = jnp.concatenate(
            [r.qdot, r.qddot, jnp.stack([r.torque_N_m * r.qdot[3], r.loads.dissipation_W])]
        )
        return dy / scale

    return field


def alpha_margin(t, y, args, **kwargs):
    """Positive while alpha is in (0, 2 pi); its zero is the collision (y is scaled, but
    angles are integrated in radians)."""
    alpha = y[3]
    return alpha * (TWO_PI - alpha)


class Diagnostics(NamedTuple):
    torque_N_m: Array
    input_power_W: Array
    dissipation_W: Array
    kinetic_energy_J: Array
    carreau_factor_min: Array
    carreau_factor_max: Array


def diagnose(kind: str, model: Model, drive, t: Array, y: Array) -> tuple[Array, Diagnostics]:
    r = respond(kind, model, drive, t, y[:4], y[4:8])
    y = y.at[:4].set(r.q).at[4:8].set(r.qdot)
    return y, Diagnostics(
        r.torque_N_m,
        r.torque_N_m * r.qdot[3],
        r.loads.dissipation_W,
        kinetic_energy(model.links, r.q, r.qdot),
        jnp.min(r.loads.carreau_factor),
        jnp.max(r.loads.carreau_factor),
    )
