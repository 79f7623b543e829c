"""Central finite differences of the simulator's own settled metrics: the independent check of
the sensitivities (another code path: the production integrator in physical time, with a
balanced closing torque root-solved afresh at every perturbed point)."""

from __future__ import annotations

import numpy as np

from scallop.analysis.sensitivity import METRICS, cycle_metrics
from scallop.model.solve import IMPLICIT
from scallop.params import RunParams
from scallop.simulation.closing import balanced_tau_close
from scallop.simulation.runs import simulate

#: Tolerances of the finite-difference runs: the metric's integration error (~1e-12
#: relative) divided by the step (1e-4 relative) stays far below the 1e-5 asked of the check.
FD_SOLVER = {"solver.rtol": 1e-12, "solver.atol": 1e-14}
AD_SOLVER = {"solver.rtol": 1e-11, "solver.atol": 1e-13}
STEP = 1e-4  #: relative finite-difference step: truncation error ~ STEP^2 = 1e-8
RTOL = 1e-5
#: The metrics' integration noise under FD_SOLVER (relative), what a difference of two runs a
#: step apart carries: an explicit method's ~1e-12; an implicit one's chord iterations stop
#: at the step's tolerance, so a heaved four-link filament's metrics (Kvaerno5) move by up to
#: 4e-11 between the two runs, with the compiler's rounding. Ten times that, and a tenth of
#: RTOL, fix the metric's own scale below.
NOISE = {"explicit": 1e-12, "implicit": 1e-10}

#: A metric along the net direction of motion, and its part along the body axis: the first's
#: derivative is the projection of dc's derivative on the direction of motion, which nearly
#: cancels where the direction turns with the parameter (a chain's lengths, mu_inf) while dc's
#: own derivative, at least its axial part, is large; its error is then that of dc's.
ALONG_THE_AXIS = {"settled_speed_m_per_s": "axial_speed_m_per_s",
                  "displacement_per_cycle_m": "axial_displacement_per_cycle_m",
                  "efficiency_m_per_J": "axial_efficiency_m_per_J"}


def simulated_metrics(params: RunParams) -> np.ndarray:
    """The metrics by the simulator, re-balancing the closing torque tightly (a loose root
    would put its own error, divided by the step, into the difference)."""
    tau = None
    if getattr(params.drive, "tau_close_N_m", None) == "balanced":
        tau = balanced_tau_close([params], xtol_rel=1e-14)[0][0]
    traj = simulate(params, tau_close_N_m=tau)
    assert traj.status == "ok"
    return np.array([cycle_metrics(traj)[m] for m in METRICS])


def central_differences(params: RunParams, keys) -> dict[str, np.ndarray]:
    """d(METRICS)/d(key) by central differences of STEP relative."""
    out = {}
    for key in keys:
        section, name = key.split(".")
        value = getattr(getattr(params, section), name)
        h = STEP * abs(value)
        up = simulated_metrics(params.with_overrides({key: value + h}))
        down = simulated_metrics(params.with_overrides({key: value - h}))
        out[key] = (up - down) / (2 * h)
    return out


def compared_metrics(sens, metrics=None) -> list[str]:
    """The metrics of METRICS to compare: ``metrics`` (default: every one this run has, i.e.
    not zero, unlike a pinned end's thrust of a free swimmer, which has nothing to
    differentiate)."""
    return [m for m in METRICS if (m in metrics if metrics else sens.values[m] != 0)]


def check_against_differences(sens, fd, metrics=None) -> float:
    """The worst error of the derivatives against the differences, relative to the larger of
    the difference itself, the metric's own scale |value / parameter| times the differences'
    noise (NOISE over the step: 1e-8 of that scale for an explicit method) over a tenth of
    RTOL, and, for a metric along the direction of motion, the derivative of its axial part
    (ALONG_THE_AXIS); over ``compared_metrics``."""
    worst = 0.0
    names = compared_metrics(sens, metrics)
    rows = [METRICS.index(m) for m in names]
    values = np.abs([sens.values[m] for m in names])
    noise = NOISE["implicit" if sens.params.solver.method in IMPLICIT else "explicit"]
    for key, full in fd.items():
        column = np.asarray(full)[rows]
        ad = np.array([sens.derivatives[m][key] for m in names])
        axial = np.array([abs(full[METRICS.index(ALONG_THE_AXIS.get(m, m))])
                          for m in names])
        scale = np.maximum(noise / STEP / (RTOL / 10) * values / abs(sens.parameters[key]),
                           axial)
        # Derivatives equal both ways (zero, for a metric that barely moves) agree whatever
        # the scale.
        with np.errstate(invalid="ignore", divide="ignore"):
            error = np.where(ad == column, 0.0,
                             np.abs(ad - column) / np.maximum(np.abs(column), scale))
        worst = max(worst, float(error.max()))
        assert np.all(error <= RTOL), (key, dict(zip(names, error)))
    return worst
