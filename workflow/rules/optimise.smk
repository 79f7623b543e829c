# The stroke optimisation: its own target (`snakemake -c2 optimise`), never part of `all`,
# so the default sweep's work is unchanged.
OPTIMISE = config.get("optimise", {})
OPTIMISE_OBJECTIVES = OPTIMISE.get("objectives", ["speed", "efficiency"])
OPTIMISE_FLUIDS = OPTIMISE.get("fluids", ["carreau", "newtonian"])


rule optimise:
    input:
        expand("results/optimise/{objective}/optimum.parquet", objective=OPTIMISE_OBJECTIVES),


rule optimise_stroke:
    output:
        optimum=report(
            "results/optimise/{objective}/optimum.parquet",
            caption="../report/optimise.rst",
            category="Stroke optimisation",
            labels=lambda w: {"objective": w.objective, "type": "optimum"},
        ),
        history="results/optimise/{objective}/history.parquet",
        starts="results/optimise/{objective}/starts.parquet",
        figures=report(
            expand("results/optimise/{{objective}}/stroke_{fluid}.png", fluid=OPTIMISE_FLUIDS),
            caption="../report/optimise.rst",
            category="Stroke optimisation",
            labels=lambda w: {"objective": w.objective, "type": "stroke figure"},
        ),
        recordings=expand("results/optimise/{{objective}}/optimum_{fluid}.rrd",
                          fluid=OPTIMISE_FLUIDS if RECORDINGS else []),
    log:
        "logs/optimise/{objective}.log",
    wildcard_constraints:
        objective="speed|efficiency",
    params:
        base=config.get("base", {}),
        fluids=OPTIMISE_FLUIDS,
        peak_torque_N_m=OPTIMISE.get("peak_torque_N_m", 6.0e-14),
        waveform=OPTIMISE.get("waveform", "square"),
        recordings=RECORDINGS,
        code=CODE,
    resources:
        **job_resources(runtime=30, mem_mb=3000),
    conda:
        "../envs/scallop.yaml"
    script:
        "../scripts/optimise.py"
