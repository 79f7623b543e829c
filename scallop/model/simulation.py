"""A run: parameters in, a Trajectory out.

Turns RunParams into the arrays of the compiled integrator (``integrate``), resolves the
closing torque (the 'balanced' root solve), and assembles the saved
rows, the states at cycle starts and the status (``ok``, ``collided`` or ``failed``).

A run the solver cannot finish is a result, not an exception: status ``failed``, the reason
(naming the stage: the balanced-torque solve or the main integration) in
``Trajectory.failure``, and the rows saved up to the last instant the solver reached.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from ..params import (
    TORQUE_DRIVES,
    FourierGait,
    PrescribedDrive,
    RunParams,
    SmoothTorqueDrive,
    TorqueDrive,
    gait_start,
)
from .chain import topology
from .drive import SmoothWave, SquareWave, joint_switch_times, pad_times
from .gaits import Fourier, Polygon
from .integrate import ProgramKey, run_program
from .motion import (
    DISSIPATED,
    STATE_NAMES,
    WORK,
    Diagnostics,
    Model,
    spec_of,
    state_names,
    work_index,
)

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
    #: the metric grid: SAMPLES_PER_PERIOD instants per period from 0, then the final
    #: instant. Metrics read it, never the output rows, so they do not depend on
    #: solver.output_rate_Hz. It carries what they read: time_s, the state, work_in_J,
    #: dissipated_J, kinetic_energy_J and the link poses; the torques, powers and Carreau
    #: factors are computed for ``columns`` only.
    samples: dict[str, np.ndarray]
    status: str  #: 'ok', 'collided' or 'failed'
    t_final_s: float  #: t_end, the collision time, or the last instant reached [s]
    steps: int  #: solver steps, accepted and rejected
    failure: str | None = None  #: why a 'failed' run stopped, naming the stage

    def raise_for_status(self) -> Trajectory:
        """The trajectory itself, or SimulationError with the reason if the run failed."""
        if self.failure is not None:
            raise SimulationError(self.failure)
        return self

    @property
    def time_s(self) -> np.ndarray:
        return self.columns["time_s"]


def drive_arrays(params: RunParams, tau_close_N_m, jump_ts: np.ndarray,
                 t_end_s: float | None = None):
    """The drive as the arrays the vector field reads (switches padded like ``jump_ts``)."""
    drive, joints = params.drive, params.geometry.joints
    if isinstance(drive, TorqueDrive):
        size = jump_ts.size
        t_end = params.solver.t_end_s if t_end_s is None else t_end_s
        waves = [joint_switch_times(drive.period_s, d, phase, t_end)
                 for d, phase in zip(drive.per_joint("opening_fraction", joints),
                                     drive.per_joint("phase", joints))]
        return SquareWave(
            jnp.asarray(np.stack([pad_times(t, size) for t, _ in waves])),
            jnp.asarray([stroke for _, stroke in waves]),
            jnp.asarray(drive.per_joint("tau_open_N_m", joints)),
            jnp.asarray(np.broadcast_to(np.asarray(tau_close_N_m, dtype=float), (joints,))))
    if isinstance(drive, SmoothTorqueDrive):
        return smooth_wave(drive, tau_close_N_m, joints)
    if isinstance(drive, FourierGait):
        mean, cos, sin = drive.coefficients(joints)
        return Fourier(*(jnp.asarray(v, dtype=float) for v in (drive.period_s, mean, cos, sin)))
    smooth = 0.0 if getattr(drive, "timing", "smoothstep") == "linear" else 1.0
    return Polygon(*(jnp.asarray(v, dtype=float) for v in (
        drive.period_s, drive.vertices(joints), drive.side_ends(), smooth)))


def smooth_wave(drive: SmoothTorqueDrive, tau_close_N_m, joints: int) -> SmoothWave:
    """The smooth torque drive as the arrays the vector field reads."""
    per_joint = lambda v: jnp.full(joints, v, dtype=float)  # noqa: E731
    return SmoothWave(
        *(jnp.asarray(v, dtype=float) for v in (drive.period_s, drive.opening_fraction,
                                                 drive.smoothing_fraction)),
        per_joint(drive.tau_open_N_m), per_joint(tau_close_N_m),
        *(jnp.asarray(v, dtype=float) for v in drive.harmonics()))


def jump_times(params: RunParams, t_end_s: float, size: int) -> np.ndarray:
    """The instants the step-size controller steps onto: every joint's torque switches, or
    the polygon gait's vertices; padded to ``size`` with +inf."""
    drive, joints = params.drive, params.geometry.joints
    if isinstance(drive, TorqueDrive):
        t = np.unique(np.concatenate([
            joint_switch_times(drive.period_s, d, phase, t_end_s)[0]
            for d, phase in zip(drive.per_joint("opening_fraction", joints),
                                drive.per_joint("phase", joints))]))
    elif isinstance(drive, PrescribedDrive):
        t, _ = joint_switch_times(drive.period_s, drive.opening_fraction, 0.0, t_end_s)
    elif isinstance(drive, (FourierGait, SmoothTorqueDrive)):  # smooth: nothing to step onto
        t = np.zeros(0)
    else:
        cycles = np.arange(int(np.floor(t_end_s / drive.period_s)) + 1)
        t = drive.period_s * (cycles[:, None] + np.asarray(drive.side_ends())[None, :]).ravel()
        t = t[(t > 0) & (t < t_end_s)]
    return pad_times(t, size)


