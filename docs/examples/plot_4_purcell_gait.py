"""
# Purcell's gait loop

Purcell's three-link swimmer, overdamped in a Newtonian fluid: three equal links of 1 mm
whose two joint angles follow a square in shape space, one joint moving at a time
(`purcell_square`: half-side pi/3, one cycle per second). A reciprocal stroke cannot swim
without inertia (the scallop theorem); a loop that encloses an area does. `gait_loop_figure`
draws the loop the joints run through and the net displacement per cycle of the swimming
point, the length-weighted centroid of the links' midpoints. Four cycles here: two settle
(`solver.settle_cycles`), two are averaged.
"""

from matplotlib.figure import Figure

from scallop import run_metrics, scenario_params, simulate
from scallop.io.trajectory import trajectory_table
from scallop.model.jaxconfig import enable_compilation_cache
from scallop.pipeline.figures import axis, column_values, gait_loop_figure, total_length_m

enable_compilation_cache()  # compiled programs kept on disk: $SCALLOP_JAX_CACHE, else ~/.cache

# %%
# The run, saved at 50 instants per second.

params = scenario_params("purcell_square", {"solver.t_end_s": 4.0,
                                            "solver.output_rate_Hz": 50.0})
run = simulate(params)
metrics = run_metrics(run)
frame = trajectory_table(run, metrics).to_pandas()
step = metrics["displacement_per_cycle_m"]
print(f"displacement per cycle: {step * 1e6:.2f} um "
      f"({step / total_length_m(frame):.4f} body lengths), "
      f"direction {metrics['swimming_direction_rad']:.3f} rad from the body axis")

# %%
# The gait as a loop in the plane of the two joint angles, run once per cycle.

loop = gait_loop_figure(frame, "Purcell's square gait", metrics=metrics)

# %%
# The swimmer's net motion: the base joint's x and y against time. Each cycle moves it
# back and forth, with a net step forward per cycle.

t = frame["time_s"]
motion = Figure(figsize=(7, 4))
axes = motion.subplots(2, 1, sharex=True)
for ax, column in zip(axes, ("x_m", "y_m")):
    shown = axis(column)
    ax.plot(t, column_values(frame, column) * shown.factor, lw=1.0)
    ax.set_ylabel(shown.label)
    ax.grid(alpha=0.3)
axes[-1].set_xlabel(axis("time_s").label)
motion.suptitle("Purcell's swimmer: the base joint over four cycles")
motion.tight_layout()
