"""Sensitivities of a run's settled metrics to its parameters, by forward-mode differentiation
through the solver.

The settled metrics (speed, axial displacement, actuation work and fluid dissipation per
cycle, and the efficiency: displacement per dissipated energy) depend on the states at the
cycle starts k T only. The solve is carried out in the rescaled time s, cycle k being
[k, k + 1] with its opening stroke on [k, k + 1/2] and its closing stroke on [k + 1/2, k + 1]:

    t(s) = T (k + 2 d (s - k))               while opening,
    t(s) = T (k + d + 2 (1 - d) (s - k - 1/2)) while closing,    dy/ds = (dt/ds) f(t(s), y).

The period T and the opening fraction d then enter the vector field smoothly (through dt/ds
and t(s)), while the stroke switches and the cycle starts sit at fixed s: no jump term has to
be added to d/dT or d/dd, and the derivative of the discretised solution is that of the
solution to the solver's tolerance. The vector field is the simulator's
(``model.motion.vector_field``) and the solver, step-size control and collision event are its
set-up (``model.integrate.solver_setup``), under diffrax's ``ForwardMode``; with about ten
parameters, forward mode (one batched tangent per parameter) is the natural choice.

The smooth torque wave (``smooth_torque``) has no switches and is smooth in d: only the
period is rescaled, t = T s, dy/ds = T f(T s, y), its wave read at s.

A balanced closing torque tau_c(p) makes the gait periodic: r(tau_c, p) = alpha(2 T) - alpha(T)
= 0. Its derivative follows from the implicit function theorem, d tau_c / d p = -(dr/dp) /
(dr/d tau_c), with r differentiated through a two-period solve of the same kind; the metrics'
derivatives are the total ones, through tau_c.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from ..model import jaxconfig  # noqa: F401  (float64)
from ..model.chain import Chain
from ..model.drive import SmoothWave, SquareWave
from ..model.fluid import Medium, Quadrature, resistance
from ..model.gaits import Polygon
from ..model.integrate import solver_setup
from ..model.motion import (
    DISSIPATED,
    PROGRAM_KINDS,
    TORQUE_KINDS,
    WORK,
    Model,
    Spec,
    state_scale,
    vector_field,
)
from ..model.simulation import SimulationError, Trajectory, initial_state, resolve_tau_close
from ..params import TORQUE_DRIVES, RunParams

GEOMETRY_KEYS = ("geometry.length_1_m", "geometry.length_2_m", "geometry.thickness_1_m",
                 "geometry.thickness_2_m", "geometry.mass_1_kg", "geometry.mass_2_kg",
                 "geometry.wave_number_per_m")
FLUID_KEYS = ("fluid.mu0_Pa_s", "fluid.n", "fluid.lambda_s", "fluid.mu_inf_Pa_s")
DRIVE_KEYS = {
    "torque": ("drive.period_s", "drive.opening_fraction", "drive.tau_open_N_m",
               "drive.tau_close_N_m"),
    "prescribed": ("drive.period_s", "drive.opening_fraction", "drive.alpha_min_rad",
                   "drive.alpha_max_rad"),
    # The first four at the square wave's places, so that the closing torque is full[7].
    "smooth_torque": ("drive.period_s", "drive.opening_fraction", "drive.tau_open_N_m",
                      "drive.tau_close_N_m", "drive.smoothing_fraction", "drive.cos_1_N_m",
                      "drive.sin_1_N_m", "drive.cos_2_N_m", "drive.sin_2_N_m"),
}
#: The smooth wave's alpha extremes are read off this many instants of the last period.
SMOOTH_SAMPLES = 64
#: The settled metrics, units in the names, in the order of the derivative arrays.
METRICS = ("settled_speed_m_per_s", "axial_displacement_per_cycle_m", "energy_per_cycle_J",
           "dissipated_per_cycle_J", "efficiency_m_per_J")
#: Also differentiated, for constraints on a stroke: the closing torque used (a function of
#: the others when balanced), and alpha at the end of the last opening stroke and of the last
#: closing stroke (where a square-wave stroke turns: its largest and smallest opening, to
#: within the links' inertial overshoot; for the smooth wave, the largest and smallest of
#: SMOOTH_SAMPLES instants of the last period).
STROKE = ("tau_close_N_m", "alpha_opened_rad", "alpha_closed_rad")


def parameter_keys(params: RunParams) -> tuple[str, ...]:
    """Every parameter the metrics of ``params`` can be differentiated by: fluid, drive and
    geometry. A balanced or zero-mean closing torque is a function of the others, not a
    parameter."""
    kind = params.drive.kind
    drive = DRIVE_KEYS[kind]
    if kind in TORQUE_KINDS and isinstance(params.drive.tau_close_N_m, str):
        drive = tuple(k for k in drive if k != "drive.tau_close_N_m")
    return FLUID_KEYS + drive + GEOMETRY_KEYS


def parameter_values(params: RunParams, tau_close_N_m: float | None) -> dict[str, float]:
    """The value of every differentiable parameter (all of DRIVE_KEYS of the kind), with the
    closing torque actually used."""
    tree = params.to_dict()
    keys = FLUID_KEYS + DRIVE_KEYS[params.drive.kind] + GEOMETRY_KEYS
    values = {}
    for key in keys:
        section, name = key.split(".")
        values[key] = tree[section][name]
    if params.drive.kind in TORQUE_KINDS:
        values["drive.tau_close_N_m"] = float(tau_close_N_m)
    return {k: float(v) for k, v in values.items()}


def cycle_metrics(traj: Trajectory) -> dict[str, float]:
    """The settled metrics of METRICS from a simulated run's cycle starts, by the rules of
    ``analysis.metrics.run_metrics`` (the first ``settle_cycles`` cycles are transient)."""
    states = traj.cycle_states
    cycles = states.shape[0] - 1
    skip = traj.params.solver.settle_cycles if cycles > traj.params.solver.settle_cycles else 0
    theta0 = traj.params.initial.theta_rad
    along = states[:, :2] @ np.array([math.cos(theta0), math.sin(theta0)])
    count = cycles - skip
    per_cycle = (along[-1] - along[skip]) / count
    dissipated = (states[-1, DISSIPATED] - states[skip, DISSIPATED]) / count
    return {
        "settled_speed_m_per_s": per_cycle / traj.params.drive.period_s,
        "axial_displacement_per_cycle_m": per_cycle,
        "energy_per_cycle_J": (states[-1, WORK] - states[skip, WORK]) / count,
        "dissipated_per_cycle_J": dissipated,
        "efficiency_m_per_J": per_cycle / dissipated,
    }


# --- the differentiable solve ------------------------------------------------------------


def rescaled_field(kind: str):
    """The simulator's vector field in the rescaled time s (module docstring).

    args: (model, drive, scale, period [s], opening fraction). A torque drive's switching
    instants are given in s (half-integers), so its torque is read at s; an imposed gait is
    read at t(s). floor(2 s) counts the switches passed exactly as the torque's own rule
    does, including at the instants just before and after a switch the controller steps to."""
    # The Carreau law whatever n: derivatives in n must see it even at n = 1 (two links).
    field = vector_field(Spec(PROGRAM_KINDS[kind], "carreau", "inertial"))

    def rescaled(s, ys, args):
        model, drive, scale, period, d = args
        if kind == "smooth_torque":  # smooth in d: only the period is rescaled, t = T s,
            return period * field(s, ys, (model, drive, scale))  # the wave read at s
        stroke = jnp.floor(2.0 * s)
        opening = jnp.mod(stroke, 2.0) == 0.0
        cycle = jnp.floor(stroke / 2.0)
        u = s - cycle
        rate = period * jnp.where(opening, 2.0 * d, 2.0 * (1.0 - d))
        t = period * (cycle + jnp.where(opening, 2.0 * d * u, d + 2.0 * (1.0 - d) * (u - 0.5)))
        return rate * field(s if kind == "torque" else t, ys, (model, drive, scale))

    return rescaled


class GradKey(NamedTuple):
    """What fixes a compiled sensitivity program."""

    kind: str
    method: str
    max_steps: int
    nodes: int
    n_jump: int  #: padded switch count (half-integers in s)
    wrt: tuple[int, ...]  #: indices of the differentiated parameters in the full vector
    closing: str  #: 'given', 'balanced' (implicit function theorem) or 'zero_mean' (a formula)


def _assemble(kind: str, nodes: int, full, switches):
    """(model, drive, period, opening fraction) from the full parameter vector, ordered as
    FLUID_KEYS + DRIVE_KEYS[kind] + GEOMETRY_KEYS."""
    mu0, n, lam, mu_inf, period, d, a, b = (full[i] for i in range(8))
    first = 4 + len(DRIVE_KEYS[kind])  # the geometry follows the drive
    length_1, length_2, thick_1, thick_2, mass_1, mass_2, k = (full[i]
                                                               for i in range(first, first + 7))
    length = jnp.stack([length_1, length_2])
    chain = Chain.build(length, jnp.stack([thick_1, thick_2]), jnp.stack([mass_1, mass_2]),
                        length * k)  # square plates: width = length
    medium = Medium(mu0, n, lam, mu_inf, jnp.asarray(2.0))
    model = Model(chain, medium, resistance(medium, chain), Quadrature.gauss_legendre(nodes))
    if kind == "torque":
        drive = SquareWave(switches[None, :], jnp.zeros(1, dtype=int), a[None], b[None])
    elif kind == "smooth_torque":
        drive = SmoothWave(jnp.ones(()), d, full[8], a[None], b[None], full[jnp.array([9, 11])],
                           full[jnp.array([10, 12])])  # in s: its period is 1
    else:
        # The two-link gait: up from alpha_min (a) to alpha_max (b) over d T, back over the rest.
        drive = Polygon(period, jnp.stack([a, b])[:, None], jnp.stack([d, jnp.ones_like(d)]),
                        jnp.asarray(1.0))
    return model, drive, period, d


def _cycle_states(key: GradKey, full, y0, save_s, n_cycles, rtol, atol):
    """States (real units) at the cycle starts ``save_s`` (in s) and the solver's result."""
    import diffrax

    switches = 0.5 * jnp.arange(1, key.n_jump + 1, dtype=float)
    if key.kind == "smooth_torque":  # smooth: nothing to step onto
        switches = jnp.full(key.n_jump, jnp.inf)
    model, drive, period, d = _assemble(key.kind, key.nodes, full, switches)
    if key.kind == "prescribed":
        y0 = y0.at[3].set(drive.vertices_rad[0, 0])
    scale = state_scale(model)
    solver, controller, event = solver_setup(key.method, rtol, atol, switches)
    sol = diffrax.diffeqsolve(
        diffrax.ODETerm(rescaled_field(key.kind)), solver, t0=0.0, t1=n_cycles, dt0=None,
        y0=y0 / scale, args=(model, drive, scale, period, d),
        saveat=diffrax.SaveAt(ts=save_s), stepsize_controller=controller, event=event,
        max_steps=key.max_steps, throw=False, adjoint=diffrax.ForwardMode(),
    )
    return sol.ys * scale, sol.result


