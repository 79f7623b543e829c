"""Imposed gaits: the joint angles as functions of time (docs/chain.md, gaits).

Two forms, both periodic with period T:

* a closed polygon in shape space (``Polygon``), its sides traversed one after the other, each
  at constant rate or with a quintic smoothstep in time (zero rate and acceleration at the
  vertices: the corners are smoothed in time, so the gait is C2 while its loop in shape space
  stays the polygon, and the overdamped motion, which depends only on the loop for a Newtonian
  fluid, is that of the constant-rate polygon);
* Fourier series in time (``Fourier``), the form geometric-mechanics codes store gaits in.

Rates and accelerations are exact derivatives (forward-mode AD in time).
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
from jax import Array


class Polygon(NamedTuple):
    """Vertices in shape space and the times the sides end."""

    period_s: Array  #: ()
    vertices_rad: Array  #: (P, J) the polygon's vertices, side k from vertex k to k + 1 mod P
    side_ends: Array  #: (P,) end of each side as a fraction of the period, the last 1
    smooth: Array  #: () 1.0: smoothstep along each side, 0.0: constant rate


class Fourier(NamedTuple):
    """alpha_j(t) = mean_j + sum_k [cos_jk cos(k w t) + sin_jk sin(k w t)], w = 2 pi / T."""

    period_s: Array  #: ()
    mean_rad: Array  #: (J,)
    cos_rad: Array  #: (J, K)
    sin_rad: Array  #: (J, K)


def smoothstep(u: Array) -> Array:
    """6u^5 - 15u^4 + 10u^3: 0 to 1 with zero first and second derivatives at both ends."""
    return u**3 * (10.0 + u * (-15.0 + 6.0 * u))


def polygon_shape(gait: Polygon, t: Array) -> Array:
    """(J,) joint angles at time t [rad]."""
    phase = jnp.mod(t, gait.period_s) / gait.period_s
    count = gait.side_ends.shape[0]
    side = jnp.minimum(jnp.searchsorted(gait.side_ends, phase, side="right"), count - 1)
    start = jnp.where(side == 0, 0.0, gait.side_ends[side - 1])
    u = jnp.clip((phase - start) / (gait.side_ends[side] - start), 0.0, 1.0)
    step = jnp.where(gait.smooth > 0, smoothstep(u), u)
    here, there = gait.vertices_rad[side], gait.vertices_rad[(side + 1) % count]
    return here + (there - here) * step


def fourier_shape(gait: Fourier, t: Array) -> Array:
    """(J,) joint angles at time t [rad]."""
    harmonics = jnp.arange(1, gait.cos_rad.shape[1] + 1)
    wt = 2.0 * jnp.pi / gait.period_s * t * harmonics
    return gait.mean_rad + gait.cos_rad @ jnp.cos(wt) + gait.sin_rad @ jnp.sin(wt)


SHAPES = {"polygon": polygon_shape, "fourier": fourier_shape}


def shape_motion(kind: str, gait, t: Array) -> tuple[Array, Array, Array]:
    """(angles [rad], rates [rad/s], accelerations [rad/s^2]), each (J,), at time t."""
    shape = SHAPES[kind]

    def angle_and_rate(time):
        return jax.jvp(lambda tt: shape(gait, tt), (time,), (jnp.ones_like(time),))

    (angles, rates), (_, accels) = jax.jvp(angle_and_rate, (t,), (jnp.ones_like(t),))
    return angles, rates, accels
