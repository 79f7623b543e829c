"""The stroke optimisation as files: per fluid the optimum beside the paper's asymmetric
stroke (Parquet), every iteration (Parquet), a figure of the optimal stroke (torque and
alpha against time, the paper's stroke beside it) and a Rerun recording of the optimal
swimmer."""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from pathlib import Path

import pandas as pd

from ..analysis.accessibility import FLUIDS
from ..analysis.optimise import CONSTRAINTS, OBJECTIVES, StrokeProblem, evaluate, optimise_stroke
from ..io.atomic import atomic_path
from ..params import RunParams

#: The paper's asymmetric square wave: d = 0.75, tau_open = 2.5e-14 N m, balanced closing.
PAPER_STROKE = {"drive.opening_fraction": 0.75, "drive.tau_open_N_m": 2.5e-14}
#: Starts (opening fraction, tau_open as a fraction of the peak torque): the paper's stroke's
#: opening fraction, a symmetric one and a fast opening.
DEFAULT_STARTS = ((0.75, 0.4), (0.5, 0.5), (0.3, 0.8))


def _write_parquet(table: pd.DataFrame, path: Path) -> None:
    with atomic_path(path) as tmp:
        table.to_parquet(tmp, index=False)


def stroke_figure(runs: dict[str, object], title: str, path: str | os.PathLike) -> None:
    """Torque and alpha against time over the last two whole periods, one line per run."""
    from matplotlib.figure import Figure

    from .figures import _save

    fig = Figure(figsize=(7, 5))
    axes = fig.subplots(2, 1, sharex=True)
    for label, traj in runs.items():
        c = traj.columns
        period = traj.params.drive.period_s
        end = math.floor(traj.t_final_s / period + 1e-9) * period
        keep = (c["time_s"] >= end - 2 * period) & (c["time_s"] <= end)
        t = c["time_s"][keep] - (end - 2 * period)
        axes[0].plot(t, c["torque_N_m"][keep] * 1e14, lw=1.0, label=label)
        axes[1].plot(t, c["alpha_rad"][keep], lw=1.0, label=label)
    axes[0].set_ylabel("torque [1e-14 N m]")
    axes[1].set_ylabel("alpha [rad]")
    axes[1].set_xlabel("time in the last two periods [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    _save(fig, path)


def run_optimisation(base: RunParams, out_dir: str | os.PathLike, objective: str = "speed",
                     fluids: Sequence[str] = tuple(FLUIDS), peak_torque_N_m: float = 6e-14,
                     starts: Sequence[tuple[float, float]] = DEFAULT_STARTS,
                     progress: Callable[[str, dict], None] | None = None,
                     recordings: bool = True, direction: int = 1) -> pd.DataFrame:
    """Optimise the stroke in each fluid of FLUIDS (the paper's Carreau fluid; the same with
    n = 1, Newtonian) and write, under ``out_dir``: optimum.parquet (one
    row per fluid: the optimum and the paper's stroke, their metrics, the KKT residual),
    history.parquet (every iteration), starts.parquet, stroke_<fluid>.png and, if
    ``recordings``, optimum_<fluid>.rrd. Returns the optimum table."""
    from ..model.simulation import simulate

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    metric = OBJECTIVES[objective]
    rows, history, start_rows = [], [], []
    for fluid in fluids:
        problem = StrokeProblem(base.with_overrides(FLUIDS[fluid]), objective, peak_torque_N_m,
                                direction=direction)
        si_starts = [(d, f * peak_torque_N_m) for d, f in starts]
        opt = optimise_stroke(problem, si_starts,
                              progress=None if progress is None else
                              (lambda row, fluid=fluid: progress(fluid, row)))
        paper = evaluate(problem, [PAPER_STROKE[n] for n in problem.variables])
        row = {"fluid": fluid, "objective": objective, "metric": metric, "direction": direction,
               "peak_torque_N_m": peak_torque_N_m, "kkt_residual": opt.kkt_residual}
        row.update({f"optimal_{n.split('.')[1]}": v for n, v in opt.values.items()})
        for label, ev in (("optimal", opt.evaluation), ("paper", paper)):
            for name in ("settled_speed_m_per_s", "efficiency_m_per_J",
                         "axial_displacement_per_cycle_m", "dissipated_per_cycle_J",
                         "tau_close_N_m", "alpha_opened_rad", "alpha_closed_rad"):
                row[f"{label}_{name}"] = ev.metrics[name]
            row.update({f"{label}_{c}": float(v) for c, v in zip(CONSTRAINTS, ev.constraints)})
        rows.append(row)
        history += [{"fluid": fluid, **h} for h in opt.history]
        start_rows += [{"fluid": fluid, **s} for s in opt.starts]
        # The optimal and the paper's strokes, simulated over the same cycles for the figure.
        best, reference = (problem.params(ev.values) for ev in (opt.evaluation, paper))
        trajs = {"optimal (d = {:.3f}, tau_open = {:.3g} N m)".format(*opt.evaluation.values):
                 simulate(best),
                 "paper (d = 0.75, tau_open = 2.5e-14 N m)": simulate(reference)}
        way = "" if direction == 1 else "backward "
        stroke_figure(trajs, f"{fluid}: largest {way}{metric} at peak torque "
                      f"{peak_torque_N_m:.3g} N m", out / f"stroke_{fluid}.png")
        if recordings:
            from ..io.recording import write_recording

            write_recording(out / f"optimum_{fluid}.rrd", next(iter(trajs.values())),
                            application_id="scallop-optimise", recording_id=fluid)
    table = pd.DataFrame(rows)
    _write_parquet(table, out / "optimum.parquet")
    _write_parquet(pd.DataFrame(history), out / "history.parquet")
    _write_parquet(pd.DataFrame(start_rows), out / "starts.parquet")
    return table


def summary_lines(table: pd.DataFrame) -> list[str]:
    """One line per fluid: the optimum beside the paper's stroke (um/s, um/nJ)."""
    lines = []
    for _, r in table.iterrows():
        ratio = r["optimal_" + r["metric"]] / r["paper_" + r["metric"]]  # direction cancels
        lines.append(
            f"{r['fluid']}: optimum d = {r['optimal_opening_fraction']:.4f}, tau_open = "
            f"{r['optimal_tau_open_N_m']:.4g} N m, tau_close = {r['optimal_tau_close_N_m']:.4g} "
            f"N m: speed {r['optimal_settled_speed_m_per_s'] * 1e6:.4f} um/s, efficiency "
            f"{r['optimal_efficiency_m_per_J'] * 1e-3:.4g} um/nJ; paper's stroke: speed "
            f"{r['paper_settled_speed_m_per_s'] * 1e6:.4f} um/s, efficiency "
            f"{r['paper_efficiency_m_per_J'] * 1e-3:.4g} um/nJ (tau_close "
            f"{r['paper_tau_close_N_m']:.4g} N m); {r['metric']} ratio "
            f"{ratio if math.isfinite(ratio) else float('nan'):.3f}; "
            f"KKT residual {r['kkt_residual']:.1e}")
    return lines
