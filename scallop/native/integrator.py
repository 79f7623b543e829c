"""The native program of one ``ProgramKey``: the functions the JAX program traces, as
kernels, inside the compiled loop; called like ``model.integrate.program(key)``.

The kernels are traced from the model's own functions, with the arguments the JAX program
passes them (``integrate._solve``): the vector field and the collision margin on the scaled
state with args (system, scale), ``diagnose`` on the saved rows times the scale (the
output rows in full, the metric grid for its state and kinetic energy only, as the JAX
program's compiler keeps), and ``state_scale`` of the system.
"""

from __future__ import annotations

import hashlib
import json
import time
from functools import lru_cache
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..model.integrate import Outputs, ProgramKey, RunArgs, example_arguments
from ..model.motion import collision_margin, diagnose, vector_field
from ..model.state import Diagnostics
from ..model.system import state_scale
from . import kernels, loop, refusal
from .errors import NativeError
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

    spec = key.spec
    system, y0, *_ = example_arguments(key._replace(batch=0))
    leaves, treedef = jax.tree.flatten(system)
    scale = jnp.ones_like(y0)

    def unpack(inputs):
        *rest, sc = inputs
        return jax.tree.unflatten(treedef, rest), sc

    def field(t, y, *inputs):
        return vector_field(spec)(t, y, unpack(inputs))

    def margin(t, y, *inputs):
        return collision_margin(t, y, unpack(inputs))

    def rows(t, y, *inputs):
        system, sc = unpack(inputs)
        y_out, diag = diagnose(spec, system, t, y * sc)
        return (y_out, *diag)

    def scale_of(t, y, *inputs):
        return state_scale(spec, unpack(inputs)[0])

    t = jnp.zeros(())
    inputs = [*leaves, scale]
    return [kernels.trace(name, fn, t, y0, inputs) for name, fn in
            zip(FUNCTIONS, (field, margin, rows, scale_of))]


class Compiled(NamedTuple):
    """A program's object code and the layout of its kernels."""

    object_code: bytes
    kernels: tuple[str, ...]  #: the symbols of the object code
    grid: tuple[str, int]  #: the kernel and mode of the metric grid's rows
    diagnose_shapes: tuple[tuple[int, ...], ...]  #: of diagnose's outputs (y, Diagnostics)
    #: diffrax's Dopri8 tableau and interpolation (``loop.tableau``), kept with the code so
    #: that loading it needs no diffrax (whose import takes 0.5 s)
    tableau: tuple[np.ndarray, ...]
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
    graph = Graph(vector=kernels.vector_math())
    field, margin, diagnose, scale = (kernels.lower(graph, f) for f in functions)
    sizes = functions[2].out_sizes  # diagnose's: the state a row reports, then Diagnostics
    shapes = functions[2].out_shapes
    kinetic = sum(sizes[:1 + Diagnostics._fields.index("kinetic_energy_J")])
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

    return Compiled(built.object_code, tuple(name for name, _ in specs), grid_at, shapes,
                    loop.tableau(), {"trace": traced_s - start, "lower": lowered_s - traced_s,
                     "print": built.lower_s, "optimise": built.optimise_s,
                     "instructions": built.instructions})


#: Folders of the package above the model, which no traced function imports.
_ABOVE_MODEL = ("cli", "pipeline", "analysis", "io", "simulation")


@lru_cache(maxsize=1)
def source_digest() -> str:
    """Digest of the bytes of the package's source up to the model (the model, its
    parameters, this package: what the kernels are traced and compiled from). Bytes, not
    syntax trees: any edit misses the cache, which costs one compile (0.3 to 10 s), and
    reading 40 files takes a few milliseconds where parsing them takes 0.3 s."""
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        relative = path.relative_to(root)
        if relative.parts[0] in _ABOVE_MODEL:
            continue
        h.update(str(relative).encode())
        h.update(path.read_bytes())
    return h.hexdigest()


@lru_cache(maxsize=1)
def _versions() -> tuple[str, ...]:
    from importlib.metadata import version

    return tuple(version(lib) for lib in NATIVE_LIBRARIES)


def kernel_key(key: ProgramKey) -> ProgramKey:
    """Of ``key``, what its kernels depend on: the traced functions take only the instant,
    the state and the System, whose shapes the rest of the key fixes. The method, the step
    budget and the saved instants are the loop's arguments, so programs that differ only in
    them (a longer run, another output rate) share one compilation."""
    return key._replace(batch=0, method="", max_steps=0, n_save=0, n_out=0)


