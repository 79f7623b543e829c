"""Results that cannot be read are set aside before the workflow plans its jobs, so that the
run makes them again instead of failing downstream on them; and results no longer in the
config are pruned on request.

A trajectory is checked by its Parquet footer and record, a recording by its end-of-file
footer: both cheap, a few milliseconds per file.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable
from pathlib import Path


def damage(path: str | os.PathLike) -> str | None:
    """Why the result at ``path`` is unreadable, or None (also for a missing file)."""
    path = Path(path)
    if not path.is_file():
        return None
    if path.suffix == ".rrd":
        return recording_damage(path)
    from ..io.trajectory import damage as trajectory_damage

    return trajectory_damage(path)


def recording_damage(path: str | os.PathLike) -> str | None:
    """Why the Rerun recording at ``path`` is incomplete (no end-of-file footer, as when cut
    short), or None if it is whole."""
    # rerun's compiled module, which ``rr.bindings`` names: importing ``rerun`` itself costs
    # about 1.7 s, and this runs at every start of Snakemake.
    from rerun_bindings import check_for_rrd_footer

    try:
        whole = check_for_rrd_footer(str(path))
    except Exception as err:  # noqa: BLE001 - any reading error means a damaged file
        return f"{type(err).__name__}: {err}"
    return None if whole else "no end-of-file footer (cut short)"


def set_aside_damaged(paths: Iterable[str | os.PathLike],
                      log: Callable[[str], None] = print) -> list[Path]:
    """Rename each unreadable result to ``.<name>.damaged`` (kept for inspection, out of the
    readers' globs, removed by prune), saying so in one line each; returns the new names.

    Renaming rather than deleting, because Snakemake reads its workflow before it knows
    whether the run is a dry run: even then nothing is lost."""
    moved = []
    for path in map(Path, paths):
        reason = damage(path)
        if reason is None:
            continue
        aside = path.with_name(f".{path.name}.damaged")  # hidden: no reader picks it up
        os.replace(path, aside)
        log(f"scallop: {path} is damaged ({reason}); moved to {aside.name}, it will be made again")
        moved.append(aside)
    return moved


def stale(root: str | os.PathLike, current: Iterable[str | os.PathLike],
          folders: Iterable[str]) -> list[Path]:
    """Files under ``root``/each of ``folders`` that are not in ``current`` (paths relative
    to ``root``): results of points, sweeps or scenarios no longer in the config."""
    root = Path(root)
    keep = {Path(p) for p in current}
    return sorted(p for folder in folders for p in (root / folder).rglob("*")
                  if p.is_file() and p.relative_to(root) not in keep)


def prune(root: str | os.PathLike, current: Iterable[str | os.PathLike], folders: Iterable[str],
          log: Callable[[str], None] = print) -> list[Path]:
    """Delete the ``stale`` files and the folders they leave empty; one line per file."""
    folders = list(folders)
    removed = stale(root, current, folders)
    for path in removed:
        path.unlink()
        log(f"scallop: pruned {path}")
    for folder in folders:
        base = Path(root) / folder
        for directory in sorted((d for d in base.rglob("*") if d.is_dir()), reverse=True):
            if not any(directory.iterdir()):
                directory.rmdir()
    return removed