def initial_state(params: RunParams) -> np.ndarray:
    """(2n + 2,) at rest, no work done yet; an imposed gait starts at its shape at t = 0
    (alpha_min for the two-link gait)."""
    ini, joints = params.initial, params.geometry.joints
    angles = (ini.joint_angles(joints) if isinstance(params.drive, TORQUE_DRIVES)
              else gait_start(params.drive, joints)[0])
    n = joints + 3
    y0 = np.zeros(2 * n + 2)
    y0[:n] = (ini.x_m, ini.y_m, ini.theta_rad, *angles)
    return y0


def link_pose_columns(params: RunParams, q: np.ndarray) -> dict[str, np.ndarray]:
    """link_i_x_m, link_i_y_m (the base point P_i, the end nearer the base joint) and
    link_i_angle_rad (its direction phi_i, away from the base joint) for q (rows, n)."""
    g = params.geometry
    topo = topology(g.links)
    jac = np.concatenate([np.ones((g.links, 1)), topo.angle_map], axis=1)
    phi = q[:, 2:] @ jac.T + np.pi * topo.angle_offset
    arm = np.asarray(g.per_link("length"))[None, :, None] * np.stack(
        [np.cos(phi), np.sin(phi)], axis=-1)
    base = q[:, None, :2] + topo.base_map @ arm  # einsum: 1.2 ms on the 8,192-row grid, @ 0.2
    columns = {}
    for i in range(g.links):
        columns[f"link_{i + 1}_x_m"] = base[:, i, 0]
        columns[f"link_{i + 1}_y_m"] = base[:, i, 1]
        columns[f"link_{i + 1}_angle_rad"] = phi[:, i]
    return columns


def _switches_per_cycle(params: RunParams) -> int:
    drive, joints = params.drive, params.geometry.joints
    if isinstance(drive, TorqueDrive):
        return 2 * joints
    if isinstance(drive, (FourierGait, SmoothTorqueDrive)):
        return 0
    return len(drive.side_ends())


def _gait_size(params: RunParams) -> int:
    drive, joints = params.drive, params.geometry.joints
    if isinstance(drive, TorqueDrive):
        return 0
    if isinstance(drive, SmoothTorqueDrive):
        return len(drive.harmonics()[0])
    if isinstance(drive, FourierGait):
        return len(drive.coefficients(joints)[1][0])
    return len(drive.side_ends())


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


