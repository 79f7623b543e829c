"""Helpers for the tests that drive Snakemake in temporary working directories.

Their configs are the small ones under ``.test/`` (Snakemake's convention: ``.test/config/``
is the tests' main config, ``snakemake -c2 -d .test`` runs it; ``.test/config_<case>/`` the
others); a test that changes one thing changes it in a copy."""

from __future__ import annotations

import hashlib
import os
import re
import subprocess
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(sys.executable).parent
SNAKEMAKE = str(BIN / "snakemake")
TEST_CONFIGS = ROOT / ".test"


def config_file(name: str = "config") -> Path:
    """``.test/<name>/config.yaml``: ``config`` (the tiny sweep most tests run),
    ``config_slurm``, ``config_chains``, ``config_provenance``."""
    return TEST_CONFIGS / name / "config.yaml"


def load_config(name: str = "config") -> dict:
    return yaml.safe_load(config_file(name).read_text())


def make_workdir(path: Path, config: dict | str) -> Path:
    """A work folder whose ``config/config.yaml`` is ``config``: a dict, or the name of a
    ``.test`` config, copied as it is."""
    (path / "config").mkdir(parents=True, exist_ok=True)
    target = path / "config/config.yaml"
    if isinstance(config, str):
        target.write_bytes(config_file(config).read_bytes())
    else:
        target.write_text(yaml.safe_dump(config, sort_keys=False))
    return path


def snakemake(workdir: Path, *args: str, check: bool = True) -> subprocess.CompletedProcess:
    """Run the repository's Snakefile in ``workdir`` with the venv's tools on PATH (jobs
    submitted to SLURM inherit it)."""
    cmd = [SNAKEMAKE, "-s", str(ROOT / "Snakefile"), "-d", str(workdir), "-c2", *args]
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}"}
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=workdir, env=env)
    if check and proc.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} failed:\n{proc.stdout[-3000:]}\n"
                             f"{proc.stderr[-3000:]}")
    return proc


def job_counts(dry_run_output: str) -> dict[str, int]:
    """Rule -> job count from the 'Job stats' table of a dry run."""
    table = dry_run_output.split("Job stats:")[1].split("Reasons:")[0]
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\w+)\s+(\d+)$", table, re.M)
            if m.group(1) != "total"}


def tables(workdir: Path) -> dict[str, bytes]:
    """The CSV tables of a run, by file name."""
    return {p.name: p.read_bytes() for p in sorted((workdir / "results/tables").glob("*.csv"))}


def checksums(workdir: Path) -> dict[str, tuple[str, int]]:
    """Content hash and modification time of every result file."""
    return {str(p.relative_to(workdir)): (hashlib.sha256(p.read_bytes()).hexdigest(),
                                          p.stat().st_mtime_ns)
            for p in sorted((workdir / "results").rglob("*")) if p.is_file()}
