"""
# An optimal stroke

The square-wave stroke of the torque-driven scallop with the largest settled speed along its
body axis, at a bound on the torque: the opening torque and the balanced closing torque may
not exceed 6e-14 N m, just above the paper's stroke (whose closing torque is 5.85e-14 N m).
The variables are the opening fraction d and the opening torque; the period stays 4 s.
`StrokeProblem.evaluate` balances a stroke and returns the objective and the constraints with
their derivatives (by the forward sensitivities), so that each evaluation is one
differentiated solve; `optimise` runs SLSQP on them. Five periods per evaluation, two
discarded as transient.
"""

import numpy as np
from matplotlib.figure import Figure

from scallop import scenario_params
from scallop.analysis.optimise import optimise
from scallop.analysis.optimise.stroke import PAPER_STROKE, StrokeProblem
from scallop.model.jaxconfig import enable_compilation_cache
from scallop.pipeline.figures import axis

enable_compilation_cache()  # compiled programs kept on disk: $SCALLOP_JAX_CACHE, else ~/.cache

problem = StrokeProblem(scenario_params("asymmetric"), objective="speed", cycles=5)
d_name, tau_name = problem.variable_names
print(f"variables {problem.variable_names}, bounds [SI]:\n{problem.variable_bounds()}")

# %%
# The objective over a coarse grid of strokes, and the least margin of its constraints
# (>= 0 where the stroke is allowed; the peak-torque one, the bound less the balanced
# closing torque, is the one that binds here).

d_grid = np.linspace(0.3, 0.85, 6)
tau_grid = np.linspace(0.3, 1.0, 6) * problem.peak_torque_N_m
speed = np.empty((tau_grid.size, d_grid.size))
margin = np.empty_like(speed)
for i, tau in enumerate(tau_grid):
    for j, d in enumerate(d_grid):
        ev = problem.evaluate([d, tau])
        speed[i, j] = ev.objective
        margin[i, j] = np.min(ev.constraints)
print(f"{np.sum(margin >= 0)} of {margin.size} grid strokes within the torque bound")

# %%
# SLSQP from the paper's stroke, a few iterations: the derivatives make each step one
# evaluation.

paper = [PAPER_STROKE[d_name], PAPER_STROKE[tau_name]]
best = optimise(problem, starts=[paper], max_iterations=12)
for row in best.history:
    print(f"iteration {row.iteration:2}: speed {row.objective * 1e6:.4f} um/s, "
          f"d = {row.values[d_name]:.4f}, tau_open = {row.values[tau_name]:.4g} N m, "
          f"least constraint {row.min_constraint:+.2e}")
paper_speed = problem.evaluate(paper).objective
print(f"the paper's stroke: {paper_speed * 1e6:.4f} um/s; the optimum: "
      f"{best.evaluation.objective * 1e6:.4f} um/s, closing torque "
      f"{best.details['tau_close_N_m']:.4g} N m; KKT residual {best.kkt_residual:.1e}")

# %%
# The axial speed over the strokes, and the path SLSQP took from the paper's stroke to the
# optimum on the torque bound (the white line: the balanced closing torque reaches the bound
# there; strokes beyond it are hatched). The grid is coarse, so the line is approximate; the
# optimiser's points are exact.

x, y, v = axis("drive_opening_fraction"), axis("drive_tau_open_N_m"), axis("axial_speed_m_per_s")
fig = Figure(figsize=(6.5, 4.8))
ax = fig.subplots()
mesh = ax.contourf(d_grid, tau_grid * y.factor, speed * v.factor, levels=12, cmap="viridis")
ax.contourf(d_grid, tau_grid * y.factor, margin, levels=[margin.min() - 1, 0.0],
            colors="none", hatches=["//"])
ax.contour(d_grid, tau_grid * y.factor, margin, levels=[0.0], colors="white", linewidths=1.5)
path = np.array([[row.values[d_name], row.values[tau_name]] for row in best.history])
path = np.vstack([paper, path])
ax.plot(path[:, 0], path[:, 1] * y.factor, ".-", color="black", lw=1.0, label="SLSQP")
ax.plot(*paper[:1], paper[1] * y.factor, "s", color="tab:orange", label="the paper's stroke")
ax.plot(best.evaluation.values[0], best.evaluation.values[1] * y.factor, "*", color="red",
        ms=13, label="optimum")
fig.colorbar(mesh, ax=ax, label=v.label)
ax.set_xlabel(x.label)
ax.set_ylabel(y.label)
ax.legend(fontsize=8, loc="lower left")
fig.suptitle("settled axial speed by stroke, closing torque balanced, "
             f"|tau| <= {problem.peak_torque_N_m * y.factor:g} {y.unit}")
fig.tight_layout()
