"""Magnetic fields acting on the links (docs/actuation.md, "The field").

* Uniform fields with a waveform in tesla, pure functions of t returning B = (B_x, B_y):
  ``oscillating_field`` (fixed magnitude, the direction swinging between two angles: the
  micro-scallop of Qiu et al., Nat. Commun. 5:5119, 2014), ``rotating_field`` and
  ``fourier_field``.
* Fields of sources placed in the lab, from magpylib-jax's closed-form kernels: point dipoles,
  uniformly magnetised spheres, cuboids and cylinders, and circular current loops
  (``lab_field``), differentiable in the observation point, so that their gradient gives a
  force on each moment.

Like ``magnetic``, this module imports nothing from scallop, and JAX and magpylib-jax only
inside its functions.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

TIMINGS = ("square", "linear", "smooth")
SOURCE_KINDS = ("dipole", "sphere", "cuboid", "cylinder", "circle")
#: Points within this fraction of a source's size from its symmetry axis are moved this far
#: off it: magpylib-jax's axisymmetric kernels (circle, cylinder) work in cylindrical
#: coordinates and their derivatives are NaN on the axis itself. The field moves by about
#: this fraction (1e-9 relative: the cylinder's kernel loses digits in its off-axis
#: derivatives closer than that, 2e-8 relative at 1e-9, 1e-2 at 1e-12).
AXIS_OFFSET = 1e-9


# --- uniform waveforms -------------------------------------------------------------------

def swing(t, period_s, opening_fraction, timing: str):
    """The stroke s(t) in [0, 1] of an oscillation with period T and opening fraction d.

    ``square``: 1 for t mod T in [0, dT), 0 after (the paper's square wave; the switching
    instants dT, T, ... are discontinuities the solver must step onto). ``linear``: from 0
    to 1 at a constant rate over [0, dT), back over [dT, T) (a field turned at two constant
    rates: slow opening, fast closing for d > 1/2). ``smooth``: the linear ramps through the
    quintic smoothstep 6u^5 - 15u^4 + 10u^3, C2 in t (suits inertial runs and gradients)."""
    import jax.numpy as jnp

    p = jnp.mod(t, period_s) / period_s
    opening = p < opening_fraction
    if timing == "square":
        return jnp.where(opening, 1.0, 0.0)
    u = jnp.where(opening, p / opening_fraction, 1.0 - (p - opening_fraction)
                  / (1.0 - opening_fraction))
    if timing == "linear":
        return u
    if timing == "smooth":
        return u**3 * (10.0 + u * (-15.0 + 6.0 * u))
    raise ValueError(f"timing must be one of {TIMINGS}, got {timing!r}")


def oscillating_field(t, magnitude_T, angle_from_rad, angle_to_rad, period_s,
                      opening_fraction, timing: str):
    """B(t) = |B| (cos psi, sin psi), psi = psi_from + (psi_to - psi_from) s(t) [T]: a field
    of fixed magnitude whose direction swings between two angles with the stroke ``swing``."""
    import jax.numpy as jnp

    psi = angle_from_rad + (angle_to_rad - angle_from_rad) * swing(
        t, period_s, opening_fraction, timing)
    return magnitude_T * jnp.stack([jnp.cos(psi), jnp.sin(psi)])


def rotating_field(t, magnitude_T, frequency_Hz, phase_rad):
    """B(t) = |B| (cos(2 pi f t + phase), sin(...)) [T]; f > 0 turns counter-clockwise."""
    import jax.numpy as jnp

    psi = 2.0 * jnp.pi * frequency_Hz * t + phase_rad
    return magnitude_T * jnp.stack([jnp.cos(psi), jnp.sin(psi)])


def fourier_field(t, period_s, mean_T, cos_T, sin_T):
    """B(t) = mean + sum_k [cos_k cos(k w t) + sin_k sin(k w t)], w = 2 pi / T [T].

    ``mean_T`` (2,); ``cos_T``, ``sin_T`` (K, 2), harmonic k = 1..K, columns (B_x, B_y)."""
    import jax.numpy as jnp

    k = jnp.arange(1, jnp.shape(cos_T)[0] + 1)
    phase = 2.0 * jnp.pi * k * t / period_s
    return (jnp.asarray(mean_T) + jnp.cos(phase) @ jnp.asarray(cos_T)
            + jnp.sin(phase) @ jnp.asarray(sin_T))


def uniform(field_at_t):
    """field(t, points) of a uniform field, from B(t) (2,) [T]: the same B at every point."""
    import jax.numpy as jnp

    def field(t, points_m):
        return jnp.broadcast_to(field_at_t(t), jnp.shape(points_m))

    return field


# --- sources in the lab ------------------------------------------------------------------

class Source(NamedTuple):
    """One source placed in the lab, as arrays (its kind is static, kept apart)."""

    position_m: object  #: (3,) centre [m]; the plane of motion is z = 0
    rotation: object  #: (3, 3) source frame -> lab (its columns: the source's axes in the lab)
    size_m: object  #: sphere, circle (1,) diameter; cuboid (3,) sides; cylinder (2,)
    #: (diameter, height); dipole: unused (0,) [m]
    strength: object  #: dipole (3,) moment [A m^2]; magnets (3,) polarization J = mu0 M [T];
    #: circle (1,) current [A], counter-clockwise about the source's z axis; in the source frame


def axis_rotation(axis) -> np.ndarray:
    """(3, 3) the rotation taking z to the unit vector along ``axis`` by the shortest turn
    (Rodrigues): the source frame of a loop or cylinder whose axis is ``axis`` in the lab."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    z = np.array([0.0, 0.0, 1.0])
    c = float(z @ a)
    if c < -1.0 + 1e-15:  # antiparallel: half a turn about x
        return np.diag([1.0, -1.0, -1.0])
    v = np.cross(z, a)
    vx = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return np.eye(3) + vx + vx @ vx / (1.0 + c)


