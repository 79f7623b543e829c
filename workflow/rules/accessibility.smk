rule accessibility:
    output:
        parquet="results/accessibility/brackets.parquet",
        csv=report(
            "results/accessibility/brackets.csv",
            caption="../report/accessibility.rst",
            category="Accessibility",
            labels={"type": "rank table"},
        ),
    log:
        "logs/accessibility.log",
    params:
        depth=ACCESSIBILITY_DEPTH,
        code=CODE,
    resources:
        **job_resources(runtime=20, mem_mb=4000),
    conda:
        "../envs/scallop.yaml"
    script:
        "../scripts/accessibility.py"
