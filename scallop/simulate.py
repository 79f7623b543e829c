"""A run: parameters in, a Trajectory out.

Turns RunParams into the arrays of the compiled integrator (``integrate``), resolves the
closing torque (the 'balanced' root solve of MODEL.md section 4), and assembles the saved
rows, the states at cycle starts and the status (``ok`` or ``collided``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import partial
from typing import NamedTuple

import jax.numpy as jnp
import numpy as np

from .drive import Gait, SquareWave, switch_times
from .integrate import ProgramKey, run_program
from .motion import DISSIPATED, STATE_NAMES, TWO_PI, WORK, Diagnostics, Model
from .params import PrescribedDrive, RunParams, TorqueDrive

__all__ = ["Trajectory", "SimulationError", "simulate", "STATE_NAMES", "WORK", "DISSIPATED"]

DIAGNOSTICS = Diagnostics._fields


class SimulationError(RuntimeError):
    """The integration could not be carried out as asked."""


@dataclass(frozen=True)
class Trajectory:
    """The result of one run: saved rows, states at cycle starts, and how it ended."""

    params: RunParams  #: the parameters as given (tau_close may be a rule)
    tau_close_N_m: float | None  #: the closing torque used (torque drives) [N m]
    closing_rule: str  #: how it was chosen: balanced, zero_mean, given, or why not balanced
    columns: dict[str, np.ndarray]  #: one array per output column, units in the names
    cycle_times_s: np.ndarray  #: (c,) starts of the periods reached, 0 included [s]
    cycle_states: np.ndarray  #: (c, 10) state, input work and dissipation at those instants
    status: str  #: 'ok' or 'collided'
    t_final_s: float  #: t_end, or the collision time [s]
    steps: int  #: solver steps, accepted and rejected

    @property
    def time_s(self) -> np.ndarray:
        return self.columns["time_s"]


def drive_arrays(params: RunParams, tau_close_N_m: float | None, jump_ts: np.ndarray):
    """The drive as the arrays the vector field reads."""
    drive = params.drive
    if isinstance(drive, TorqueDrive):
        return SquareWave(jnp.asarray(jump_ts), jnp.asarray(drive.tau_open_N_m),
                          jnp.asarray(tau_close_N_m))
    return Gait(*(jnp.asarray(v) for v in (drive.period_s, drive.opening_fraction,
                                            drive.alpha_min_rad, drive.alpha_max_rad)))


def initial_state(params: RunParams) -> np.ndarray:
    """(10,) at rest, no work done yet; a prescribed gait starts at its alpha(0) = alpha_min."""
    ini = params.initial
    alpha = (params.drive.alpha_min_rad if isinstance(params.drive, PrescribedDrive)
             else ini.alpha_rad)
    y0 = np.zeros(10)
    y0[:4] = (ini.x_m, ini.y_m, ini.theta_rad, alpha)
    return y0


def _pad_size(count: int) -> int:
    """Next power of two (at least 8): runs with similar counts share a compiled program."""
    return max(8, 1 << max(0, count - 1).bit_length())


def output_times(solver) -> np.ndarray:
    """Saved instants: a fixed rate from 0, plus t_end if the rate does not land on it [s]."""
    count = int(np.floor(solver.t_end_s * solver.output_rate_Hz + 1e-9)) + 1
    ts = np.arange(count) / solver.output_rate_Hz
    if solver.t_end_s - ts[-1] > 1e-9 * solver.t_end_s:
        ts = np.append(ts, solver.t_end_s)
    return ts


class Layout(NamedTuple):
    """Array sizes of a compiled program: runs of equal layout share one compilation."""

    n_out: int  #: output rows
    n_cycle: int  #: padded count of cycle starts
    n_jump: int  #: padded count of stroke switches

    @classmethod
    def for_params(cls, params: RunParams) -> "Layout":
        cycles = int(np.floor(params.solver.t_end_s / params.drive.period_s + 1e-12)) + 1
        return cls(len(output_times(params.solver)), _pad_size(cycles), _pad_size(2 * cycles))

    @classmethod
    def covering(cls, runs: list[RunParams]) -> "Layout":
        """One layout large enough for every run with the same output rows (e.g. a period
        sweep), so that they all use one compiled program."""
        layouts = {cls.for_params(p) for p in runs}
        if len({lay.n_out for lay in layouts}) > 1:
            raise ValueError("runs with different output row counts cannot share a layout")
        return cls(*(max(values) for values in zip(*layouts)))


def _pad(values: np.ndarray, size: int, fill: float) -> np.ndarray:
    return np.concatenate([values, np.full(size - values.size, fill)])


def _row_mask(values: np.ndarray, reached: int) -> np.ndarray:
    """True on the first ``reached`` rows, broadcast against ``values``."""
    mask = np.arange(values.shape[0]) < reached
    return mask.reshape((-1,) + (1,) * (values.ndim - 1))


def _raw_run(params: RunParams, tau_close_N_m: float | None, t_end_s: float, layout: Layout):
    """One call of the compiled integrator over [0, t_end_s]; a dict of numpy arrays."""
    drive, solver = params.drive, params.solver
    period = drive.period_s
    jump_ts = switch_times(period, drive.opening_fraction, t_end_s, layout.n_jump)
    out_ts = output_times(replace(solver, t_end_s=t_end_s))[: layout.n_out]
    n_cycles = int(np.floor(t_end_s / period + 1e-12)) + 1
    cycle_ts = period * np.arange(n_cycles)
    # One sorted list of save times; `order` splits the saved states back afterwards.
    save_ts = np.concatenate([_pad(out_ts, layout.n_out, t_end_s),
                              _pad(cycle_ts, layout.n_cycle, t_end_s)])
    order = np.argsort(save_ts, kind="stable")
    key = ProgramKey(drive.kind, solver.method, solver.max_steps, solver.quadrature_nodes,
                     save_ts.size, layout.n_jump)
    raw = run_program(
        key, Model.from_params(params), drive_arrays(params, tau_close_N_m, jump_ts),
        jnp.asarray(initial_state(params)), jnp.asarray(float(t_end_s)),
        jnp.asarray(save_ts[order]), jnp.asarray(jump_ts),
        jnp.asarray(solver.rtol), jnp.asarray(solver.atol),
    )
    if bool(raw["max_steps_reached"]):
        raise SimulationError(
            f"the solver reached solver.max_steps = {solver.max_steps} before "
            f"t = {t_end_s} s; raise solver.max_steps, or use solver.method = kvaerno5 "
            "if the links are very light"
        )
    if bool(raw["failed"]) or not np.all(np.isfinite(raw["ys"][0])):
        raise SimulationError(
            f"the solver failed before t = {t_end_s} s (step size collapsed or the "
            "implicit solve diverged); tighten or loosen solver.rtol / solver.atol"
        )
    unsort = np.empty_like(order)
    unsort[order] = np.arange(order.size)
    # diffrax packs what it saved first, the final instant next, then +inf padding.
    rows = {name: raw[name] for name in ("ts", "ys", *DIAGNOSTICS)}
    last = int(np.count_nonzero(np.isfinite(raw["ts"]))) - 1
    final = {k: v[last] for k, v in rows.items()}
    saved = {k: np.where(_row_mask(v, last), v, np.inf if k == "ts" else np.nan)[:-1][unsort]
             for k, v in rows.items()}
    n_out = out_ts.size
    return dict(
        out={k: v[:n_out] for k, v in saved.items()},
        cycles={k: v[layout.n_out: layout.n_out + n_cycles] for k, v in saved.items()},
        final=final,
        collided=bool(raw["collided"]),
        steps=int(raw["steps"]),
    )


class OpensThrough(SimulationError):
    """The links open through each other (alpha reaches 2 pi) in the first opening stroke,
    before any closing torque acts: no closing torque can make the gait periodic."""


def balance_residual(params: RunParams, layout: Layout, tau_close_N_m: float) -> float:
    """alpha(2 T) - alpha(T) [rad] for a closing torque; positive means alpha creeps open.

    A run that collides within these two periods returns -2 pi (closed through) or +2 pi
    (opened through), which keeps the sign right for the bracketing root solve."""
    drive = params.drive
    raw = _raw_run(params, tau_close_N_m, 2 * drive.period_s, layout)
    if raw["collided"]:
        opened = raw["final"]["ys"][3] > math.pi
        if opened and raw["final"]["ts"] <= drive.opening_fraction * drive.period_s:
            raise OpensThrough(
                f"alpha reaches 2 pi at t = {raw['final']['ts']:.3f} s, in the first opening "
                "stroke"
            )
        return TWO_PI if opened else -TWO_PI
    alpha = raw["cycles"]["ys"][:, 3]
    return float(alpha[2] - alpha[1])


def balanced_tau_close(params: RunParams, layout: Layout | None = None,
                       xtol_rel: float = 1e-10) -> float:
    """The closing torque for which alpha(2 T) = alpha(T) (MODEL.md section 4) [N m].

    Brent's method on a bracket grown geometrically from the zero-mean torque; each
    evaluation integrates two periods with the main run's compiled program. Raises
    OpensThrough if the first opening stroke already collides."""
    guess = params.drive.zero_mean_tau_close_N_m()
    residual = partial(balance_residual, params, layout or Layout.for_params(params))
    low = high = guess
    r_low = r_high = residual(guess)
    growth = 1.25
    for _ in range(40):
        if r_low == 0 or r_high == 0 or (r_low > 0 > r_high):
            break
        if r_high > 0:  # closing too weak: alpha creeps open
            low, r_low = high, r_high
            high *= growth
            r_high = residual(high)
        else:
            high, r_high = low, r_low
            low /= growth
            r_low = residual(low)
    else:
        raise SimulationError(
            "no balanced closing torque between "
            f"{low:.3e} and {high:.3e} N m; set drive.tau_close_N_m to a number or 'zero_mean'"
        )
    if r_low == 0 or r_high == 0:
        return low if r_low == 0 else high
    import scipy.optimize  # only balanced runs pay for its import

    return scipy.optimize.brentq(residual, low, high, xtol=xtol_rel * guess, rtol=1e-14)


def resolve_tau_close(params: RunParams, layout: Layout | None = None) -> tuple[float | None, str]:
    """The numeric closing torque the run uses [N m] (None for a prescribed gait), and how it
    was chosen. A gait that cannot be balanced because the links open through each other
    before the first closing stroke gets the zero-mean torque, and the run ends collided."""
    drive = params.drive
    if not isinstance(drive, TorqueDrive):
        return None, "prescribed gait"
    if drive.tau_close_N_m == "balanced":
        try:
            return balanced_tau_close(params, layout), "balanced"
        except OpensThrough as why:
            return drive.zero_mean_tau_close_N_m(), f"zero_mean (cannot balance: {why})"
    if drive.tau_close_N_m == "zero_mean":
        return drive.zero_mean_tau_close_N_m(), "zero_mean"
    return float(drive.tau_close_N_m), "given"


def simulate(params: RunParams, tau_close_N_m: float | None = None,
             layout: Layout | None = None) -> Trajectory:
    """Run the model. ``tau_close_N_m`` overrides the closing rule (e.g. an already balanced
    value, to skip the root solve); ``layout`` (default: the run's own) lets runs of a batch
    share one compiled program."""
    layout = layout or Layout.for_params(params)
    if tau_close_N_m is None:
        tau_close_N_m, rule = resolve_tau_close(params, layout)
    else:
        rule = "given"
    raw = _raw_run(params, tau_close_N_m, params.solver.t_end_s, layout)
    return _trajectory(params, tau_close_N_m, rule, raw)


def _trajectory(params: RunParams, tau_close_N_m, rule: str, raw) -> Trajectory:
    out, final = raw["out"], raw["final"]
    t_final = float(final["ts"])
    keep = np.isfinite(out["ts"]) & (out["ts"] <= t_final)
    rows = {k: v[keep] for k, v in out.items()}
    if not rows["ts"].size or t_final > rows["ts"][-1]:
        rows = {k: np.concatenate([v, np.asarray(final[k])[None]]) for k, v in rows.items()}
    states = rows.pop("ys")
    columns = {"time_s": rows.pop("ts")}
    columns.update({name: states[:, i] for i, name in enumerate(STATE_NAMES)})
    columns.update(rows)
    columns["work_in_J"] = states[:, WORK]
    columns["dissipated_J"] = states[:, DISSIPATED]
    cycles = raw["cycles"]
    reached = np.isfinite(cycles["ts"]) & (cycles["ts"] <= t_final)
    return Trajectory(
        params=params,
        tau_close_N_m=tau_close_N_m,
        closing_rule=rule,
        columns=columns,
        cycle_times_s=cycles["ts"][reached],
        cycle_states=cycles["ys"][reached],
        status="collided" if raw["collided"] else "ok",
        t_final_s=t_final,
        steps=raw["steps"],
    )