#: Instants per period of the metric grid (cycle starts included). The alpha and theta
#: extremes are found on it by cubic Hermite interpolation of the angle and its rate: on the
#: paper's asymmetric run that is 2e-6 rad off the extreme of 2048 rows per second (64
#: instants: 1.2e-4 rad; plain maxima of 128 instants: 2.7e-4 rad), whatever the output rate.
SAMPLES_PER_PERIOD = 128


class Layout(NamedTuple):
    """Array sizes of a compiled program: runs of equal layout share one compilation."""

    n_out: int  #: output rows
    n_cycle: int  #: padded count of cycle starts
    n_jump: int  #: padded count of stroke switches
    per_period: int = SAMPLES_PER_PERIOD  #: metric-grid instants per period (1: starts only)

    @classmethod
    def for_params(cls, params: RunParams) -> Layout:
        cycles = int(np.floor(params.solver.t_end_s / params.drive.period_s + 1e-12)) + 1
        # A phase shift can add one switch per joint beyond the whole cycles.
        joints = params.geometry.joints
        extra = joints if isinstance(params.drive, TorqueDrive) and joints > 1 else 0
        switches = _switches_per_cycle(params) * cycles + extra
        return cls(len(output_times(params.solver)), _pad_size(cycles), _pad_size(switches))

    @classmethod
    def covering(cls, runs: list[RunParams]) -> Layout:
        """One layout large enough for every run with the same output rows (e.g. a period
        sweep), so that they all use one compiled program."""
        layouts = {cls.for_params(p) for p in runs}
        if len({lay.n_out for lay in layouts}) > 1:
            raise ValueError("runs with different output row counts cannot share a layout")
        return cls(*(max(values) for values in zip(*layouts)))

    @property
    def n_grid(self) -> int:
        """Saved instants of the metric grid, padded."""
        return self.n_cycle * self.per_period


#: The two-period runs of the balanced root solve save only the cycle starts 0, T and 2 T, so
#: one small program serves them all, whatever the period or the main run's output size: it
#: runs more than twice as fast as the main program over the same two periods.
BALANCE_LAYOUT = Layout(n_out=1, n_cycle=8, n_jump=8, per_period=1)


def _pad(values: np.ndarray, size: int, fill: float) -> np.ndarray:
    return np.concatenate([values, np.full(size - values.size, fill)])


class _Call(NamedTuple):
    """One run's arguments for the compiled integrator, and what is needed to read its
    outputs back."""

    key: ProgramKey
    args: tuple
    n_out: int  #: output rows actually wanted
    n_grid: int  #: metric-grid instants actually wanted (every per_period-th a cycle start)
    layout: Layout
    t_end_s: float
    max_steps: int
    stage: str  #: named in a failure: which integration of the run this is


MAIN_STAGE = "main integration"


def _prepare(params: RunParams, tau_close_N_m: float | None, t_end_s: float, layout: Layout,
             stage: str = MAIN_STAGE) -> _Call:
    drive, solver = params.drive, params.solver
    period = drive.period_s
    jump_ts = jump_times(params, t_end_s, layout.n_jump)
    out_ts = output_times(replace(solver, t_end_s=t_end_s))[: layout.n_out]
    # k / per_period in periods, so that every per_period-th instant is exactly k T.
    n_grid = min(int(np.floor(t_end_s / period * layout.per_period + 1e-9)) + 1, layout.n_grid)
    grid_ts = np.minimum(period * (np.arange(n_grid) / layout.per_period), t_end_s)
    # The output rows, then the metric grid: each in order, as the program saves them.
    save_ts = np.concatenate([_pad(out_ts, layout.n_out, t_end_s),
                              _pad(grid_ts, layout.n_grid, t_end_s)])
    spec = spec_of(params)
    key = ProgramKey(spec.kind, solver.method, solver.max_steps, solver.quadrature_nodes,
                     save_ts.size, layout.n_jump, links=params.geometry.links, law=spec.law,
                     dynamics=spec.dynamics, gait_size=_gait_size(params), n_out=layout.n_out)
    args = (
        Model.from_params(params), drive_arrays(params, tau_close_N_m, jump_ts, t_end_s),
        jnp.asarray(initial_state(params)), jnp.asarray(float(t_end_s)),
        jnp.asarray(save_ts), jnp.asarray(jump_ts),
        jnp.asarray(solver.rtol), jnp.asarray(solver.atol),
    )
    return _Call(key, args, out_ts.size, n_grid, layout, t_end_s, solver.max_steps,
                 stage)


