"""The native program of one ``ProgramKey``: the functions the JAX program traces, as
kernels, inside the compiled loop; called like ``model.integrate.program(key)``.

The kernels are traced from the model's own functions, with the arguments the JAX program
passes them (``integrate._solve``): the vector field and the collision margin on the scaled
state with args (model, drive, scale), ``diagnose`` on the saved rows times the scale (the
output rows in full, the metric grid for its state and kinetic energy only, as the JAX
program's compiler keeps), and ``state_scale`` of the model.
"""

from __future__ import annotations

import hashlib
import json
import time
from functools import lru_cache
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..model.integrate import OUTPUTS, ProgramKey, example_arguments
from . import kernels
from .graph import Graph, reachable_count

#: The traced functions of a program.
FUNCTIONS = ("field", "margin", "diagnose", "scale")
#: Modes of the kernel ``step``: the field, the diagnostics of a row (and the grid's, when
#: it shares the kernel).
FIELD, DIAGNOSE, GRID = 0, 1, 2
#: Libraries whose versions change the traced jaxpr or the compiled code.
NATIVE_LIBRARIES = ("jax", "jaxlib", "diffrax", "equinox", "llvmlite", "numba", "numpy")


def traced(key: ProgramKey) -> list[kernels.Traced]:
    """The program's functions traced for ``key`` (values irrelevant, shapes key's)."""
    import jax
    import jax.numpy as jnp

    from ..model.motion import collision_margin, diagnose, state_scale, vector_field

    spec = key.spec
    model, drive, y0, *_ = example_arguments(key._replace(batch=0))
    leaves, treedef = jax.tree.flatten((model, drive))
    scale = jnp.ones_like(y0)

    def unpack(inputs):
        *rest, sc = inputs
        m, d = jax.tree.unflatten(treedef, rest)
        return m, d, sc

    def field(t, y, *inputs):
        return vector_field(spec)(t, y, unpack(inputs))

    def margin(t, y, *inputs):
        return collision_margin(t, y, unpack(inputs))

    def rows(t, y, *inputs):
        m, d, sc = unpack(inputs)
        y_out, diag = diagnose(spec, m, d, t, y * sc)
        return (y_out, *diag)

    def scale_of(t, y, *inputs):
        return state_scale(unpack(inputs)[0])

    t = jnp.zeros(())
    inputs = [*leaves, scale]
    return [kernels.trace(name, fn, t, y0, inputs) for name, fn in
            zip(FUNCTIONS, (field, margin, rows, scale_of))]


class Compiled(NamedTuple):
    """A program's object code and the layout of its kernels."""

    object_code: bytes
    kernels: tuple[str, ...]  #: the symbols of the object code
    grid: tuple[str, int]  #: the kernel and mode of the metric grid's rows
    diagnose_sizes: tuple[int, ...]  #: sizes of diagnose's outputs (y, then Diagnostics)
    seconds: dict[str, float]  #: CPU time of trace, lower, print, optimise [s]


def compile_key(key: ProgramKey) -> Compiled:
    """Trace, translate and compile the program's kernels. The field and the diagnostics
    share one kernel (two modes): they solve the same equations at the same state, and the
    graph shares that work, which halves the code of an overdamped field (its force balance
    is most of it). The metric grid's rows (the state and the kinetic energy) join them as a
    third mode when they need most of that work anyway (an imposed gait, overdamped), else
    (a torque drive, inertial: no fluid loads at all) they get a small kernel of their own."""
    start = time.process_time()
    functions = traced(key)
    traced_s = time.process_time()
    graph = Graph()
    field, margin, diagnose, scale = (kernels.lower(graph, f) for f in functions)
    sizes = functions[2].out_sizes
    kinetic = sum(sizes[:4])  # y, torque, input power, dissipation, then the kinetic energy
    grid = [*diagnose[:sizes[0]], diagnose[kinetic]]
    lowered_s = time.process_time()
    apart = reachable_count([field, diagnose]) + reachable_count([grid])
    together = reachable_count([field, diagnose, grid])
    if together <= apart:
        specs = [("step", [field, diagnose, grid])]
        grid_at = ("step", GRID)
    else:
        specs = [("step", [field, diagnose]), ("grid", [grid])]
        grid_at = ("grid", 0)
    specs += [("margin", [margin]), ("scale", [scale])]
    built = kernels.build(specs)
    return Compiled(built.object_code, tuple(name for name, _ in specs), grid_at, sizes,
                    {"trace": traced_s - start, "lower": lowered_s - traced_s,
                     "print": built.lower_s, "optimise": built.optimise_s,
                     "instructions": built.instructions})


