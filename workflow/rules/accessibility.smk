rule accessibility:
    output:
        parquet="results/accessibility/brackets.parquet",
        csv="results/accessibility/brackets.csv",
        html=report(
            "results/accessibility/brackets.html",
            caption="../report/accessibility.rst",
            category="Accessibility",
            labels={"type": "rank table"},
        ),
    log:
        "logs/accessibility.log",
    params:
        depth=ACCESSIBILITY_DEPTH,
        code=CODE["accessibility"],
    resources:
        **job_resources(runtime=20, mem_mb=4000),
    conda:
        "../envs/scallop.yaml"
    script:
        "../scripts/accessibility.py"
