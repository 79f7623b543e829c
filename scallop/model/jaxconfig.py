"""JAX set-up shared by every module: float64 everywhere, and an opt-in persistent cache.

JAX's precision flag is process-global; the model needs float64 (tolerances of 1e-8 and
third derivatives for the accessibility analysis), so importing scallop's model turns it on.
"""

from __future__ import annotations

import os
from pathlib import Path

# Equinox (under diffrax) reports runtime errors through host callbacks by default, and a
# program with a host callback can be neither exported nor kept in the persistent cache.
# scallop reads the solver's result code itself (throw=False), so a NaN result is enough.
# This must be set before equinox is first imported.
os.environ.setdefault("EQX_ON_ERROR", "nan")

import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)

CACHE_ENV = "SCALLOP_JAX_CACHE"


def default_cache_dir() -> Path:
    """``$SCALLOP_JAX_CACHE``, else ``$XDG_CACHE_HOME/scallop/jax`` (``~/.cache/scallop/jax``)."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV])
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    return base / "scallop" / "jax"


def enable_compilation_cache(path: str | os.PathLike | None = None) -> Path | None:
    """Keep compiled XLA programs on disk so a new process skips compilation.

    Called by the command line and the workflow scripts, not on import: a library should not
    write to a user's disk unasked. Setting ``SCALLOP_JAX_CACHE=off`` disables it."""
    if os.environ.get(CACHE_ENV, "").lower() == "off":
        return None
    cache = Path(path) if path is not None else default_cache_dir()
    cache.mkdir(parents=True, exist_ok=True)
    jax.config.update("jax_compilation_cache_dir", str(cache))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)
    return cache
