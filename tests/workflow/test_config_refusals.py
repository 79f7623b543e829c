"""The workflow's own refusals, through Snakemake: a bad config file named by its line or key,
numbers as written and alias bombs refused, the documented overrides working, the lint clean."""

import pytest

from tests.support.workflow import ROOT, config_file, snakemake


def test_workflow_lints_clean(tmp_path):
    proc = snakemake(ROOT, "--lint")
    assert "Congratulations, your workflow is in a good condition!" in proc.stdout + proc.stderr


def _dry_run(tmp_path, text: bytes, *args):
    (tmp_path / "config").mkdir()
    (tmp_path / "config/config.yaml").write_bytes(text)
    return snakemake(tmp_path, "-n", *args, check=False)


TINY_TEXT = config_file().read_bytes()


@pytest.mark.parametrize("text, needle", [
    (TINY_TEXT + b"chunk_size: 4\n", "found key 'chunk_size' twice"),
    (TINY_TEXT + b"sweeps: {}\n", "found key 'sweeps' twice"),
    (TINY_TEXT.replace(b"t_end_s: 8.0", b"t_end_s: [8.0"), "invalid YAML at line 5, column"),
    (TINY_TEXT + b"# caf\xe9\n", "is not UTF-8 text"),
    (TINY_TEXT + b"sweps: {}\n", "sweps = {}: unknown key; known keys here"),
    (TINY_TEXT.replace(b"t_end_s: 8.0", b"t_end_s: 8_0"),
     "base.solver.t_end_s = '8_0': is 80 to YAML 1.1 (Snakemake)"),
])
def test_workflow_bad_config_file_names_line_or_key(tmp_path, text, needle):
    proc = _dry_run(tmp_path, text)
    assert proc.returncode != 0
    message = proc.stdout + proc.stderr
    assert needle in message, message[-2000:]
    assert len(message.splitlines()) < 10, message  # no schema dump, no traceback


@pytest.mark.parametrize("override", ["recordings=false", "accessibility={depth: 3}",
                                      "chunk_size=2"])
def test_workflow_documented_overrides_work(tmp_path, override):
    proc = _dry_run(tmp_path, TINY_TEXT.replace(b"t_end_s: 8.0", b"t_end_s: 8e0"),
                    "--config", override)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    if override == "recordings=false":
        assert ".rrd" not in proc.stdout


@pytest.mark.parametrize("args, needle", [
    (["--config", "chunk_size=4_0"], "chunk_size = '4_0': is read by Snakemake as the number 40"),
    (["--config", "accessibility={depth: 4_0}"], "accessibility.depth = '4_0'"),
    (["--configfile", "{bomb}"], "more than 100000 values once aliases are expanded"),
])
def test_workflow_numbers_as_written_and_alias_bombs_are_refused(tmp_path, args, needle):
    """Snakemake reads --config values with Python's int() (4_0 is 40 to it) and --configfile
    with YAML 1.1, sharing aliases; the workflow refuses both before any job."""
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text("a0: &a0 [x, x, x, x, x, x, x, x, x]\n" + "".join(
        f"a{k}: &a{k} [{', '.join([f'*a{k - 1}'] * 9)}]\n" for k in range(1, 9)))
    proc = _dry_run(tmp_path, TINY_TEXT, *[a.replace("{bomb}", str(bomb)) for a in args])
    assert proc.returncode != 0
    message = proc.stdout + proc.stderr
    assert needle in message, message[-2000:]
    assert len(message.splitlines()) < 10, message


def test_workflow_repeated_key_in_a_configfile_is_an_error(tmp_path):
    extra = tmp_path / "extra.yaml"
    extra.write_text("chunk_size: 2\nchunk_size: 3\n")
    proc = _dry_run(tmp_path, TINY_TEXT, "--configfile", str(extra))
    assert proc.returncode != 0
    assert "found key 'chunk_size' twice (first on line 1)" in proc.stdout + proc.stderr
