"""The one way scallop writes a file: to a temporary name beside it, renamed on success.

A crash, a kill or an exception never leaves half a file under the final name, and the
temporary file is removed on failure.
"""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def atomic_path(path: str | os.PathLike):
    """Yield a temporary path beside ``path``; rename it onto ``path`` only if the block
    succeeds, so a crash never leaves a half-written file under the final name."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    os.chmod(tmp, 0o644)  # mkstemp's 0600 would make results unreadable to collaborators
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def write_bytes_atomic(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)


def write_table(table, parquet_path: str | os.PathLike,
                csv_path: str | os.PathLike | None = None,
                html_path: str | os.PathLike | None = None) -> None:
    """Write a pandas DataFrame as Parquet and, if asked, CSV and an HTML page (what the
    workflow's report shows as a table), each atomically."""
    with atomic_path(parquet_path) as tmp:
        table.to_parquet(tmp, index=False)
    if csv_path is not None:
        with atomic_path(csv_path) as tmp:
            table.to_csv(tmp, index=False)
    if html_path is not None:
        with atomic_path(html_path) as tmp:
            tmp.write_text(html_table(table, Path(html_path).stem))


_TABLE_STYLE = ("body{font-family:sans-serif;font-size:13px}"
                "table{border-collapse:collapse}th,td{padding:2px 8px;text-align:right;"
                "border-bottom:1px solid #ddd}th{background:#f3f3f3;position:sticky;top:0}")


def html_table(table, title: str) -> str:
    """A self-contained HTML page holding ``table`` (numbers to 6 significant digits)."""
    body = table.to_html(index=False, na_rep="", border=0,
                         float_format=lambda v: f"{v:.6g}")
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{title}</title>"
            f"<style>{_TABLE_STYLE}</style></head><body>{body}</body></html>\n")