def _balance_residual(key: GradKey, full, y0, rtol, atol):
    """alpha(2 T) - alpha(T) [rad]: zero for the balanced closing torque."""
    ys, _ = _cycle_states(key, full, y0, jnp.array([1.0, 2.0]), 2.0, rtol, atol)
    return ys[1, 3] - ys[0, 3]


def _metrics(key: GradKey, full, y0, skip, n_cycles, theta0, rtol, atol):
    """METRICS then STROKE, and the solver's result."""
    smooth = key.kind == "smooth_torque"
    last = n_cycles - 1.0 + jnp.arange(SMOOTH_SAMPLES) / SMOOTH_SAMPLES if smooth else jnp.stack(
        [n_cycles - 0.5])
    save = jnp.concatenate([skip[None], last, n_cycles[None]])
    ys, result = _cycle_states(key, full, y0, save, n_cycles, rtol, atol)
    start, end = ys[0], ys[-1]
    opened, closed = (jnp.max(ys[1:-1, 3]), jnp.min(ys[1:-1, 3])) if smooth else (ys[1, 3], end[3])
    along = jnp.stack([start[:2], end[:2]]) @ jnp.stack([jnp.cos(theta0), jnp.sin(theta0)])
    count = n_cycles - skip
    per_cycle = (along[1] - along[0]) / count
    dissipated = (end[DISSIPATED] - start[DISSIPATED]) / count
    closing = full[7] if key.kind in TORQUE_KINDS else jnp.zeros(())  # a gait has no torque rule
    values = jnp.stack([per_cycle / full[4], per_cycle, (end[WORK] - start[WORK]) / count,
                        dissipated, per_cycle / dissipated, closing, opened, closed])
    return values, result


