"""The imposed-gait optimisation for one objective: gait table, history, starts, figures,
recording."""

import sys
from pathlib import Path


def main(gait, objective, recordings, out_dir, log):
    from scallop.analysis.gait_optimise import GaitProblem
    from scallop.model.jaxconfig import enable_compilation_cache
    from scallop.pipeline.gait_optimisation import run_gait_optimisation, summary_lines
    from scallop.scenarios import scenario_params

    enable_compilation_cache()
    base = scenario_params(gait.get("scenario", "purcell_circle"),
                           {"geometry.links": gait.get("links", 3)})
    problem = GaitProblem(
        base, objective, gait.get("harmonics", 3), gait.get("family", "odd"),
        gait.get("angle_bound_rad", 2.0),
        min_body_lengths=(gait.get("min_displacement_body_lengths", 0.08)
                          if objective == "efficiency" else None))

    def progress(row):
        print(f"start {row['start']} iteration {row['iteration']}: objective "
              f"{row['objective']:.6e}, min constraint {row['min_constraint']:+.3e}, step "
              f"{row['step_rad']:.3e} rad", file=log, flush=True)

    table = run_gait_optimisation(problem, out_dir, progress=progress, recordings=recordings)
    print("\n".join(summary_lines(table)), file=log, flush=True)


sys.stderr = open(snakemake.log[0], "w")
main(snakemake.params.gait, snakemake.wildcards.objective, snakemake.params.recordings,
     Path(snakemake.output.optimum).parent, sys.stderr)
