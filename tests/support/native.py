"""Whole runs on both backends, compared: what the native backend promises of every kind it
takes (the same status, closing torque, final instant, displacement and last cycle start's
state within AGREEMENT, or within the JAX path's own integration error where that is
larger), and the one-line refusal where it takes none."""

from __future__ import annotations

import numpy as np
import pytest

from scallop.analysis.metrics import run_metrics
from scallop.core.errors import ParameterError
from scallop.params import RunParams
from scallop.simulation import backend
from scallop.simulation.runs import simulate

#: The agreement asked of the native path (relative): far below the solver's tolerance.
AGREEMENT = 1e-8
#: The JAX path's own integration error is its change with the tolerances divided by this.
TIGHTER = 100


def _differences(params: RunParams, a, b) -> tuple[float, float, float]:
    """(final instant, displacement, last cycle start's configuration) relative differences
    of two runs of ``params``."""
    length = params.geometry.per_link("length")[0]
    d_a, d_b = (run_metrics(t)["displacement_m"] for t in (a, b))
    n = params.geometry.links + 2
    unit = np.concatenate([np.full(2, length), np.ones(n - 2)])  # positions, angles
    y_a, y_b = a.cycle_states.q[-1], b.cycle_states.q[-1]
    return (abs(a.t_final_s - b.t_final_s) / b.t_final_s,
            abs(d_a - d_b) / max(d_b, 1e-3 * length),
            float(np.max(np.abs(y_a - y_b) / np.maximum(np.abs(y_b), unit))))


def check_backends(params: RunParams, name: str) -> str:
    """Run ``params`` on both backends and assert they agree; where the native backend
    cannot run it before any work, assert that 'auto' falls back to JAX and 'native' is
    refused in one line naming solver.backend. Returns 'compared' or 'refused'."""
    if backend.check(params.with_overrides({"solver.backend": "auto"})) == "jax" and (
            params.geometry.links <= backend.AUTO_NATIVE_MAX_LINKS):
        with pytest.raises(ParameterError, match="solver.backend") as caught:
            backend.check(params.with_overrides({"solver.backend": "native"}))
        assert "\n" not in str(caught.value)
        return "refused"
    runs = {b: simulate(params.with_overrides({"solver.backend": b})) for b in ("jax", "native")}
    theirs, ours = runs["jax"], runs["native"]
    assert ours.params.solver.backend == "native" and ours.status == theirs.status != "failed"
    if theirs.tau_close_N_m is not None:
        assert abs(ours.tau_close_N_m - theirs.tau_close_N_m) <= (
            AGREEMENT * abs(theirs.tau_close_N_m))
    # The two backends round differently (libmvec, the order of sums). Where a run amplifies
    # rounding (a collision instant of links that close slowly, an ill-conditioned
    # displacement) they may then differ by more than AGREEMENT, but not by more than the
    # JAX path's own integration error: its change at tolerances TIGHTER times smaller.
    # (One ulp more of an initial angle, a single sample of that amplification, moved the
    # slow collision's instant by 3e-8 to 1.3e-6 with the sign and the compiler's rounding.)
    solver = params.solver
    tight = simulate(params.with_overrides({
        "solver.backend": "jax", "solver.rtol": solver.rtol / TIGHTER,
        "solver.atol": solver.atol / TIGHTER}), tau_close_N_m=theirs.tau_close_N_m)
    bounds = [max(AGREEMENT, d) for d in _differences(params, tight, theirs)]
    assert ours.cycle_times_s.shape == theirs.cycle_times_s.shape
    found = _differences(params, ours, theirs)
    assert all(f <= b for f, b in zip(found, bounds)), (name, found, bounds)
    return "compared"
