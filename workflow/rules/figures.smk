rule scenario_figure:
    input:
        scenario_trajectory,
    output:
        report(
            "results/figures/scenario_{scenario}.png",
            caption="../report/scenario_figure.rst",
            category="Paper scenarios",
            labels={"scenario": "{scenario}", "type": "panels"},
        ),
    log:
        "logs/figures/scenario_{scenario}.log",
    params:
        code=CODE["scenario_figure"],
    resources:
        **job_resources(runtime=10, mem_mb=1000),
    conda:
        "../envs/scallop.yaml"
    script:
        "../scripts/scenario_figure.py"


rule sweep_figure:
    input:
        "results/tables/{sweep}.parquet",
    output:
        report(
            "results/figures/sweep_{sweep}.png",
            caption="../report/sweep_figure.rst",
            category="Sweeps",
            subcategory="{sweep}",
            labels={"sweep": "{sweep}", "type": "figure"},
        ),
    log:
        "logs/figures/sweep_{sweep}.log",
    params:
        swept=lambda wildcards: sweep_columns(wildcards.sweep),
        mode=lambda wildcards: PLAN.modes[wildcards.sweep],
        code=CODE["sweep_figure"],
    resources:
        **job_resources(runtime=10, mem_mb=1000),
    conda:
        "../envs/scallop.yaml"
    script:
        "../scripts/sweep_figure.py"