def _failure(call: _Call, raw: dict[str, np.ndarray], reached_s: float,
             diverged: bool) -> str | None:
    """Why the solver stopped early, naming the stage and the instant reached; None if not."""
    where = f"{call.stage}: the solver stopped at t = {reached_s:.6g} s of {call.t_end_s} s"
    if bool(raw["max_steps_reached"]):
        return (f"{where}, having reached solver.max_steps = {call.max_steps}; raise "
                "solver.max_steps, or use solver.method = kvaerno5 if the links are very light")
    if bool(raw["failed"]) or diverged:
        return (f"{where} (step size collapsed or the implicit solve diverged); tighten or "
                "loosen solver.rtol / solver.atol")
    return None


def _first_non_finite_s(ts: np.ndarray, ys: np.ndarray) -> float:
    """The earliest instant reached whose saved state is not finite (+inf: none) [s]."""
    bad = np.isfinite(ts) & ~np.all(np.isfinite(ys), axis=1)
    return float(np.min(ts[bad], initial=np.inf))


def _collect(call: _Call, raw: dict[str, np.ndarray]) -> dict:
    """Split one run's outputs into output rows, metric grid and the final instant, and say
    why the solver stopped early, if it did (``failure``)."""
    rows = {name: raw[name] for name in ("ts", "ys", *DIAGNOSTICS)}
    out = {k: v[: call.n_out] for k, v in rows.items()}
    final = {k: v[call.layout.n_out] for k, v in rows.items()}
    grid = {k: raw[f"grid_{k}"][: call.n_grid] for k in ("ts", "ys", "kinetic_energy_J")}
    # diffrax saves +inf at the instants it did not reach. A failed solve may have saved
    # states that are not finite: they are not results, so the run ends at the last output
    # row before the first of them.
    bad_s = min(_first_non_finite_s(raw["ts"], raw["ys"]),
                _first_non_finite_s(raw["grid_ts"], raw["grid_ys"]))
    if bad_s < np.inf:
        last = max(int(np.count_nonzero(out["ts"] < bad_s)) - 1, 0)
        final = {k: v[last] for k, v in out.items()}
    return dict(
        out=out,
        grid=grid,
        final=final,
        per_period=call.layout.per_period,
        collided=bool(raw["collided"]),
        steps=int(raw["steps"]),
        failure=_failure(call, raw, float(final["ts"]), diverged=bad_s < np.inf),
    )


def _run_calls(calls: list[_Call], batch: int) -> list[dict]:
    """Run prepared calls sharing one ProgramKey: one by one (batch 0), or ``batch`` at a
    time through the vmapped program, the last group padded with copies of its last call."""
    if batch == 0:
        return [_collect(c, run_program(c.key, *c.args)) for c in calls]
    results = []
    for begin in range(0, len(calls), batch):
        group = calls[begin: begin + batch]
        padded = group + [group[-1]] * (batch - len(group))
        stacked = jax.tree.map(lambda *leaves: jnp.stack(leaves), *(c.args for c in padded))
        raw = run_program(group[0].key._replace(batch=batch), *stacked)
        results += [_collect(c, {k: v[i] for k, v in raw.items()}) for i, c in enumerate(group)]
    return results


