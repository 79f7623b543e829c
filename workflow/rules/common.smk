# Config validation first, then the plan of runs and the small input functions.
from pathlib import Path

from snakemake.exceptions import WorkflowError

from scallop.params import ParameterError
from scallop.pipeline.config import check_config, check_config_file, load_schema
from scallop.pipeline.provenance import code_digest
from scallop.scenarios import SCENARIOS as PAPER_SCENARIOS
from scallop.pipeline.sweeps import (
    SCENARIO_SWEEP,
    application_id,
    build_plan,
    partition_name,
    recording_file,
    trajectory_file,
)

# Defaults live in the package and the schema documents them; the schema does not insert
# them, because the drive's keys depend on its kind. Strings that Snakemake's YAML 1.1 and
# its --config parsing leave where the schema wants a number, a bool or a mapping are read
# again as YAML 1.2 (1e-3, false, {depth: 5}); any problem is one line naming the key.
try:
    for extra_file in workflow.overwrite_configfiles:  # --configfile: repeated keys
        check_config_file(extra_file)
    checked = check_config(config, load_schema(Path(workflow.basedir) / "workflow/schemas/config.schema.yaml"))
    config.clear()
    config.update(checked)
    PLAN = build_plan(config)
except ParameterError as err:
    raise WorkflowError(f"invalid config: {err}") from None

RECORDINGS = config.get("recordings", True)
# Each rule's parameter `code`: the digest of the package code its script imports
# (scallop.pipeline.provenance), so editing the physics re-runs the runs and all that reads
# them, editing a figure module only the figures, and the command line or the docs nothing.
SCRIPTS = Path(workflow.main_snakefile).parent / "workflow/scripts"
CODE = {script.stem: code_digest(script) for script in sorted(SCRIPTS.glob("*.py"))}
ACCESSIBILITY_DEPTH = config.get("accessibility", {}).get("depth", 4)
SWEEPS = [name for name in PLAN.sweeps if name != SCENARIO_SWEEP]
SCENARIO_POINTS = {p.scenario: p for p in PLAN.sweeps[SCENARIO_SWEEP]}


wildcard_constraints:
    sweep="|".join(SWEEPS) or "NO_SWEEPS",
    scenario="|".join(SCENARIO_POINTS),


def job_resources(runtime, mem_mb, cpus_per_task=1):
    """Resources of a job: runtime [min], memory [MB], cores; plus the SLURM partition when
    the config names one (`--config slurm_partition=NAME`)."""
    resources = dict(runtime=runtime, mem_mb=mem_mb, cpus_per_task=cpus_per_task)
    if config.get("slurm_partition"):
        resources["slurm_partition"] = config["slurm_partition"]
    return resources


def chunk_outputs(chunk):
    files = [trajectory_file(p) for p in chunk.points]
    if RECORDINGS:
        files += [recording_file(p) for p in chunk.points]
    return files


def chunk_jobs(chunk):
    """Everything a chunk job needs, as plain data (also what re-runs it when it changes)."""
    return [
        {
            "params": p.params.to_dict(),
            "point": p.describe(),
            "trajectory": trajectory_file(p),
            "recording": recording_file(p) if RECORDINGS else None,
            "application_id": application_id(p.sweep),
        }
        for p in chunk.points
    ]


def sweep_trajectories(wildcards):
    return [trajectory_file(p) for p in PLAN.sweeps[wildcards.sweep]]


def sweep_columns(sweep):
    """(partition column, dotted key) of each swept parameter."""
    return [[partition_name(key), key] for key in PLAN.swept[sweep]]


def scenario_trajectory(wildcards):
    return trajectory_file(SCENARIO_POINTS[wildcards.scenario])


def all_targets():
    targets = [trajectory_file(p) for points in PLAN.sweeps.values() for p in points]
    if RECORDINGS:
        targets += [recording_file(p) for points in PLAN.sweeps.values() for p in points]
    targets += expand("results/tables/{sweep}.{ext}", sweep=SWEEPS, ext=["parquet", "csv"])
    targets += ["results/tables/paper_scenarios.parquet", "results/tables/paper_scenarios.csv"]
    targets += expand("results/figures/scenario_{scenario}.png", scenario=SCENARIO_POINTS)
    targets += expand("results/figures/sweep_{sweep}.png", sweep=SWEEPS)
    targets += ["results/accessibility/brackets.parquet", "results/accessibility/brackets.csv"]
    return targets
