"""
# The paper's figure from a run

The asymmetric microscallop of Murthy and Banavar: two plates of 0.8 mm joined at a hinge, in
their Carreau fluid (mu0 = 0.377 Pa s, n = 0.3, lambda = 0.512 s), driven by a square-wave
torque that opens the plates slowly for three quarters of each 4 s period (opening fraction
d = 0.75) and closes them quickly with the balanced closing torque, the one that makes the
stroke periodic. The paper's figures show the torque, the hinge's position x, y, the opening
angle alpha and the body angle theta against time; `scenario_figure` draws the same panels
from a run's table. This run lasts 20 s (five periods) instead of the paper's 100 s.
"""

from scallop import run_metrics, scenario_params, simulate
from scallop.analysis.metrics import summary_line
from scallop.io.trajectory import trajectory_table
from scallop.model.jaxconfig import enable_compilation_cache
from scallop.pipeline.figures import scenario_figure

enable_compilation_cache()  # compiled programs kept on disk: $SCALLOP_JAX_CACHE, else ~/.cache

# %%
# One run: the scenario's parameters (a frozen `RunParams`, every value in SI units), with the
# simulated time shortened, then the model and the metrics of the run.

params = scenario_params("asymmetric", {"solver.t_end_s": 20.0})
run = simulate(params)
metrics = run_metrics(run)
print(summary_line("asymmetric", metrics))
print(f"balanced closing torque: {run.tau_close_N_m:.4g} N m ({run.closing_rule})")
print(f"settled speed: {metrics['settled_speed_m_per_s'] * 1e6:.4g} um/s "
      f"over {metrics['settled_cycles']} settled cycles")

# %%
# The run as a table, one row per saved instant (20 per second), the columns a trajectory
# file holds, then the paper's panels. The scallop swims along its body axis, a net step
# forward of about 6 um per period once settled.

frame = trajectory_table(run, metrics).to_pandas()
fig = scenario_figure(frame, "asymmetric scallop, d = 0.75, T = 4 s, first 20 s")
