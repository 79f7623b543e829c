"""The stroke optimisation for one objective: optimum, history, starts, figures, recordings."""

import sys
from pathlib import Path


def main(base, objective, fluids, peak_torque_N_m, recordings, out_dir, log, waveform):
    from scallop.model.jaxconfig import enable_compilation_cache
    from scallop.params import RunParams
    from scallop.pipeline.optimisation import run_optimisation, summary_lines

    enable_compilation_cache()

    def progress(fluid, row):
        print(f"{fluid} start {row['start']} iteration {row['iteration']}: objective "
              f"{row['objective']:.6e}, constraints {row['peak_torque_margin']:+.3e} "
              f"{row['opening_margin']:+.3e} {row['closing_margin']:+.3e}, step "
              f"{row['step_unit']:.3e}", file=log, flush=True)

    table = run_optimisation(RunParams.from_dict(base), out_dir, objective, fluids,
                             peak_torque_N_m, progress=progress, recordings=recordings,
                             waveform=waveform)
    print("\n".join(summary_lines(table)), file=log, flush=True)


sys.stderr = open(snakemake.log[0], "w")
main(snakemake.params.base, snakemake.wildcards.objective, snakemake.params.fluids,
     snakemake.params.peak_torque_N_m, snakemake.params.recordings,
     Path(snakemake.output.optimum).parent, sys.stderr, snakemake.params.waveform)
