# The stroke optimisation: its own target (`snakemake -c2 optimise`), never part of `all`,
# so the default sweep's work is unchanged. The defaults are the package's (the schema
# documents them; a test checks that they agree).
from scallop.analysis.optimise import defaults as optimise_defaults

OPTIMISE = config.get("optimise", {})
OPTIMISE_OBJECTIVES = OPTIMISE.get("objectives", list(optimise_defaults.STROKE_OBJECTIVES))
OPTIMISE_FLUIDS = OPTIMISE.get("fluids", list(optimise_defaults.STROKE_FLUIDS))
# The stroke's settings, without the gait's (changing those re-runs only the gait).
OPTIMISE_STROKE = {key: value for key, value in OPTIMISE.items() if key != "gait"}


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
        recordings=expand(
            "results/optimise/{{objective}}/optimum_{fluid}.rrd",
            fluid=OPTIMISE_FLUIDS if RECORDINGS else [],
        ),
    log:
        "logs/optimise/{objective}.log",
    wildcard_constraints:
        objective="|".join(optimise_defaults.STROKE_OBJECTIVES),
    conda:
        "../envs/scallop.yaml"
    resources:
        **job_resources(runtime=30, mem_mb=3000),
    params:
        base=config.get("base", {}),
        settings=OPTIMISE_STROKE,
        recordings=RECORDINGS,
        code=CODE,
    script:
        "../scripts/optimise.py"


# The imposed-gait optimisation of an overdamped chain: its own target
# (`snakemake -c2 optimise_gait`), part of neither `all` nor `optimise`.
OPTIMISE_GAIT = OPTIMISE.get("gait", {})


rule optimise_gait:
    input:
        expand(
            "results/optimise/gait/{objective}/optimum.parquet",
            objective=OPTIMISE_GAIT.get("objectives", list(optimise_defaults.GAIT_OBJECTIVES)),
        ),


rule optimise_gait_objective:
    output:
        optimum=report(
            "results/optimise/gait/{objective}/optimum.parquet",
            caption="../report/optimise_gait.rst",
            category="Gait optimisation",
            labels=lambda w: {"objective": w.objective, "type": "optimum"},
        ),
        history="results/optimise/gait/{objective}/history.parquet",
        starts="results/optimise/gait/{objective}/starts.parquet",
        figures=report(
            [
                "results/optimise/gait/{objective}/loop.png",
                "results/optimise/gait/{objective}/loops.png",
            ],
            caption="../report/optimise_gait.rst",
            category="Gait optimisation",
            labels=lambda w: {"objective": w.objective, "type": "loop figures"},
        ),
        recordings=(["results/optimise/gait/{objective}/optimum.rrd"] if RECORDINGS else []),
    log:
        "logs/optimise/gait_{objective}.log",
    wildcard_constraints:
        objective="|".join(optimise_defaults.GAIT_OBJECTIVES),
    conda:
        "../envs/scallop.yaml"
    resources:
        **job_resources(runtime=30, mem_mb=3000),
    params:
        settings=OPTIMISE_GAIT,
        recordings=RECORDINGS,
        code=CODE,
    script:
        "../scripts/optimise_gait.py"
