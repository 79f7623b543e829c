# scallop: sweeps of the two-link microscallop model in a Carreau fluid.
#
#   snakemake -c2                       run everything in config/config.yaml
#   snakemake -c2 --report report.html  the report with every figure and table
#   snakemake -c2 optimise              the stroke optimisation (not part of the default)
#
# Rules are thin: each calls a script in workflow/scripts/, which calls the scallop package.


# Read strictly before Snakemake loads it: a syntax error then names its line and column,
# and a key given twice is an error instead of the last one silently winning.
import os

from snakemake.exceptions import WorkflowError

from scallop.params import ParameterError
from scallop.pipeline.config import check_config_file

try:
    if os.path.exists("config/config.yaml"):
        check_config_file("config/config.yaml")
except ParameterError as err:
    raise WorkflowError(f"invalid config: {err}") from None


configfile: "config/config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/tables.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/recordings.smk"
include: "workflow/rules/accessibility.smk"
include: "workflow/rules/prune.smk"
include: "workflow/rules/optimise.smk"


report: "workflow/report/workflow.rst"


rule all:
    default_target: True
    input:
        all_targets(),
