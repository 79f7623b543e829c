"""The compiled integrator: diffrax with PID step control, the stroke switches as ``jump_ts``
(stepped onto, never across), and the ``collided`` event.

All physical parameters enter as traced arrays, so one program serves every parameter value
of a given array layout (output rows, padded cycle and switch counts, quadrature nodes).
Programs are kept per process, and, after ``jaxconfig.enable_compilation_cache()``,
exported to disk (``jax.export``) so that a new process neither traces nor compiles them
again: tracing diffrax costs about a second, compiling it two to three. ``compiled`` and
``_export_path`` are the one exporter: the balanced torque's root solve (``balance``) and the
forward-sensitivity solve (``analysis.sensitivity``) go through them too.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from functools import lru_cache, partial
from pathlib import Path
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from . import jaxconfig
from .chain import Chain
from .drive import SmoothWave, SquareWave
from .fluid import Medium, Quadrature, Resistance
from .gaits import Fourier, Polygon
from .motion import Model, Spec, collision_margin, diagnose, state_scale, vector_field

#: Names of the program's outputs, in order: the output rows then the final instant, with
#: every diagnostic; the metric grid (grid_*), with only what the metrics read there; how the
#: solve ended.
OUTPUTS = ("ts", "ys", "torque_N_m", "input_power_W", "dissipation_W", "kinetic_energy_J",
           "carreau_factor_min", "carreau_factor_max",
           "grid_ts", "grid_ys", "grid_kinetic_energy_J",
           "collided", "max_steps_reached", "failed", "steps")


class ProgramKey(NamedTuple):
    """What fixes a compiled program: everything static, nothing physical."""

    kind: str  #: 'torque', 'smooth_torque', 'polygon' or 'fourier'
    method: str  #: integrator
    max_steps: int
    nodes: int  #: quadrature nodes per link
    n_save: int  #: save instants (sorted output rows and cycle starts)
    n_jump: int  #: padded stroke switches
    batch: int = 0  #: 0: one run per call; B: B runs per call, vectorised with jax.vmap
    links: int = 2  #: N
    law: str = "carreau"  #: fluid law
    dynamics: str = "inertial"  #: 'inertial' or 'overdamped'
    gait_size: int = 0  #: polygon vertices or Fourier harmonics (square-wave torque: 0)
    n_out: int = 1  #: of the save instants, the output rows (the rest: the metric grid)

    @property
    def spec(self) -> Spec:
        return Spec(self.kind, self.law, self.dynamics)


def solver_setup(method: str, rtol, atol, jump_ts, norm=None):
    """(solver, step-size controller, collision event) of every integration: the one set-up
    shared by the compiled programs and the differentiable solves of ``analysis``. ``norm``
    (default diffrax's RMS norm over the whole state) measures the scaled local error: a solve
    that carries extra components (sensitivities) controls the step on the state alone."""
    import diffrax
    import optimistix as optx

    if method == "kvaerno5":
        # The chord iteration's default contraction test (kappa = 0.01) rejects almost every
        # step of a light scallop in a strongly shear-thinning fluid, where the drag is far
        # from linear in the velocity; 0.5 converges and keeps the error within the step's
        # tolerance (tests/test_scallop_theorem.py).
        solver = diffrax.Kvaerno5(root_finder=diffrax.VeryChord(rtol=rtol, atol=atol, kappa=0.5))
    else:
        solver = {"dopri8": diffrax.Dopri8, "tsit5": diffrax.Tsit5}[method]()
    pid = (diffrax.PIDController(rtol=rtol, atol=atol) if norm is None
           else diffrax.PIDController(rtol=rtol, atol=atol, norm=norm))
    controller = diffrax.ClipStepSizeController(pid, jump_ts=jump_ts)
    # Bisection, not Newton: when the links close fast, Newton's iteration on the dense
    # interpolant can fail to converge and the run would be lost; bisection always brackets
    # the collision instant (to 1e-12 s, once per run).
    event = diffrax.Event(collision_margin, root_finder=optx.Bisection(rtol=1e-12, atol=1e-12))
    return solver, controller, event


class Resume(NamedTuple):
    """Where an earlier solve stopped, to carry on from (diffrax's own continuation): the
    solver's and the step-size controller's states and whether the last step landed on a
    switch."""

    solver_state: object
    controller_state: object
    made_jump: jax.Array


def diffeqsolve(key: ProgramKey, model, drive, y0, t0, t1, saveat, jump_ts, rtol, atol,
                resume: Resume | None = None):
    """diffrax's solve of the run from (t0, y0) to t1 with the one set-up of every run
    (``solver_setup``), the state integrated in the units of ``state_scale``: ``y0`` and the
    solution's ys are in those units. ``resume`` continues an earlier solve that stopped at
    t0 (its first step is chosen afresh: the results differ from an uninterrupted solve's
    by rounding, about 1e-11 relative)."""
    import diffrax

    solver, controller, event = solver_setup(key.method, rtol, atol, jump_ts)
    carried = {} if resume is None else resume._asdict()
    return diffrax.diffeqsolve(
        diffrax.ODETerm(vector_field(key.spec)),
        solver,
        t0=t0,
        t1=t1,
        dt0=None,
        y0=y0,
        args=(model, drive, state_scale(model)),
        saveat=saveat,
        stepsize_controller=controller,
        event=event,
        max_steps=key.max_steps,
        throw=False,
        **carried,
    )


def stopped(sol) -> tuple[jax.Array, jax.Array, jax.Array]:
    """(collided, max_steps_reached, failed otherwise) of a diffrax solution."""
    import diffrax

    results = diffrax.RESULTS
    return (sol.result == results.event_occurred, sol.result == results.max_steps_reached,
            (sol.result != results.successful) & (sol.result != results.event_occurred))


def _solve(key: ProgramKey, model, drive, y0, t_end, ts_save, jump_ts, rtol, atol):
    """Integrate from t = 0 to t_end, saving at ts_save (its first ``key.n_out`` instants the
    output rows, the rest the metric grid, each part non-decreasing) and at the final instant
    (the collision time if the links collide). Returns the arrays of OUTPUTS."""
    import diffrax

    scale = state_scale(model)
    saveat = diffrax.SaveAt(subs=(diffrax.SubSaveAt(ts=ts_save[:key.n_out]),
                                  diffrax.SubSaveAt(ts=ts_save[key.n_out:]),
                                  diffrax.SubSaveAt(t1=True)))
    sol = diffeqsolve(key, model, drive, y0 / scale, 0.0, t_end, saveat, jump_ts, rtol, atol)
    (out_ts, grid_ts, final_ts), (out_ys, grid_ys, final_ys) = sol.ts, sol.ys
    rows = jax.vmap(partial(diagnose, key.spec, model, drive))
    ts = jnp.concatenate([out_ts, final_ts])
    ys, diag = rows(ts, jnp.concatenate([out_ys, final_ys]) * scale)
    # Of diagnose on the grid the compiler keeps only what is returned: the state a row
    # reports (respond's q and qdot: an imposed gait's angles, the overdamped rates; the
    # integrated state otherwise) and the kinetic energy. The torque, powers and Carreau
    # factors at its 4,096 instants cost about 3 ms of the asymmetric run's 44 ms.
    grid_ys, grid_diag = rows(grid_ts, grid_ys * scale)
    return (ts, ys, *diag, grid_ts, grid_ys, grid_diag.kinetic_energy_J, *stopped(sol),
            sol.stats["num_steps"])


def example_arguments(key: ProgramKey):
    """Arguments of the right shapes and dtypes for ``key`` (values irrelevant); batched
    programs take every argument with a leading axis of size ``key.batch``."""
    lead = (key.batch,) if key.batch else ()
    f64 = lambda *shape: jnp.zeros(lead + shape)  # noqa: E731
    n_links, joints = key.links, key.links - 1
    links = f64(n_links)
    chain = Chain(links, links, links, links, f64(n_links, n_links), links,
                  f64(n_links, n_links), links, f64(n_links, n_links), links)
    model = Model(chain, Medium(f64(), f64(), f64(), f64(), f64()),
                  Resistance(links, links, links), Quadrature(f64(key.nodes), f64(key.nodes)))
    if key.kind == "torque":
        drive = SquareWave(f64(joints, key.n_jump), jnp.zeros(lead + (joints,), dtype=int),
                           f64(joints), f64(joints))
    elif key.kind == "smooth_torque":
        drive = SmoothWave(f64(), f64(), f64(), f64(joints), f64(joints), f64(key.gait_size),
                           f64(key.gait_size))
    elif key.kind == "polygon":
        drive = Polygon(f64(), f64(key.gait_size, joints), f64(key.gait_size), f64())
    else:
        drive = Fourier(f64(), f64(joints), f64(joints, key.gait_size), f64(joints, key.gait_size))
    state = 2 * (n_links + 2) + 2
    return (model, drive, f64(state), f64(), f64(key.n_save), f64(key.n_jump), f64(), f64())


#: Libraries whose versions change the traced program.
TRACED_LIBRARIES = ("jax", "jaxlib", "diffrax", "equinox", "optimistix")


@lru_cache(maxsize=4)
def traced_code_digest(source: Path = Path(__file__)) -> str:
    """Digest of the code traced into a program: ``source`` (default this module; it may lie
    outside ``scallop.model``, as ``analysis.sensitivity`` does) and the ``scallop.model``
    modules it imports, docstrings and comments left out (``pipeline.provenance``)."""
    from ..pipeline.provenance import code_digest

    return code_digest(source, within="model")


@lru_cache(maxsize=1)
def _library_versions() -> tuple[str, ...]:
    from importlib.metadata import version

    return tuple(version(lib) for lib in TRACED_LIBRARIES)


def _export_path(key: NamedTuple, source: Path = Path(__file__)) -> Path | None:
    """Where the exported program for ``key`` (which has a ``kind``) traced from ``source``
    lives, or None if programs are not exported."""
    folder = jaxconfig.export_dir()
    if folder is None:
        return None
    # An exported program is the traced model: keyed by the traced code, the libraries that
    # trace it and equinox's error mode actually in force, so that any change misses it.
    ident = repr((traced_code_digest(source), _library_versions(),
                  jaxconfig.equinox_error_mode(), tuple(key)))
    digest = hashlib.sha256(ident.encode()).hexdigest()[:20]
    return folder / f"scallop-solve-{key.kind}-{digest}.jaxexport"


def program(key: ProgramKey) -> Callable:
    """The compiled integrator for ``key``: call it with the arguments of
    ``example_arguments(key)`` (any values); it returns the arrays of OUTPUTS."""
    return _program(key, _export_path(key))


@lru_cache(maxsize=32)
def _program(key: ProgramKey, path: Path | None) -> Callable:
    treedef = jax.tree.structure(example_arguments(key._replace(batch=0)))

    def one(*leaves):
        return _solve(key, *jax.tree.unflatten(treedef, leaves))

    flat = jax.vmap(one) if key.batch else one
    run = compiled(flat, example_arguments(key), path)
    return lambda *args: run(*jax.tree.leaves(args))


def compiled(flat: Callable, example: tuple, path: Path | None) -> Callable:
    """``flat`` (a function of the leaves of ``example``) jitted, or exported to ``path``
    and loaded from there (None: not exported)."""
    if path is None:
        return jaxconfig.jit(flat)
    if path.exists():
        exported = jax.export.deserialize(bytearray(path.read_bytes()))
    else:
        from ..io.atomic import write_bytes_atomic

        specs = [jax.ShapeDtypeStruct(leaf.shape, leaf.dtype) for leaf in jax.tree.leaves(example)]
        exported = jax.export.export(jax.jit(flat))(*specs)
        write_bytes_atomic(path, exported.serialize())
    return jaxconfig.jit(exported.call)


def run_program(key: ProgramKey, *args) -> dict[str, np.ndarray]:
    """Call the program for ``key`` and return its outputs by name, as numpy arrays."""
    outputs = program(key)(*args)
    return {name: np.asarray(value) for name, value in zip(OUTPUTS, outputs)}