def _off_axis(local, size):
    """Points within AXIS_OFFSET * size of the source's z axis, moved that far off it."""
    import jax.numpy as jnp

    delta = AXIS_OFFSET * size
    near = local[:, 0] ** 2 + local[:, 1] ** 2 < delta**2
    return local.at[:, 0].set(jnp.where(near, local[:, 0] + delta, local[:, 0]))


def source_field(kind: str, source: Source, points_m):
    """B [T] of one source at points (M, 3) [m] in the lab, (M, 3)."""
    import jax.numpy as jnp
    from magpylib_jax.core import kernels

    rot = jnp.asarray(source.rotation)
    local = (jnp.asarray(points_m) - jnp.asarray(source.position_m)) @ rot  # R^T (r - p)
    size, strength = jnp.asarray(source.size_m), jnp.asarray(source.strength)
    if kind == "dipole":
        b = kernels.dipole_bfield(local, strength)
    elif kind == "sphere":
        b = kernels.magnet_sphere_bfield(local, size[0], strength)
    elif kind == "cuboid":
        b = kernels.magnet_cuboid_bfield(local, size, strength)
    elif kind == "cylinder":
        b = kernels.magnet_cylinder_bfield(_off_axis(local, size[0]), size, strength)
    elif kind == "circle":
        b = kernels.current_circle_bfield(_off_axis(local, size[0]), size[0], strength[0])
    else:
        raise ValueError(f"source kind must be one of {SOURCE_KINDS}, got {kind!r}")
    return b @ rot.T  # back to the lab: R B_local


def lab_field(kinds: tuple[str, ...], sources: tuple[Source, ...], weights=None):
    """field(t, points) of sources in the lab, in the plane of motion z = 0: (N, 2) [m] ->
    (B_x, B_y) (N, 2) [T].

    ``weights``, if given, is a function of t returning one factor per source (a coil's
    current waveform: the field is linear in each source's strength); else every source is
    constant."""
    import jax.numpy as jnp

    def field(t, points_m):
        points = jnp.concatenate([points_m, jnp.zeros_like(points_m[:, :1])], axis=1)
        w = None if weights is None else weights(t)
        total = jnp.zeros_like(points)
        for j, (kind, source) in enumerate(zip(kinds, sources)):
            b = source_field(kind, source, points)
            total = total + (b if w is None else w[j] * b)
        return total[:, :2]

    return field
