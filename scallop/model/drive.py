"""Actuation: square-wave torques at the joints, as pure functions of time.

Imposed gaits (the joint angles as functions of time) are in ``gaits``; ``motion`` closes the
equations of motion with either (docs/physics.md, drives; docs/chain.md).
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array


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


def square_wave_torque(wave: SquareWave, t: Array) -> Array:
    """(J,) actuation torque of each joint at time t [N m].

    The stroke is read off the count of switching instants passed, which are the very values
    the step-size controller steps onto (``jump_ts``), so a step that ends just before a
    switch never sees the next stroke's torque through rounding."""
    passed = jax.vmap(lambda ts: jnp.searchsorted(ts, t, side="right", method="compare_all"))(
        wave.switch_times_s)
    opening = (passed + wave.initial_stroke) % 2 == 0
    return jnp.where(opening, wave.tau_open_N_m, -wave.tau_close_N_m)
