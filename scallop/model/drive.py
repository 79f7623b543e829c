"""Actuation: the paper's square-wave torque, and an imposed reciprocal gait.

Both are pure functions of time; ``motion`` closes the equations of motion with them
(docs/physics.md, drives).
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array


class SquareWave(NamedTuple):
    """+tau_open while opening, -tau_close while closing."""

    switch_times_s: Array  #: (j,) sorted switching instants [s], padded with +inf
    tau_open_N_m: Array
    tau_close_N_m: Array


def switch_times(period_s: float, opening_fraction: float, t_end_s: float, size: int) -> np.ndarray:
    """The switching instants d T, T, T + d T, 2 T, ... up to t_end, padded to ``size`` with +inf.

    A fixed ``size`` lets one compiled solver serve runs with different periods."""
    count = 2 * (int(np.floor(t_end_s / period_s)) + 1)
    k = np.arange(count) // 2
    t = period_s * (k + np.where(np.arange(count) % 2 == 0, opening_fraction, 1.0))
    t = t[t < t_end_s]
    if t.size > size:
        raise ValueError(f"{t.size} switches do not fit in {size}")
    return np.concatenate([t, np.full(size - t.size, np.inf)])


def square_wave_torque(wave: SquareWave, t: Array) -> Array:
    """Actuation torque at time t [N m].

    The stroke is read off the count of switching instants passed, which are the very values
    the step-size controller steps onto (``jump_ts``), so a step that ends just before a
    switch never sees the next stroke's torque through rounding."""
    passed = jnp.searchsorted(wave.switch_times_s, t, side="right", method="compare_all")
    return jnp.where(passed % 2 == 0, wave.tau_open_N_m, -wave.tau_close_N_m)


class Gait(NamedTuple):
    """Imposed alpha(t): quintic smoothstep up over d T, down over (1 - d) T."""

    period_s: Array
    opening_fraction: Array
    alpha_min_rad: Array
    alpha_max_rad: Array


def _smoothstep(u: Array) -> Array:
    """6u^5 - 15u^4 + 10u^3: 0 to 1 with zero first and second derivatives at both ends."""
    return u**3 * (10.0 + u * (-15.0 + 6.0 * u))


def gait_angle(gait: Gait, t: Array) -> Array:
    """alpha(t) [rad]."""
    d = gait.opening_fraction
    phase = jnp.mod(t, gait.period_s) / gait.period_s
    rising = _smoothstep(jnp.clip(phase / d, 0.0, 1.0))
    falling = 1.0 - _smoothstep(jnp.clip((phase - d) / (1.0 - d), 0.0, 1.0))
    shape = jnp.where(phase < d, rising, falling)
    return gait.alpha_min_rad + (gait.alpha_max_rad - gait.alpha_min_rad) * shape


def gait_motion(gait: Gait, t: Array) -> tuple[Array, Array, Array]:
    """(alpha [rad], alphadot [rad/s], alphaddot [rad/s^2]) at time t, derivatives exact."""

    def angle_and_rate(time):
        return jax.jvp(lambda tt: gait_angle(gait, tt), (time,), (jnp.ones_like(time),))

    (alpha, rate), (_, accel) = jax.jvp(angle_and_rate, (t,), (jnp.ones_like(t),))
    return alpha, rate, accel