@lru_cache(maxsize=16)
def _program(key: GradKey):
    """Jitted (full, y0, skip, n_cycles, theta0, rtol, atol) -> (metrics, Jacobian (metric,
    wrt), solver result). For a balanced key, full[7] (the closing torque) must be the
    balanced root; its dependence on the others enters by the implicit function theorem."""
    close, d_index, open_index = 7, 5, 6  # closing torque, opening fraction, opening torque

    def run(full, y0, skip, n_cycles, theta0, rtol, atol):
        wrt = jnp.array(key.wrt)


        @jax.custom_jvp
        def _balanced(free, tau):
            return tau

        @_balanced.defjvp
        def _balanced_jvp(primals, tangents):
            free, tau = primals
            dfree, _ = tangents

            def residual(f, t):
                return _balance_residual(key, full.at[wrt].set(f).at[close].set(t), y0,
                                         rtol, atol)

            _, dr_dp = jax.jvp(lambda f: residual(f, tau), (free,), (dfree,))
            _, dr_dtau = jax.jvp(lambda t: residual(free, t), (tau,), (jnp.ones_like(tau),))
            return tau, -dr_dp / dr_dtau

        def metrics(free):
            vec = full.at[wrt].set(free)
            if key.closing == "balanced":
                vec = vec.at[close].set(_balanced(free, full[close]))
            elif key.closing == "zero_mean":
                d = vec[d_index]
                vec = vec.at[close].set(vec[open_index] * d / (1.0 - d))
            values, result = _metrics(key, vec, y0, skip, n_cycles, theta0, rtol, atol)
            return values, (values, result)

        jac, (values, result) = jax.jacfwd(metrics, has_aux=True)(full[wrt])
        return values, jac, result

    return jax.jit(run)


