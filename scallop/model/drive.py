"""Actuation: square-wave and smooth torques at the joints, as pure functions of time.

Imposed gaits (the joint angles as functions of time) are in ``gaits``; ``motion`` closes the
equations of motion with either (docs/physics.md, drives; docs/chain.md).
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array, lax


class SquareWave(NamedTuple):
    """At each joint j: +tau_open while opening, -tau_close while closing."""

    switch_times_s: Array  #: (J, j) sorted switching instants of each joint [s], +inf padded
    initial_stroke: Array  #: (J,) 0 if joint j opens at t = 0, 1 if it closes
    tau_open_N_m: Array  #: (J,)
    tau_close_N_m: Array  #: (J,)


def joint_switch_times(period_s: float, opening_fraction: float, phase: float,
                       t_end_s: float) -> tuple[np.ndarray, int]:
    """The switching instants in (0, t_end) of a wave delayed by ``phase`` of a period, and
    its stroke at t = 0 (0 opening, 1 closing). Without delay: d T, T, T + d T, 2 T, ..."""
    count = 2 * (int(np.floor(t_end_s / period_s)) + 2)
    k = np.arange(count) // 2 - 1
    t = period_s * (k + phase + np.where(np.arange(count) % 2 == 0, opening_fraction, 1.0))
    t = t[(t > 0) & (t < t_end_s)]
    start = (1.0 - phase) % 1.0  # phase of the wave at t = 0
    return t, int(not start < opening_fraction)


def switch_times(period_s: float, opening_fraction: float, t_end_s: float, size: int) -> np.ndarray:
    """The switching instants d T, T, T + d T, 2 T, ... up to t_end, padded to ``size`` with +inf.

    A fixed ``size`` lets one compiled solver serve runs with different periods."""
    t, _ = joint_switch_times(period_s, opening_fraction, 0.0, t_end_s)
    return pad_times(t, size)


def pad_times(t: np.ndarray, size: int) -> np.ndarray:
    if t.size > size:
        raise ValueError(f"{t.size} switches do not fit in {size}")
    return np.concatenate([t, np.full(size - t.size, np.inf)])


def count_passed(ts: Array, t: Array) -> Array:
    """(J,) how many of each row's sorted instants ``ts`` (J, n) are <= t, as
    ``searchsorted(side="right")`` counts them, by the same exact comparisons: every b-th
    instant (b about sqrt n) is compared first, which finds the block of b that holds t, then
    that block's. At N = 5 (4 joints of 256 padded instants) 32 comparisons a joint instead of
    256 take 90 instead of 270 ns."""
    n = ts.shape[-1]
    b = 1 << ((n.bit_length() - 1) // 2)  # 16 for n = 256
    ts = jnp.pad(ts, ((0, 0), (0, -n % b)), constant_values=jnp.inf)
    blocks = jnp.sum(ts[:, ::b] <= t, axis=-1)  # blocks whose first instant is passed
    start = jnp.maximum(blocks - 1, 0) * b
    last = jax.vmap(lambda row, s: lax.dynamic_slice(row, (s,), (b,)))(ts, start)
    return start + jnp.sum(last <= t, axis=-1)


def square_wave_torque(wave: SquareWave, t: Array) -> Array:
    """(J,) actuation torque of each joint at time t [N m].

    The stroke is read off the count of switching instants passed, which are the very values
    the step-size controller steps onto (``jump_ts``), so a step that ends just before a
    switch never sees the next stroke's torque through rounding."""
    passed = count_passed(wave.switch_times_s, t)
    opening = (passed + wave.initial_stroke) % 2 == 0
    return jnp.where(opening, wave.tau_open_N_m, -wave.tau_close_N_m)


class SmoothWave(NamedTuple):
    """The smooth torque of ``params.SmoothTorqueDrive``, the same at every joint."""

    period_s: Array  #: ()
    opening_fraction: Array  #: () d
    smoothing_fraction: Array  #: () tanh edge width s [fraction of the period]
    tau_open_N_m: Array  #: (J,)
    tau_close_N_m: Array  #: (J,)
    cos_N_m: Array  #: (H,) cosine amplitudes of harmonics 1..H
    sin_N_m: Array  #: (H,)


#: Periodic images of each opening window summed in the smooth wave (params.SMOOTHING_MAX).
IMAGES = (-1.0, 0.0, 1.0)


def smooth_wave_torque(wave: SmoothWave, t: Array) -> Array:
    """(J,) torque at time t [N m]: tau_open S - tau_close (1 - S) + the harmonics, S the
    smoothed indicator of the opening stroke (mean d). Smooth in t and in every parameter,
    so the step-size controller needs no switching instants."""
    phase = jnp.mod(t / wave.period_s, 1.0)
    d, s = wave.opening_fraction, wave.smoothing_fraction
    opening = sum(0.5 * (jnp.tanh((phase + m) / s) - jnp.tanh((phase + m - d) / s))
                  for m in IMAGES)
    k = jnp.arange(1, wave.cos_N_m.shape[0] + 1)
    angle = 2.0 * jnp.pi * k * t / wave.period_s
    harmonics = jnp.sum(wave.cos_N_m * jnp.cos(angle) + wave.sin_N_m * jnp.sin(angle))
    return wave.tau_open_N_m * opening - wave.tau_close_N_m * (1.0 - opening) + harmonics


def joint_torque(kind: str, drive, t: Array) -> Array:
    """(J,) the torque drive ``kind`` ('torque' or 'smooth_torque') imposes at time t [N m]."""
    return square_wave_torque(drive, t) if kind == "torque" else smooth_wave_torque(drive, t)