#: Where the root solve starts, as a fraction of the zero-mean closing torque: the balanced
#: torques of the paper's scenarios lie at 0.73 to 0.99 of it, and a torque above the root by
#: more than about 10 % closes the links through each other, which gives no slope to follow.
BALANCE_START = 0.8
#: Two-period solves one root solve may spend, the first included.
BALANCE_MAX_ITER = 60
BALANCE_STAGE = "balanced-torque solve"


def _balance_arguments(p: RunParams, tau_start_N_m: float, xtol_rel: float,
                       log_slope_hint: float = np.nan):
    """One run's two-period ProgramKey and arguments for the compiled root solve
    (model.balance)."""
    call = _prepare(p, tau_start_N_m, 2 * p.drive.period_s, BALANCE_LAYOUT, stage=BALANCE_STAGE)
    # Its save instants, the output row 0 then the cycle starts 0, T, 2 T (padded with 2 T),
    # are in order, as the root solve's own saving needs them: T and 2 T are rows 2 and 3.
    start = call.layout.n_out
    return call.key, (call.args, np.float64(tau_start_N_m),
            np.float64(p.drive.opening_fraction * p.drive.period_s),
            start + 1, start + 2, np.float64(xtol_rel),
            np.float64(log_slope_hint), np.float64(_closing_torque_unused_until(p, call)))


def _closing_torque_unused_until(p: RunParams, call: _Call) -> float:
    """The instant up to which a run does not read its closing torque [s]: the first switch
    if every joint starts in its opening stroke of a square wave, else 0 (a smooth wave blends
    the closing torque in at every instant)."""
    drive = call.args[1]
    if not isinstance(drive, SquareWave) or np.any(np.asarray(drive.initial_stroke) != 0):
        return 0.0
    return float(np.min(np.asarray(call.args[5]), initial=2 * p.drive.period_s))


def balanced_tau_close(runs: list[RunParams], batch: int = 0,
                       xtol_rel: float = 1e-10) -> list[tuple[float, str]]:
    """The closing torque for which alpha(2 T) = alpha(T) of each run,
    and how it was chosen [N m].

    One compiled secant iteration per run (model.balance), each residual a two-period solve;
    one after another (``batch`` 0), each starting from its predecessor's ratio to the
    zero-mean torque and slope (neighbouring runs of a sweep have close ones), or ``batch``
    at a time vectorised. A run whose links open through each other before the first closing stroke
    cannot be balanced: it gets the zero-mean torque (and will end collided)."""
    from .balance import MAX_STEPS, NO_ROOT, OK, OPENS_THROUGH, BalanceKey, program

    guess = [p.drive.zero_mean_tau_close_N_m() for p in runs]
    results = []
    if batch == 0:
        ratio, slope = BALANCE_START, np.nan
        for p, g in zip(runs, guess):
            key, args = _balance_arguments(p, ratio * g, xtol_rel, slope)
            out = program(BalanceKey(key, BALANCE_MAX_ITER))(*args)
            results.append({k: np.asarray(v) for k, v in out._asdict().items()})
            if int(out.status) == OK:
                ratio, slope = float(out.tau_close_N_m) / g, float(out.log_slope_rad)
    else:
        for begin in range(0, len(runs), batch):
            group = list(zip(runs, guess))[begin: begin + batch]
            padded = group + [group[-1]] * (batch - len(group))
            prepared = [_balance_arguments(p, BALANCE_START * g, xtol_rel) for p, g in padded]
            stacked = jax.tree.map(lambda *leaves: jnp.stack([jnp.asarray(v) for v in leaves]),
                                   *(args for _, args in prepared))
            key = prepared[0][0]._replace(batch=batch)
            out = program(BalanceKey(key, BALANCE_MAX_ITER, batch))(*stacked)
            results += [{k: np.asarray(v)[i] for k, v in out._asdict().items()}
                        for i in range(len(group))]
    chosen = []
    for p, g, res in zip(runs, guess, results):
        status = int(res["status"])
        if status == OPENS_THROUGH:
            chosen.append((g, ("zero_mean (cannot balance: the links open through each other "
                               "in the first opening stroke)")))
        elif status == OK:
            chosen.append((float(res["tau_close_N_m"]), "balanced"))
        elif status == NO_ROOT:
            raise SimulationError(
                f"{BALANCE_STAGE}: no closing torque found for {p.drive}; set "
                "drive.tau_close_N_m to a number or 'zero_mean'")
        else:
            stage = (f"{BALANCE_STAGE} (two periods at tau_close = "
                     f"{float(res['tau_close_N_m']):.6g} N m)")
            raise SimulationError(
                f"{stage}: the solver reached solver.max_steps = {p.solver.max_steps}; raise "
                "solver.max_steps, or use solver.method = kvaerno5 if the links are very light"
                if status == MAX_STEPS else
                f"{stage}: the step size collapsed or the implicit solve diverged; tighten or "
                "loosen solver.rtol / solver.atol")
    return chosen


