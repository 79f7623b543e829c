"""JAX set-up for the model: float64, equinox's error mode, the compile options of the
integrators (``jit``), and the opt-in program cache.

Importing ``scallop.model`` (any of its modules) does two things to the process, once:

- turns on ``jax_enable_x64``: the model needs float64 (tolerances of 1e-8, third
  derivatives in the accessibility analysis), and JAX's flag is process-global;
- sets ``EQX_ON_ERROR=nan`` in the environment unless it is already set and unless equinox
  is already imported. Equinox reads that variable once, when it is first imported, and its
  error checks consult the value at trace time. In mode ``nan`` a failed check returns NaN
  instead of calling back to the host; scallop reads the solver's result code itself
  (``throw=False``), and a program without host callbacks can be exported and cached.

Nothing is written to disk unless ``enable_compilation_cache()`` is called (the command line
and the workflow scripts do): that one call, and nothing else, switches on both JAX's
persistent XLA cache and scallop's exported programs. Setting ``jax_compilation_cache_dir``
yourself gives JAX's cache only.

The cache only saves time, so it never stops a run: a folder that cannot be made or written,
or without ``CACHE_ROOM_BYTES`` free, is not used (one line on stderr says so), and a cache
file that cannot be written (``write_cache_file``, every writer of a compiled program) turns
both caches off with one line, and the run goes on compiling in memory.
"""

from __future__ import annotations

import errno
import os
import sys
import warnings
from pathlib import Path

if "equinox" not in sys.modules:  # once equinox is imported the variable has no effect
    os.environ.setdefault("EQX_ON_ERROR", "nan")

import jax  # noqa: E402

from ..core.atomic import check_room, reason, write_bytes_atomic  # noqa: E402

jax.config.update("jax_enable_x64", True)

CACHE_ENV = "SCALLOP_JAX_CACHE"
#: XLA options of every integrator scallop compiles. XLA's CPU scheduler by default orders a
#: program for concurrency: independent operations get separate buffers, and the runtime then
#: runs them on different threads. Inside an integrator's while loop those operations are a
#: few hundred nanoseconds each, so the hand-offs between threads cost more than they save:
#: the memory-optimised order (buffers reused, one thread) runs a Dopri8 solve that evaluates
#: the vector field twice a stage in 75 ms instead of 178 ms (100 s asymmetric run), and the
#: forward-sensitivity solve in about half the time. The arithmetic, and so every result, is
#: the same (docs/gradients.md).
#:
#: XLA's CPU backend emits each fusion through MLIR by default; its older elemental emitters
#: compile the same program in half to three quarters of the time, and in half the memory for
#: an implicit filament's (40 links, Kvaerno5: 16 s of CPU and 0.72 GB at the peak against
#: 20.5 s and 1.37 GB). The run takes the same time for the paper's asymmetric stroke and 6 %
#: longer for that filament. The arithmetic is the same but for the order of a few sums: the
#: asymmetric run's states move by 2e-13 of their scale, its rates by 1.3e-11.
COMPILER_OPTIONS = {"xla_cpu_scheduler_type": "CPU_SCHEDULER_TYPE_MEMORY_OPTIMIZED",
                    "xla_cpu_use_fusion_emitters": False}
#: Equinox error modes that trace to no host callback, so that a program can be exported.
EXPORTABLE_ERROR_MODES = ("nan", "off")

#: Room a cache folder must have to be used [bytes]: JAX writes each entry in place (its
#: ``LRUCache.put``: a full disk leaves a cut entry and a warning per program), and its
#: largest entries are 0.5 MB (a sensitivity's program); a run writes 0.4 MB (the native
#: asymmetric run) to about 10 MB (a sweep job), the whole cache of a session's work 23 MB.
CACHE_ROOM_BYTES = 16_000_000

#: The one piece of state: the folder given to ``enable_compilation_cache``, or None; and
#: whether a write was refused since (then the programs still to be written are not).
_cache = {"dir": None, "refused": False}


def jit(fn, **kwargs):
    """``jax.jit(fn, **kwargs)`` compiled with COMPILER_OPTIONS: how scallop compiles every
    integrator (an option, not a process-wide flag: other programs in the process keep
    XLA's defaults)."""
    return jax.jit(fn, compiler_options=COMPILER_OPTIONS, **kwargs)


