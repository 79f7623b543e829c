"""The square wave's stroke count against numpy's binary search, at the switching instants
themselves and one rounding step either side (where a step that ends on a switch reads it)."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from scallop.drives.square_wave import count_passed


@pytest.mark.parametrize("size", [1, 3, 8, 16, 64, 256])
def test_count_passed_is_searchsorted_at_and_beside_every_switch(size):
    rng = np.random.default_rng(size)
    filled = [size, max(size // 2, 1), max(size - 3, 0)]  # full rows, half, +inf padded
    ts = np.full((len(filled), size), np.inf)
    for row, count in enumerate(filled):
        ts[row, :count] = np.sort(rng.uniform(0.0, 100.0, count))
    switches = ts[np.isfinite(ts)]
    t = np.concatenate([switches, np.nextafter(switches, -np.inf),
                        np.nextafter(switches, np.inf), [0.0, -1.0, 100.0, 1e300]])
    counted = np.asarray(jax.vmap(lambda x: count_passed(jnp.asarray(ts), x))(jnp.asarray(t)))
    expected = np.stack([np.searchsorted(row, t, side="right") for row in ts], axis=1)
    np.testing.assert_array_equal(counted, expected)