def resolve_tau_close(params: RunParams) -> tuple[float | None, str]:
    """The numeric closing torque the run uses [N m] (None for a prescribed gait), and how it
    was chosen: 'balanced', 'zero_mean', 'given', or why it could not be balanced."""
    drive = params.drive
    if not isinstance(drive, TORQUE_DRIVES):
        return None, "prescribed gait"
    if drive.tau_close_N_m == "balanced":
        return balanced_tau_close([params])[0]
    if drive.tau_close_N_m == "zero_mean":
        return drive.zero_mean_tau_close_N_m(params.geometry.joints), "zero_mean"
    return float(drive.tau_close_N_m), "given"


def simulate(params: RunParams, tau_close_N_m: float | None = None,
             layout: Layout | None = None, closing_rule: str = "given") -> Trajectory:
    """Run the model. ``tau_close_N_m`` overrides the closing rule (e.g. an already balanced
    value, to skip the root solve), and ``closing_rule`` says how it was chosen (e.g. the
    rule ``resolve_tau_close`` returned with it); ``layout`` (default: the run's own) lets
    runs of a batch share one compiled program."""
    traj = simulate_many([params], [tau_close_N_m], layout or Layout.for_params(params))[0]
    return traj if tau_close_N_m is None else replace(traj, closing_rule=closing_rule)


def simulate_many(runs: list[RunParams], tau_close_N_m: list[float | None] | None = None,
                  layout: Layout | None = None, batch: int = 0) -> list[Trajectory]:
    """Run several models with one compiled program: one after another (``batch`` 0), or
    ``batch`` at a time vectorised with ``jax.vmap``. All runs must share kind, method,
    quadrature nodes and output rows; ``layout`` defaults to one covering them all."""
    layout = layout or Layout.covering(runs)
    given = tau_close_N_m or [None] * len(runs)
    rules = [(tau, "given") if tau is not None else None for tau in given]
    # The balanced ones are root-solved together (one vmapped call per step when batched).
    to_balance = [i for i, (rule, p) in enumerate(zip(rules, runs)) if rule is None
                  and isinstance(p.drive, TORQUE_DRIVES) and p.drive.tau_close_N_m == "balanced"]
    failures: dict[int, str] = {}
    if to_balance:
        solved = _balance_each([runs[i] for i in to_balance], batch)
        for i, rule in zip(to_balance, solved):
            if isinstance(rule, SimulationError):
                failures[i] = str(rule)
            else:
                rules[i] = rule
    rules = [(rule or resolve_tau_close(p)) if i not in failures else (None, "balanced (failed)")
             for i, (rule, p) in enumerate(zip(rules, runs))]
    todo = [i for i in range(len(runs)) if i not in failures]
    calls = [_prepare(runs[i], rules[i][0], runs[i].solver.t_end_s, layout) for i in todo]
    raws = dict(zip(todo, _run_calls(calls, batch)))
    return [_trajectory(p, *rules[i], raws[i]) if i in raws else _not_started(p, failures[i])
            for i, p in enumerate(runs)]