def equinox_error_mode() -> str:
    """The error mode equinox actually uses (not the environment variable, which it read at
    its import and which may have changed since)."""
    # equinox 0.13 binds the mode in equinox._errors, which error_if reads. Not imported
    # yet (a process that loads its programs from the cache need not import it at all, which
    # takes 0.4 s), it will read the variable when it is.
    errors = sys.modules.get("equinox._errors")
    default = os.environ.get("EQX_ON_ERROR", "raise")
    return default if errors is None else getattr(errors, "EQX_ON_ERROR", default)


def default_cache_dir() -> Path:
    """``$SCALLOP_JAX_CACHE``, else ``$XDG_CACHE_HOME/scallop/jax`` (``~/.cache/scallop/jax``)."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV])
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    return base / "scallop" / "jax"


def enable_compilation_cache(path: str | os.PathLike | None = None) -> Path | None:
    """Keep compiled programs on disk so that a new process skips tracing and compilation:
    JAX's persistent XLA cache, and scallop's exported integrators (``jax.export``) in the
    same folder. Returns the folder, or None if ``SCALLOP_JAX_CACHE=off`` disables it.

    Called by the command line and the workflow scripts, not on import: a library should not
    write to a user's disk unasked."""
    if os.environ.get(CACHE_ENV, "").lower() == "off":
        _cache["dir"] = None
        return None
    cache = Path(path) if path is not None else default_cache_dir()
    try:  # checked now: JAX's cache warns at each program it cannot write, and cuts files
        cache.mkdir(parents=True, exist_ok=True)
        check_room(cache, CACHE_ROOM_BYTES)
    except OSError as err:
        full = err.errno in (errno.ENOSPC, errno.EDQUOT)
        _without_cache(cache, f"cannot be used ({reason(err)}" + (
            f": it needs {CACHE_ROOM_BYTES / 1e6:.0f} MB free)" if full else ")"))
        return None
    # A disk that fills later: JAX would warn at each entry it cannot write (a page of them)
    # before scallop's next program write says so in one line and turns both caches off.
    warnings.filterwarnings("ignore", message="Error writing persistent compilation cache",
                            category=UserWarning, module=r"jax\._src\.compiler")
    jax.config.update("jax_compilation_cache_dir", str(cache))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)
    _cache.update(dir=cache, refused=False)
    mode = equinox_error_mode()
    if mode not in EXPORTABLE_ERROR_MODES:
        warnings.warn(f"equinox's error mode is {mode!r} (EQX_ON_ERROR, or equinox was imported "
                      "before scallop.model): integrators are compiled in each process, not "
                      "exported", stacklevel=2)
    return cache


def write_cache_file(path: Path, data: bytes) -> None:
    """Write a compiled program into the cache (atomically). A refusal (a disk that filled,
    a folder made read-only) turns the cache off, JAX's included, with one line on stderr:
    the program is already in memory, and the run goes on."""
    from ..core.errors import OutputError

    if _cache["refused"]:  # one line for the first refusal, none for the programs after it
        return
    try:
        write_bytes_atomic(path, data)
    except OutputError as err:
        _without_cache(path.parent, f"cannot take {path.name} ({err.system_reason})")


def _without_cache(folder: Path, why: str) -> None:
    """Turn both caches off and say so in one line."""
    from jax.experimental.compilation_cache import compilation_cache

    print(f"scallop: the compilation cache {folder} {why}; running without it "
          f"(set {CACHE_ENV} to another folder, or to 'off')", file=sys.stderr)
    _cache.update(dir=None, refused=True)
    if jax.config.jax_compilation_cache_dir is not None:
        jax.config.update("jax_compilation_cache_dir", None)
        compilation_cache.reset_cache()  # JAX reads the folder once; this makes it read again


def disable_compilation_cache() -> None:
    """Stop exporting programs (JAX's own cache setting is left as it is)."""
    _cache["dir"] = None


def export_dir() -> Path | None:
    """Where exported programs go: the folder of ``enable_compilation_cache``, if it was
    called and equinox's error mode allows exporting; else None."""
    if _cache["dir"] is None or equinox_error_mode() not in EXPORTABLE_ERROR_MODES:
        return None
    return _cache["dir"]
