"""Which code made a result: the package version and a digest of its source files."""

from __future__ import annotations

import hashlib
from functools import lru_cache
from pathlib import Path


@lru_cache(maxsize=1)
def code_digest() -> str:
    """SHA-256 (first 16 hex digits) of every .py file of the package, in path order.

    The workflow passes it to every job as a parameter, so a change to the physics re-runs
    the results it affects; a version number alone would miss unreleased edits."""
    root = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]
