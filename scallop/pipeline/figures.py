"""Figures: the paper's panels for one run, and displacement against swept parameters.

Built on ``matplotlib.figure.Figure`` directly, never pyplot: no backend is selected, no
figure is registered with a GUI, so importing this module changes nothing in the process
(a notebook keeps its inline plots); ``savefig`` renders PNG with Agg by itself.
"""

from __future__ import annotations

import os

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from ..io.atomic import atomic_path

PANELS = (("torque_N_m", "torque [N m]", 1.0), ("x_m", "x [um]", 1e6), ("y_m", "y [um]", 1e6),
          ("alpha_rad", "alpha [rad]", 1.0), ("theta_rad", "theta [rad]", 1.0))


def _save(fig, path: str | os.PathLike) -> None:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110, metadata={"Software": None})


def scenario_figure(trajectory: pd.DataFrame, title: str, path: str | os.PathLike) -> None:
    """The paper's panels (its figs. 4-22): torque, x, y, alpha and theta against time."""
    fig = Figure(figsize=(7, 9))
    axes = fig.subplots(len(PANELS), 1, sharex=True)
    t = trajectory["time_s"]
    for ax, (column, label, factor) in zip(axes, PANELS):
        ax.plot(t, trajectory[column] * factor, lw=0.8)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title)
    fig.tight_layout()
    _save(fig, path)


SWEEP_PANELS = (("axial_displacement_m", "axial displacement at t_end [um]"),
                ("settled_speed_m_per_s", "settled swimming speed [um/s]"))


def sweep_figure(table: pd.DataFrame, swept: list[tuple[str, str]], mode: str, title: str,
                 path: str | os.PathLike) -> None:
    """Axial displacement at t_end and settled swimming speed against the swept
    parameter(s); ``swept`` holds (column, dotted key) pairs. One column of panels per
    parameter for a one-at-a-time sweep (the points that varied it); for a product, the first
    parameter on the axis and one line per value of the rest. Both in micrometres."""
    if mode == "product":
        fig = Figure(figsize=(6.5, 7))
        axes = fig.subplots(2, 1, squeeze=False)
        x, others = swept[0][0], [column for column, _ in swept[1:]]
        for ax, (metric, label) in zip(axes[:, 0], SWEEP_PANELS):
            groups = table.groupby(others, sort=True) if others else [((), table)]
            for key, group in groups:
                group = group.sort_values(x)
                key = key if isinstance(key, tuple) else (key,)
                name = ", ".join(f"{c}={v:g}" for c, v in zip(others, key)) or None
                good = group[group["status"] == "ok"]
                ax.plot(good[x], good[metric] * 1e6, "o-", label=name)
                _mark_collisions(ax, group[group["status"] != "ok"], x, metric)
            ax.set_xlabel(x)
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
            if others:
                ax.legend(fontsize=8)
    else:
        fig = Figure(figsize=(5 * len(swept), 7))
        axes = fig.subplots(2, len(swept), squeeze=False)
        for col, (column, dotted) in enumerate(swept):
            rows = table[table["varied"] == dotted].sort_values(column)
            good = rows[rows["status"] == "ok"]
            for ax, (metric, label) in zip(axes[:, col], SWEEP_PANELS):
                ax.plot(good[column], good[metric] * 1e6, "o-")
                if metric == "settled_speed_m_per_s":
                    _mark_slopes(ax, good, column, f"d_settled_speed_m_per_s/d_{dotted}")
                _mark_collisions(ax, rows[rows["status"] != "ok"], column, metric)
                ax.set_xlabel(column)
                ax.set_ylabel(label)
                ax.grid(alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    _save(fig, path)


def runs_label(t_end_s) -> str:
    """'8 s runs', or 'runs of 8-20 s' when the sweep varies t_end [s]."""
    low, high = min(t_end_s), max(t_end_s)
    return f"{low:g} s runs" if low == high else f"runs of {low:g}-{high:g} s"


def _mark_slopes(ax, rows: pd.DataFrame, column: str, slope: str) -> None:
    """The local slope d(settled speed)/d(parameter) at each point, as a short tangent (a
    third of the smallest spacing of the points each way), where the table has it."""
    if slope not in rows or len(rows) < 2:
        return
    x = rows[column].to_numpy(float)
    half = np.min(np.diff(np.unique(x))) / 3 if np.unique(x).size > 1 else 0.0
    for xi, yi, di in zip(x, rows["settled_speed_m_per_s"].to_numpy(float),
                          rows[slope].to_numpy(float)):
        if np.isfinite(di):
            ax.plot([xi - half, xi + half], [(yi - di * half) * 1e6, (yi + di * half) * 1e6],
                    "-", color="black", lw=1.6, alpha=0.6)


def _mark_collisions(ax, rows: pd.DataFrame, column: str, metric: str) -> None:
    """Collided or failed runs: a red cross at their value where they have one, else on the axis."""
    if len(rows):
        values = rows[metric].fillna(0.0) * 1e6
        ax.plot(rows[column], values, "rx", label="collided or failed")
