"""What a run reports: displacement, speed, per-cycle figures, energy."""

from __future__ import annotations

import math

import numpy as np

from ..model.simulation import WORK, Trajectory


def _axis(theta_rad: float) -> np.ndarray:
    return np.array([math.cos(theta_rad), math.sin(theta_rad)])


def per_cycle_axial_displacement_m(traj: Trajectory) -> np.ndarray:
    """(c-1,) hinge displacement along the initial body axis over each whole period [m]."""
    along = traj.cycle_states[:, :2] @ _axis(traj.params.initial.theta_rad)
    return np.diff(along)


def per_cycle_work_J(traj: Trajectory) -> np.ndarray:
    """(c-1,) actuation work over each whole period [J]."""
    return np.diff(traj.cycle_states[:, WORK])


def settled(values: np.ndarray, skip: int) -> np.ndarray:
    """The values after the first ``skip`` transient cycles; all of them if none are left."""
    return values[skip:] if values.size > skip else values


def first_joint_angle(columns: dict[str, np.ndarray]) -> np.ndarray:
    """The opening angle of joint 1 [rad]: alpha_rad for two links, alpha_1_rad for more."""
    return columns["alpha_rad"] if "alpha_rad" in columns else columns["alpha_1_rad"]


def run_metrics(traj: Trajectory) -> dict[str, float | int | str | None]:
    """Every scalar a run reports, with its unit in its name (alpha_*: joint 1)."""
    c = traj.columns
    alpha = first_joint_angle(c)
    start = np.array([c["x_m"][0], c["y_m"][0]])
    end = np.array([c["x_m"][-1], c["y_m"][-1]])
    theta0 = traj.params.initial.theta_rad
    duration = traj.t_final_s - float(c["time_s"][0])
    displacement = float(np.linalg.norm(end - start))
    skip = traj.params.solver.settle_cycles
    per_cycle = settled(per_cycle_axial_displacement_m(traj), skip)
    per_cycle_mean = float(per_cycle.mean()) if per_cycle.size else math.nan
    work_cycle = settled(per_cycle_work_J(traj), skip)
    work, dissipated = float(c["work_in_J"][-1]), float(c["dissipated_J"][-1])
    kinetic_change = float(c["kinetic_energy_J"][-1] - c["kinetic_energy_J"][0])
    scale = max(abs(work), abs(dissipated), np.finfo(float).tiny)
    return {
        "status": traj.status,
        "t_final_s": traj.t_final_s,
        "displacement_m": displacement,
        "axial_displacement_m": float((end - start) @ _axis(theta0)),
        "lateral_displacement_m": float((end - start) @ _axis(theta0 + math.pi / 2)),
        "mean_speed_m_per_s": displacement / duration if duration > 0 else math.nan,
        "axial_displacement_per_cycle_m": per_cycle_mean,
        # The speed on settled cycles does not depend on where in a cycle the run ends; the
        # displacement at t_end does, by up to the stroke's excursion.
        "settled_speed_m_per_s": per_cycle_mean / traj.params.drive.period_s,
        "settled_cycles": int(per_cycle.size),
        "energy_per_cycle_J": float(work_cycle.mean()) if work_cycle.size else math.nan,
        "alpha_min_rad": float(np.min(alpha)),
        "alpha_max_rad": float(np.max(alpha)),
        "alpha_range_rad": float(np.ptp(alpha)),
        "theta_drift_rad": float(np.max(np.abs(c["theta_rad"] - theta0))),
        "work_in_J": work,
        "dissipated_J": dissipated,
        "kinetic_energy_change_J": kinetic_change,
        "power_balance_residual": abs(work - dissipated - kinetic_change) / scale,
        "tau_close_N_m": traj.tau_close_N_m,
        "closing_rule": traj.closing_rule,
        "solver_steps": traj.steps,
    }


def summary_line(name: str, metrics: dict) -> str:
    """One line for the command line: displacements in um, speed in um/s."""
    return (
        f"{name}: displacement {metrics['displacement_m'] * 1e6:.3f} um, "
        f"axial {metrics['axial_displacement_m'] * 1e6:.3f} um, "
        f"mean speed {metrics['mean_speed_m_per_s'] * 1e6:.4f} um/s, "
        f"status {metrics['status']}"
    )