# --- the public interface ----------------------------------------------------------------


def derivative_name(metric: str, parameter: str) -> str:
    """Column name of d metric / d parameter, e.g. 'd_settled_speed_m_per_s/d_fluid.n'."""
    return f"d_{metric}/d_{parameter}"


@dataclass(frozen=True)
class Sensitivities:
    """The settled metrics of a run and their derivatives: ``derivatives[metric][parameter]``
    is d metric / d parameter in SI units (the metric's unit per the parameter's), total
    derivatives through a balanced closing torque."""

    params: RunParams
    tau_close_N_m: float | None
    closing_rule: str
    values: dict[str, float]  #: metric (METRICS, then STROKE) -> value
    parameters: dict[str, float]  #: parameter -> value
    derivatives: dict[str, dict[str, float]]  #: metric -> parameter -> derivative

    def flat(self) -> dict[str, float]:
        """{'d_<metric>/d_<parameter>': derivative}, every pair."""
        return {derivative_name(m, p): v for m, row in self.derivatives.items()
                for p, v in row.items()}

    def elasticity(self, metric: str, parameter: str) -> float:
        """(p / m) dm/dp: the relative change of the metric per relative change of p."""
        value = self.values[metric]
        return self.derivatives[metric][parameter] * self.parameters[parameter] / value


def sensitivities(params: RunParams, wrt: Sequence[str] | None = None,
                  tau_close_N_m: float | None = None, closing_rule: str | None = None
                  ) -> Sensitivities:
    """Metrics of METRICS and their derivatives with respect to ``wrt`` (default: every key
    of ``parameter_keys``).

    ``tau_close_N_m`` is the closing torque the run uses if already known (e.g. from its
    simulation, with ``closing_rule``; for a balanced run it must be the balanced root);
    otherwise it is resolved as ``simulate`` does. Raises SimulationError if the links
    collide or the solver fails. Two square plates in the Carreau fluid, inertial, as in the
    paper: other chains, laws and the overdamped limit are refused (SimulationError)."""
    _require_two_link_carreau(params)
    drive = params.drive
    keys = tuple(parameter_keys(params) if wrt is None else wrt)
    allowed = parameter_keys(params)
    for k in keys:
        if k not in allowed:
            raise ValueError(f"cannot differentiate by {k!r} for this run; choose from {allowed}")
    if isinstance(drive, TORQUE_DRIVES):
        if tau_close_N_m is None:
            tau_close_N_m, closing_rule = resolve_tau_close(params)
        closing_rule = closing_rule or "given"
        if closing_rule not in ("balanced", "given", "zero_mean"):
            raise SimulationError(f"no derivative through the closing rule {closing_rule!r}")
        # The parameters say how the closing torque depends on the others; a value passed for
        # a balanced run must be its balanced root.
        closing = drive.tau_close_N_m if isinstance(drive.tau_close_N_m, str) else "given"
    else:
        tau_close_N_m, closing_rule, closing = None, "prescribed gait", "given"
    values = parameter_values(params, tau_close_N_m)
    order = tuple(values)
    solver = params.solver
    n_cycles = int(np.floor(solver.t_end_s / drive.period_s + 1e-12))
    if n_cycles < 1:
        raise SimulationError("sensitivities need at least one whole period before t_end_s")
    skip = solver.settle_cycles if n_cycles > solver.settle_cycles else 0
    n_jump = max(8, 1 << (2 * n_cycles).bit_length())
    key = GradKey(drive.kind, solver.method, solver.max_steps, solver.quadrature_nodes, n_jump,
                  tuple(order.index(k) for k in keys), closing)
    y0 = initial_state(params)
    full = np.array([values[k] for k in order])
    metric_values, jac, result = _program(key)(
        jnp.asarray(full), jnp.asarray(y0), float(skip), float(n_cycles),
        float(params.initial.theta_rad), solver.rtol, solver.atol)
    _check(result)
    metric_values, jac = np.asarray(metric_values), np.asarray(jac)
    if not (np.all(np.isfinite(metric_values)) and np.all(np.isfinite(jac))):
        raise SimulationError("the differentiated solve gave non-finite values")
    return Sensitivities(
        params=params, tau_close_N_m=tau_close_N_m, closing_rule=closing_rule,
        values={m: float(v) for m, v in zip(METRICS + STROKE, metric_values)},
        parameters={k: values[k] for k in keys},
        derivatives={m: {k: float(jac[i, j]) for j, k in enumerate(keys)}
                     for i, m in enumerate(METRICS + STROKE)},
    )


