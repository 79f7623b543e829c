# scallop: sweeps of the two-link microscallop model in a Carreau fluid.
#
#   snakemake -c2                       run everything in config/config.yaml
#   snakemake -c2 --report report.html  the report with every figure and table
#
# Rules are thin: each calls a script in workflow/scripts/, which calls the scallop package.


configfile: "config/config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/tables.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/accessibility.smk"


report: "workflow/report/workflow.rst"


rule all:
    default_target: True
    input:
        all_targets(),
