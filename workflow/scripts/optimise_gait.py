"""The imposed-gait optimisation for one objective: gait table, history, starts, figures,
recording."""

import sys
from pathlib import Path


def main(settings, objective, recordings, out_dir, log):
    from scallop.analysis.optimise import defaults as d
    from scallop.analysis.optimise.gait import gait_problem
    from scallop.model.jaxconfig import enable_compilation_cache
    from scallop.pipeline.optimisation import run_optimisation, summary_lines
    from scallop.scenarios import scenario_params

    enable_compilation_cache()
    base = scenario_params(settings.get("scenario", d.GAIT_SCENARIO),
                           {"geometry.links": settings.get("links", d.GAIT_LINKS)})
    problem = gait_problem(
        base, objective, settings.get("min_displacement_body_lengths", d.GAIT_MIN_BODY_LENGTHS),
        harmonics=settings.get("harmonics", d.GAIT_HARMONICS),
        family=settings.get("family", d.GAIT_FAMILY),
        bound_rad=settings.get("angle_bound_rad", d.GAIT_BOUND_RAD))

    def progress(fluid, row):
        print(f"start {row.start} iteration {row.iteration}: objective {row.objective:.6e}, "
              f"min constraint {row.min_constraint:+.3e}, step {row.step:.3e} rad",
              file=log, flush=True)

    table = run_optimisation(problem, out_dir, progress=progress, recordings=recordings)
    print("\n".join(summary_lines(problem, table)), file=log, flush=True)


sys.stderr = open(snakemake.log[0], "w")
main(snakemake.params.settings, snakemake.wildcards.objective, snakemake.params.recordings,
     Path(snakemake.output.optimum).parent, sys.stderr)
