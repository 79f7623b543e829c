"""Provenance through Snakemake: editing one layer of the package reruns only the jobs that
depend on it."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

from tests.support.workflow import ROOT, SNAKEMAKE, job_counts, load_config, make_workdir


def _copy_repository(target: Path) -> Path:
    target.mkdir(parents=True)
    for name in ("Snakefile", "workflow", "config", "scallop"):
        source = ROOT / name
        if source.is_dir():
            shutil.copytree(source, target / name, symlinks=True,
                            ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(source, target / name)
    return target


def _snakemake(repo: Path, workdir: Path, *args: str) -> str:
    bin_dir = Path(SNAKEMAKE).parent
    env = {**os.environ, "PYTHONPATH": str(repo),
           "PATH": f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}"}
    proc = subprocess.run([SNAKEMAKE, "-s", str(repo / "Snakefile"), "-d", str(workdir), "-c2",
                           *args], capture_output=True, text=True, cwd=workdir, env=env)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return proc.stdout


@pytest.mark.slow
def test_editing_one_layer_reruns_only_its_jobs(tmp_path):
    """A copy of the repository (its package run through PYTHONPATH) runs a tiny config;
    then a label changed in the figure module re-runs figure jobs only, and a docstring in
    the physics or an edit to the command line re-runs nothing."""
    repo = _copy_repository(tmp_path / "repo")
    workdir = tmp_path / "work"
    make_workdir(workdir, "config_provenance")
    config = load_config("config_provenance")
    _snakemake(repo, workdir)
    assert "Nothing to be done" in _snakemake(repo, workdir, "-n")

    fluid = repo / "scallop/model/fluid.py"
    fluid.write_text(fluid.read_text().replace('"""', '"""Edited docstring. ', 1))
    cli = repo / "scallop/cli/simulate.py"
    cli.write_text(cli.read_text() + "\n\ndef _unused() -> int:\n    return 1\n")
    assert "Nothing to be done" in _snakemake(repo, workdir, "-n")

    figures = repo / "scallop/pipeline/figures.py"
    text = figures.read_text()
    assert '"time_s": "time"' in text
    figures.write_text(text.replace('"time_s": "time"', '"time_s": "t"'))
    counts = job_counts(_snakemake(repo, workdir, "-n"))
    assert counts == {"scenario_figure": len(config["scenarios"]), "sweep_figure": 1, "all": 1}