def differentiable(params: RunParams) -> bool:
    """Whether ``sensitivities`` takes the run: the paper's two square plates (numbered
    geometry keys, slenderness drag) in the Carreau fluid with inertia, a torque or the
    two-link prescribed drive."""
    g, f = params.geometry, params.fluid
    return not (g.links != 2 or g.shape != "plate" or any(
        getattr(g, name) is not None for name in ("length_m", "width_m", "thickness_m",
                                                 "mass_kg"))
        or f.law != "carreau" or f.given_drag is not None
        or params.solver.dynamics != "inertial"
        or params.drive.kind not in DRIVE_KEYS)


def _require_two_link_carreau(params: RunParams) -> None:
    if not differentiable(params):
        raise SimulationError("sensitivities are for the paper's two square plates in the "
                              "Carreau fluid with inertia (numbered geometry keys, slenderness "
                              "drag, a torque or the two-link prescribed drive)")


def _check(result) -> None:
    import diffrax

    if result == diffrax.RESULTS.event_occurred:
        raise SimulationError("the links collide before t_end_s: no settled metrics to "
                              "differentiate")
    if result != diffrax.RESULTS.successful:
        raise SimulationError(f"the differentiated solve failed: {result}")


def format_table(sens: Sensitivities, metrics: Sequence[str] = METRICS) -> str:
    """Plain-text table: one row per parameter, its value, d metric / d parameter (SI) for
    each metric, then the elasticity of each metric ((p/m) dm/dp)."""
    head = ["parameter", "value"] + [f"d_{m}" for m in metrics] + [f"elasticity_{m}"
                                                                   for m in metrics]
    rows = [head]
    for p, value in sens.parameters.items():
        rows.append([p, f"{value:.6g}"]
                    + [f"{sens.derivatives[m][p]:.6e}" for m in metrics]
                    + [f"{sens.elasticity(m, p):+.5f}" for m in metrics])
    widths = [max(len(r[i]) for r in rows) for i in range(len(head))]
    lines = ["  ".join(cell.rjust(w) if i else cell.ljust(w)
                       for i, (cell, w) in enumerate(zip(row, widths))) for row in rows]
    values = ", ".join(f"{m} = {sens.values[m]:.6e}" for m in metrics)
    closing = ("" if sens.tau_close_N_m is None
               else f"tau_close_N_m = {sens.tau_close_N_m:.6e} ({sens.closing_rule}); ")
    return f"{closing}{values}\n" + "\n".join(lines) + "\n"


def swept_sensitivities(params: RunParams, swept: Sequence[str], traj: Trajectory
                        ) -> dict[str, float]:
    """d(settled speed)/d(swept key) for each differentiable swept key of a sweep point,
    under the names of ``derivative_name`` (for the run's metrics record). Keys that are not
    differentiable (e.g. the solver's) give nothing, nor does a run ``sensitivities`` does not
    take (a chain, another fluid law, the overdamped limit); a run that did not end ``ok``, or whose
    differentiated solve fails, gives NaN (its metrics are not settled values)."""
    if not differentiable(params):  # a chain, another law or overdamped: no slope columns
        return {}
    keys = [k for k in swept if k in parameter_keys(params)]
    metric = "settled_speed_m_per_s"
    names = [derivative_name(metric, k) for k in keys]
    if not keys:
        return {}
    if traj.status == "ok":
        try:
            sens = sensitivities(params, keys, traj.tau_close_N_m, traj.closing_rule)
            return {n: sens.derivatives[metric][k] for n, k in zip(names, keys)}
        except SimulationError:
            pass
    return {n: math.nan for n in names}


def as_mapping(sens: Sensitivities) -> Mapping[str, float]:
    """Metrics and every derivative in one flat mapping (e.g. for a JSON record)."""
    return {**sens.values, **sens.flat()}