def cache_path(key: ProgramKey) -> Path | None:
    """Where the compiled kernels for ``key`` are kept (None: not kept), beside the JAX
    programs' exports: keyed by the source (``source_digest``), the libraries, the host
    CPU and ``kernel_key(key)``, so that any change to what they compute misses it."""
    return object_path(f"native-{key.kind}", tuple(kernel_key(key)))


def object_path(kind: str, ident: tuple) -> Path | None:
    """The cache file of compiled kernels named ``kind``, identified by ``ident``."""
    from ..model import jaxconfig

    folder = jaxconfig.export_dir()
    if folder is None:
        return None
    full = repr((source_digest(), _versions(), kernels.host_description(),
                 kernels.vector_math(), ident))
    return folder / f"scallop-{kind}-{hashlib.sha256(full.encode()).hexdigest()[:20]}.o"


def _save(path: Path, compiled: Compiled) -> None:
    from ..model.jaxconfig import write_cache_file

    header = json.dumps({"kernels": compiled.kernels, "grid": compiled.grid,
                         "diagnose_shapes": compiled.diagnose_shapes,
                         "tableau": [t.tolist() for t in compiled.tableau]}).encode()
    write_cache_file(path, header + b"\n" + compiled.object_code)


def _load(path: Path) -> Compiled:
    data = path.read_bytes()
    header, _, obj = data.partition(b"\n")
    meta = json.loads(header)
    # JSON keeps floats exactly (shortest repr round-trips).
    return Compiled(obj, tuple(meta["kernels"]), tuple(meta["grid"]),
                    tuple(tuple(shape) for shape in meta["diagnose_shapes"]),
                    tuple(np.asarray(t, dtype=np.float64) for t in meta["tableau"]), {})


class Carry(NamedTuple):
    """What a solve carries on from (diffrax's continuation): the solver's state and whether
    its last step landed on a jump. ``Carry.fresh(n)`` starts a solve."""

    first_step: bool
    f_fsal: np.ndarray  #: the field at the end of the last step (first same as last)
    made_jump: bool

    @classmethod
    def fresh(cls, size: int) -> Carry:
        return cls(True, np.zeros(size), False)


class Solved(NamedTuple):
    """One native solve, y in the integrator's units."""

    ts: np.ndarray  #: the saved instants (+inf where not reached)
    ys: np.ndarray  #: the saved states
    t_final: float  #: t1, the collision instant, or where the solve stopped
    y_final: np.ndarray
    status: int  #: loop's SUCCESSFUL, EVENT, MAX_STEPS or FAILED
    steps: int  #: accepted and rejected
    carry: Carry


class Inputs(NamedTuple):
    """The kernels' input arrays and their addresses (valid while this lives)."""

    arrays: list  #: the leaves of the System, then the state scale
    addresses: np.ndarray

    @property
    def scale(self) -> np.ndarray:
        return self.arrays[-1]


