"""The stroke optimisation for one objective: optimum, history, starts, figures, recordings."""

import sys
from pathlib import Path


def main(base, settings, objective, recordings, out_dir, log):
    from scallop.analysis.optimise import defaults as d
    from scallop.analysis.optimise.stroke import StrokeProblem, waveform_base
    from scallop.model.jaxconfig import enable_compilation_cache
    from scallop.params import RunParams
    from scallop.pipeline.optimisation import run_optimisation, summary_lines

    enable_compilation_cache()
    waveform = settings.get("waveform", d.WAVEFORM)
    problem = StrokeProblem(waveform_base(RunParams.from_dict(base), waveform), objective,
                            settings.get("peak_torque_N_m", d.PEAK_TORQUE_N_M))

    def progress(fluid, row):
        constraints = " ".join(f"{v:+.3e}" for v in row.constraints.values())
        print(f"{fluid} start {row.start} iteration {row.iteration}: objective "
              f"{row.objective:.6e}, constraints {constraints}, step {row.step:.3e}",
              file=log, flush=True)

    table = run_optimisation(problem, out_dir, settings.get("fluids", d.STROKE_FLUIDS),
                             progress=progress, recordings=recordings)
    print("\n".join(summary_lines(problem, table)), file=log, flush=True)


sys.stderr = open(snakemake.log[0], "w")
main(snakemake.params.base, snakemake.params.settings, snakemake.wildcards.objective,
     snakemake.params.recordings, Path(snakemake.output.optimum).parent, sys.stderr)
