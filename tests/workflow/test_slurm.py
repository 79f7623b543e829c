"""The sweep on a real SLURM cluster through snakemake-executor-plugin-slurm.

CI brings up a single-node cluster on localhost (.ci/slurm-up.sh) and sets
SCALLOP_REQUIRE_SLURM=1, so there this test runs or fails. Elsewhere it runs where a SLURM
cluster answers and is skipped, saying why, where none does."""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess

import pytest

from tests.support.workflow import ROOT, make_workdir, snakemake, tables

pytestmark = pytest.mark.slurm
TARGETS = ["results/tables/n_x_period.csv", "results/tables/paper_scenarios.csv"]


def unavailable() -> str | None:
    """Why SLURM cannot be used here, or None."""
    if shutil.which("sinfo") is None:
        return "sinfo is not on PATH"
    if importlib.util.find_spec("snakemake_executor_plugin_slurm") is None:
        return "snakemake-executor-plugin-slurm is not installed"
    try:
        states = subprocess.run(["sinfo", "-h", "-o", "%T"], capture_output=True, text=True,
                                timeout=20).stdout.split()
    except (OSError, subprocess.TimeoutExpired) as err:
        return f"sinfo failed ({err})"
    if not any(s.rstrip("*") in ("idle", "mixed", "allocated") for s in states):
        return f"no SLURM node is up (sinfo: {states or 'nothing'})"
    return None


@pytest.fixture(scope="module")
def cluster():
    reason = unavailable()
    if reason is not None:
        if os.environ.get("SCALLOP_REQUIRE_SLURM"):
            pytest.fail(f"SCALLOP_REQUIRE_SLURM is set but SLURM is unusable: {reason}")
        pytest.skip(f"SLURM test skipped: {reason}")


def test_sweep_on_slurm_gives_the_local_tables(cluster, tmp_path):
    local = make_workdir(tmp_path / "local", "config_slurm")
    snakemake(local, *TARGETS)
    remote = make_workdir(tmp_path / "slurm", "config_slurm")
    proc = snakemake(remote, "--workflow-profile", str(ROOT / "workflow/profiles/slurm"),
                     "--seconds-between-status-checks", "1",
                     "--slurm-init-seconds-before-status-checks", "1", *TARGETS)
    assert tables(remote) == tables(local)
    # every job really went through sbatch
    output = proc.stdout + proc.stderr
    submitted = output.count("has been submitted with SLURM jobid")
    dry = snakemake(local, "-n", "--forceall", *TARGETS).stdout
    jobs = sum(1 for line in dry.splitlines() if line.startswith("rule "))
    assert submitted == jobs, output[-2000:]