class Program:
    """The native integrator for one key: call it with the arguments of
    ``example_arguments(key)`` (unbatched); it returns the Outputs."""

    def __init__(self, key: ProgramKey, compiled: Compiled,
                 library: kernels.Library | None = None):
        self.key, self.compiled = key, compiled
        self.library = library or kernels.Library(compiled.object_code, compiled.kernels)
        self.address = self.library.addresses
        self._tableau = compiled.tableau

    def inputs(self, system, size: int) -> Inputs:
        """The input arrays of ``system``, the state scale (size ``size``) computed."""
        import jax

        # Copies: the kernels read them by address, and a root solve writes its torques in.
        leaves = [np.array(v, order="C") for v in jax.tree.leaves(system)]
        leaves = [v if v.dtype in (np.float64, np.int64, np.bool_) else
                  v.astype(np.float64 if v.dtype.kind == "f" else np.int64) for v in leaves]
        scale = np.ones(size)
        arrays = [*leaves, scale]
        addresses = np.array([a.ctypes.data for a in arrays], dtype=np.int64)
        scale[:] = loop.rows(self.address["scale"], 0, addresses, np.zeros(1),
                                     scale[None, :], size)[0]
        return Inputs(arrays, addresses)

    def solve(self, inputs: Inputs, y0, t0, t1, save_ts, n_out: int, jump_ts, rtol, atol,
              carry: Carry | None = None) -> Solved:
        """diffrax's solve from (t0, y0) (integrator units) to t1, saving at ``save_ts``
        (its first ``n_out`` one series, the rest another), carrying on from ``carry``."""
        y0 = np.asarray(y0, dtype=np.float64)
        carry = carry or Carry.fresh(y0.size)
        out = loop.solve(
            self.address["step"], self.address["margin"], inputs.addresses, y0, float(t0),
            float(t1), np.asarray(save_ts, dtype=np.float64), n_out,
            np.sort(np.asarray(jump_ts, dtype=np.float64)), float(rtol), float(atol),
            self.key.max_steps, *self._tableau, bool(carry.first_step),
            np.asarray(carry.f_fsal, dtype=np.float64), bool(carry.made_jump))
        ts, ys, t_final, y_final, status, steps, first_step, f_fsal, made_jump = out
        return Solved(ts, ys, float(t_final), y_final, int(status), int(steps),
                      Carry(bool(first_step), f_fsal, bool(made_jump)))

    def __call__(self, args: RunArgs) -> Outputs:
        y0 = np.asarray(args.y0, dtype=np.float64)
        inputs = self.inputs(args.system, y0.size)
        n_out = self.key.n_out
        sol = self.solve(inputs, y0 / inputs.scale, 0.0, args.t_end_s, args.save_ts, n_out,
                         args.jump_ts, args.rtol, args.atol)
        row_ts = np.concatenate([sol.ts[:n_out], [sol.t_final]])
        row_ys = np.concatenate([sol.ys[:n_out], sol.y_final[None, :]])
        shapes = self.compiled.diagnose_shapes
        sizes = [int(np.prod(shape, dtype=int)) for shape in shapes]
        step, (grid_name, grid_mode) = self.address["step"], self.compiled.grid
        table = loop.rows(step, DIAGNOSE, inputs.addresses, row_ts, row_ys, sum(sizes))
        grid = loop.rows(self.address[grid_name], grid_mode, inputs.addresses, sol.ts[n_out:],
                       sol.ys[n_out:], sizes[0] + 1)
        # Each output per row in its traced shape: the state (n,), the torques (J,), the field
        # (2,), the scalars ().
        row_ys, *diagnostics = [c.reshape(-1, *shape) for c, shape in
                                zip(np.split(table, np.cumsum(sizes)[:-1], axis=1), shapes)]
        return Outputs(
            ts=row_ts, ys=row_ys, **dict(zip(Diagnostics._fields, diagnostics)),
            grid_ts=sol.ts[n_out:], grid_ys=grid[:, :-1], grid_kinetic_energy_J=grid[:, -1],
            collided=np.bool_(sol.status == loop.EVENT),
            max_steps_reached=np.bool_(sol.status == loop.MAX_STEPS),
            failed=np.bool_(sol.status not in (loop.SUCCESSFUL, loop.EVENT)),
            steps=np.int64(sol.steps))


def program(key: ProgramKey) -> Program:
    """The native program for ``key``: loaded from the cache if it is there, else traced,
    compiled and (if programs are cached) written there."""
    if key.batch:
        raise NativeError("native backend: batched programs are not supported; run them "
                         "one by one (batch 0)")
    why = refusal(key.spec, key.method)
    if why is not None:
        raise NativeError(f"native backend: {why}")
    loop.library()  # loaded (or compiled) now, so that a failure to is a NativeError here
    return _program(key._replace(batch=0), cache_path(key))


@lru_cache(maxsize=32)
def _program(key: ProgramKey, path: Path | None) -> Program:
    return Program(key, *_kernels(kernel_key(key), path))


@lru_cache(maxsize=32)
def _kernels(key: ProgramKey, path: Path | None) -> tuple[Compiled, kernels.Library]:
    """The compiled kernels of a ``kernel_key`` and their loaded library, shared by every
    program that differs only in the loop's arguments."""
    if path is not None and path.exists():
        compiled = _load(path)
    else:
        compiled = compile_key(key)
        if path is not None:
            _save(path, compiled)
    return compiled, kernels.Library(compiled.object_code, compiled.kernels)


def run_program(key: ProgramKey, args: RunArgs) -> dict[str, np.ndarray]:
    """Call the native program for ``key`` and return its outputs by name, as
    ``model.integrate.run_program`` does."""
    return {name: np.asarray(v) for name, v in program(key)(args)._asdict().items()}