def _native_digest() -> str:
    """Digest of this package's own source (the translator and the loop)."""
    h = hashlib.sha256()
    for path in sorted(Path(__file__).parent.glob("*.py")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()


@lru_cache(maxsize=1)
def _versions() -> tuple[str, ...]:
    from importlib.metadata import version

    return tuple(version(lib) for lib in NATIVE_LIBRARIES)


def cache_path(key: ProgramKey) -> Path | None:
    """Where the compiled program for ``key`` is kept (None: not kept), beside the JAX
    program's export: keyed by the traced model code, this package's source, the libraries
    and the host CPU, so that any change misses it."""
    from ..model import jaxconfig
    from ..model.integrate import traced_code_digest

    folder = jaxconfig.export_dir()
    if folder is None:
        return None
    ident = repr((traced_code_digest(), _native_digest(), _versions(),
                  kernels.host_description(), jaxconfig.equinox_error_mode(),
                  tuple(key._replace(batch=0))))
    digest = hashlib.sha256(ident.encode()).hexdigest()[:20]
    return folder / f"scallop-native-{key.kind}-{digest}.o"


def _save(path: Path, compiled: Compiled) -> None:
    from ..io.atomic import write_bytes_atomic

    header = json.dumps({"kernels": compiled.kernels, "grid": compiled.grid,
                         "diagnose_sizes": compiled.diagnose_sizes}).encode()
    write_bytes_atomic(path, header + b"\n" + compiled.object_code)


def _load(path: Path) -> Compiled:
    data = path.read_bytes()
    header, _, obj = data.partition(b"\n")
    meta = json.loads(header)
    return Compiled(obj, tuple(meta["kernels"]), tuple(meta["grid"]),
                    tuple(meta["diagnose_sizes"]), {})


class Program:
    """The native integrator for one key: call it with the arguments of
    ``example_arguments(key)`` (unbatched); it returns the arrays of OUTPUTS."""

    def __init__(self, key: ProgramKey, compiled: Compiled):
        from . import dopri8

        self.key, self.compiled = key, compiled
        self.library = kernels.Library(compiled.object_code, compiled.kernels)
        self.address = self.library.addresses
        self._tableau = dopri8.tableau()
        self._dopri8 = dopri8

    def __call__(self, model, drive, y0, t_end, ts_save, jump_ts, rtol, atol):
        import jax

        d8 = self._dopri8
        leaves = [np.asarray(v, order="C") for v in jax.tree.leaves((model, drive))]
        leaves = [v if v.dtype in (np.float64, np.int64) else
                  v.astype(np.float64 if v.dtype.kind == "f" else np.int64) for v in leaves]
        y0 = np.asarray(y0, dtype=np.float64)
        scale = np.ones_like(y0)
        arrays = [*leaves, scale]  # kept alive while their addresses are used
        inputs = np.array([a.ctypes.data for a in arrays], dtype=np.int64)
        step, grid_kernel = self.address["step"], self.address[self.compiled.grid[0]]
        scale[:] = d8.rows(self.address["scale"], 0, inputs, np.zeros(1), y0[None, :],
                           y0.size)[0]
        n_out = self.key.n_out
        save_ts = np.asarray(ts_save, dtype=np.float64)
        ts, ys, t_final, y_final, status, steps = d8.solve(
            step, self.address["margin"], inputs, y0 / scale, 0.0,
            float(t_end), save_ts, n_out, np.sort(np.asarray(jump_ts, dtype=np.float64)),
            float(rtol), float(atol), self.key.max_steps, *self._tableau)
        row_ts = np.concatenate([ts[:n_out], [t_final]])
        row_ys = np.concatenate([ys[:n_out], y_final[None, :]])
        sizes = self.compiled.diagnose_sizes
        table = d8.rows(step, DIAGNOSE, inputs, row_ts, row_ys, sum(sizes))
        grid = d8.rows(grid_kernel, self.compiled.grid[1], inputs, ts[n_out:], ys[n_out:],
                       sizes[0] + 1)
        state, torque, *scalars = np.split(table, np.cumsum(sizes)[:-1], axis=1)
        del arrays
        return (row_ts, state, torque, *(c[:, 0] for c in scalars),
                ts[n_out:], grid[:, :-1], grid[:, -1],
                np.bool_(status == d8.EVENT), np.bool_(status == d8.MAX_STEPS),
                np.bool_(status not in (d8.SUCCESSFUL, d8.EVENT)), np.int64(steps))


def program(key: ProgramKey) -> Program:
    """The native program for ``key``: loaded from the cache if it is there, else traced,
    compiled and (if programs are cached) written there."""
    if key.batch:
        raise ValueError("native backend: batched programs are not supported; run them "
                         "one by one (batch 0)")
    return _program(key._replace(batch=0), cache_path(key))


@lru_cache(maxsize=32)
def _program(key: ProgramKey, path: Path | None) -> Program:
    if path is not None and path.exists():
        return Program(key, _load(path))
    compiled = compile_key(key)
    if path is not None:
        _save(path, compiled)
    return Program(key, compiled)


def run_program(key: ProgramKey, *args) -> dict[str, np.ndarray]:
    """Call the native program for ``key`` and return its outputs by name, as
    ``model.integrate.run_program`` does."""
    return {name: np.asarray(v) for name, v in zip(OUTPUTS, program(key)(*args))}