def _balance_each(runs: list[RunParams], batch: int) -> list[tuple[float, str] | SimulationError]:
    """The balanced closing torque of each run, or the error that stopped its solve: one
    failing run is solved again alone so that it does not take the others down with it."""
    try:
        return balanced_tau_close(runs, batch)
    except SimulationError as err:
        if len(runs) == 1:
            return [err]
        return [_balance_each([p], 0)[0] for p in runs]


def _not_started(params: RunParams, failure: str) -> Trajectory:
    """A run that failed before its main integration: its initial state is all it has; the
    diagnostics there (torque, power, Carreau factors) were never computed, so NaN."""
    y0 = initial_state(params)
    columns = {"time_s": np.zeros(1)}
    columns.update({name: y0[i: i + 1] for i, name in enumerate(STATE_NAMES)})
    columns.update({name: np.full(1, np.nan) for name in DIAGNOSTICS})
    columns["kinetic_energy_J"] = np.zeros(1)  # it starts at rest
    columns["work_in_J"] = y0[WORK: WORK + 1]
    columns["dissipated_J"] = y0[DISSIPATED: DISSIPATED + 1]
    columns.update(link_pose_columns(params, y0[None, :params.geometry.links + 2]))
    return Trajectory(params=params, tau_close_N_m=None, closing_rule="balanced (failed)",
                      columns=columns, cycle_times_s=np.zeros(1), cycle_states=y0[None],
                      samples=columns, status="failed", t_final_s=0.0, steps=0,
                      failure=failure)


def _up_to_final(params: RunParams, saved: dict[str, np.ndarray], final: dict,
                 t_final: float) -> dict:
    """The saved instants reached, then the final one if it is later; as named columns,
    with every joint, link pose and (if saved) torque of the chain."""
    keep = np.isfinite(saved["ts"]) & (saved["ts"] <= t_final)
    rows = {k: v[keep] for k, v in saved.items()}
    if not rows["ts"].size or t_final > rows["ts"][-1]:
        rows = {k: np.concatenate([v, np.asarray(final[k])[None]]) for k, v in rows.items()}
    states = rows.pop("ys")
    n_links = params.geometry.links
    columns = {"time_s": rows.pop("ts")}
    columns.update({name: states[:, i] for i, name in enumerate(state_names(n_links))})
    torques = rows.pop("torque_N_m", None)
    if torques is not None and n_links == 2:
        columns["torque_N_m"] = torques[:, 0]
    elif torques is not None:
        columns.update({f"torque_{j}_N_m": torques[:, j - 1] for j in range(1, n_links)})
    columns.update(rows)
    work, dissipated = work_index(n_links)
    columns["work_in_J"] = states[:, work]
    columns["dissipated_J"] = states[:, dissipated]
    columns.update(link_pose_columns(params, states[:, :n_links + 2]))
    return columns


def _trajectory(params: RunParams, tau_close_N_m, rule: str, raw) -> Trajectory:
    final = raw["final"]
    t_final = float(final["ts"])
    grid = raw["grid"]
    starts = {k: v[:: raw["per_period"]] for k, v in grid.items()}
    reached = np.isfinite(starts["ts"]) & (starts["ts"] <= t_final)
    return Trajectory(
        params=params,
        tau_close_N_m=tau_close_N_m,
        closing_rule=rule,
        columns=_up_to_final(params, raw["out"], final, t_final),
        cycle_times_s=starts["ts"][reached],
        cycle_states=starts["ys"][reached],
        samples=_up_to_final(params, grid, final, t_final),
        status="failed" if raw["failure"] else "collided" if raw["collided"] else "ok",
        t_final_s=t_final,
        steps=raw["steps"],
        failure=raw["failure"],
    )
