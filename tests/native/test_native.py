"""The native backend (scallop.native) against the JAX path it is compiled from.

- the translator: every primitive each fluid law, drive kind and dynamics traces is covered;
  one it does not cover is refused in one line naming it; the translated kernels give the
  traced functions' values at random states;
- the loop: diffrax's own first step, and whole runs of every law, drive kind and dynamics
  agreeing with ``model.integrate.run_program`` output by output (the displacement and the
  final state within 1e-8, or within the JAX path's own integration error, its change at a
  hundredth of the tolerances, where the law is not smooth at rest), a collision, a run cut
  short by max_steps;
- the program cache, and the refusals: without numba, another method, a batched key, an
  external load.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import jax
import jax.extend
import jax.numpy as jnp
import numpy as np
import pytest

from scallop import native
from scallop.drives import DRIVES, TORQUE_DRIVES
from scallop.laws import LAWS
from scallop.model.integrate import OUTPUTS, ProgramKey, run_program
from scallop.model.layout import Layout
from scallop.model.state import position
from scallop.model.system import layout_of, state_scale
from scallop.native import dopri8, kernels, loop
from scallop.native import integrator as native_program
from scallop.native.graph import Graph
from scallop.native.lower import SUPPORTED, primitives
from scallop.params import RunParams
from scallop.scenarios import scenario_params
from scallop.simulation.calls import prepare
from scallop.simulation.closing import resolve_tau_close
from tests.support.native import AGREEMENT, TIGHTER, check_backends

#: every registered drive kind the native backend takes (the others: refused in one line)
KINDS = tuple(kind for kind, cls in DRIVES.items() if cls.NATIVE)
DYNAMICS = ("inertial", "overdamped")
#: Laws whose viscosity has an infinite derivative at rest (the Cross law, Carreau-Yasuda
#: with a < 2, as used here): a run through rest is then sensitive to rounding (the JAX path
#: moves its own displacement by about 1e-7 for one ulp of the initial angle), so the two
#: backends agree there within the integration error, not AGREEMENT.
ROUGH_LAWS = ("cross", "carreau_yasuda")
SMOOTH_LAWS = ("carreau", "power_law")  #: non-Newtonian laws smooth at rest

LAW_OVERRIDES = {
    "newtonian": {"fluid.law": "newtonian", "fluid.n": 1.0},
    "carreau": {"fluid.law": "carreau"},
    "carreau_yasuda": {"fluid.law": "carreau_yasuda", "fluid.yasuda_a": 1.5},
    "cross": {"fluid.law": "cross"},
    "power_law": {"fluid.law": "power_law"},
}


def case_params(kind: str, law: str, dynamics: str) -> RunParams:
    """A short run of the drive kind (its own conformance example, ``Drive.EXAMPLE``) in the
    law (its example's keys; Purcell's fluid made non-Newtonian where the law is not) with
    ``dynamics``. A kind that leaves the joints to a field (``DRIVES_JOINTS`` False) is run
    as the first torque drive's case without its torque (``case_call``): loads are JAX-only."""
    if not DRIVES[kind].DRIVES_JOINTS:
        kind = TORQUE_DRIVES[0].kind
    scenario, changes = DRIVES[kind].EXAMPLE
    params = scenario_params(scenario, changes) if scenario else RunParams().with_overrides(
        changes)
    law_changes = dict(LAWS[law].EXAMPLE)
    if not LAWS[law].NEWTONIAN and params.fluid.is_newtonian:  # Purcell's fluid: n = 1
        law_changes.update({"fluid.n": 0.5, "fluid.lambda_s": 0.5})
    return params.with_overrides({**law_changes, "solver.dynamics": dynamics})


def prepared(params: RunParams):
    tau, _ = resolve_tau_close(params.with_overrides({"solver.backend": "jax"}))
    return prepare(params, tau, params.solver.t_end_s, Layout.for_params(params))


def case_call(kind: str, law: str, dynamics: str):
    """The prepared call of a case. A kind that leaves the joints to a field needs the field
    to move, and loads are JAX-only for now: its chain coasts instead, from an initial drift,
    spin and opening rate (inertial), or stays at rest (overdamped)."""
    call = prepared(case_params(kind, law, dynamics))
    cls = DRIVES[kind]
    if cls.DRIVES_JOINTS:
        return call
    joints = call.key.links - 1
    system = call.args.system._replace(drive=cls.arrays(None, (), joints, "given"))
    y0 = jnp.asarray(call.args.y0)
    if dynamics == "inertial":  # xdot [m/s], ydot, thetadot [rad/s], the joints' rates
        rates = jnp.concatenate([jnp.array([2e-4, -1e-4, 0.3]), jnp.ones(joints)])
        y0 = call.state.replace(y0, qdot=rates)
    return call._replace(key=call.key._replace(kind=cls.TRACED),
                         args=call.args._replace(system=system, y0=y0))


def covering() -> list[tuple[str, str, str]]:
    """The cases that cover every drive kind, every fluid law and both dynamics: every kind
    inertial with a law of its own (the laws in turn) and overdamped in the Newtonian fluid;
    the torque drive with every law inertial and with the smooth laws overdamped. 18 of the
    60 combinations: the others add a compilation each, not a new form (a kind's form and a
    law's ratio are traced apart; they meet only in the loads' product). The whole product
    passed on 2026-12-18 (36 min on 2 cores: an overdamped Cross or Carreau-Yasuda chain
    takes 1 to 3 min to compile on both backends)."""
    laws, out = tuple(LAWS), []
    for i, kind in enumerate(KINDS):
        out += [(kind, laws[i % len(laws)], "inertial"), (kind, "newtonian", "overdamped")]
    out += [("torque", law, "inertial") for law in laws]
    out += [("torque", law, "overdamped") for law in SMOOTH_LAWS]
    return list(dict.fromkeys(out))


def cases():
    return [pytest.param(kind, law, dynamics, id=f"{kind}-{law}-{dynamics}")
            for kind, law, dynamics in covering()]


# --- the translator ------------------------------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("kind,law,dynamics", cases())
def test_every_primitive_a_case_traces_is_covered(kind, law, dynamics):
    key = case_call(kind, law, dynamics).key
    needed = {f.name: primitives(f.closed) for f in native_program.traced(key)}
    uncovered = {name: sorted(p - SUPPORTED) for name, p in needed.items() if p - SUPPORTED}
    assert not uncovered, f"{kind}, {law}, {dynamics}: primitives not covered: {uncovered}"
    # And the translation goes through: the walk and the rules agree on what is lowered.
    graph = Graph()
    for f in native_program.traced(key):
        kernels.lower(graph, f)
    assert graph.used == set().union(*needed.values())


def test_an_uncovered_primitive_is_refused_in_one_line_naming_it():
    def looping(t, y, x):
        return jax.lax.while_loop(lambda v: v[0] < 10.0, lambda v: v * 2.0, y + x)

    traced = kernels.trace("looping", looping, jnp.zeros(()), jnp.ones(3), [jnp.ones(3)])
    with pytest.raises(native.UnsupportedPrimitive) as caught:
        kernels.lower(Graph(), traced)
    message = str(caught.value)
    assert "'while'" in message and "\n" not in message
    assert isinstance(caught.value, native.NativeError)


def _inputs(call):
    system = call.args.system
    leaves = [np.asarray(v, order="C") for v in jax.tree.leaves(system)]
    arrays = [*leaves, np.asarray(state_scale(call.key.spec, system))]
    return arrays, np.array([a.ctypes.data for a in arrays], dtype=np.int64)


@pytest.mark.slow
@pytest.mark.parametrize("kind,law", [("torque", "carreau"), ("smooth_torque", "cross"),
                                      ("prescribed", "carreau_yasuda"),
                                      ("polygon", "power_law"), ("fourier", "newtonian"),
                                      ("free", "carreau")])
def test_kernels_give_the_traced_functions_values(kind, law):
    """The field and the diagnostics at random states and instants, as jax.jit computes
    them (within rounding: XLA has its own exp, log and sin)."""
    call = case_call(kind, law, "inertial")
    program = native_program.program(call.key)
    arrays, inputs = _inputs(call)
    functions = {f.name: f for f in native_program.traced(call.key)}
    rng = np.random.default_rng(3)
    scale = arrays[-1]
    ys = (np.asarray(call.args.y0) / scale + 0.2 * rng.normal(size=(6, scale.size)))
    ts = rng.uniform(0.0, 3.0, size=6)
    for name, mode in (("field", native_program.FIELD), ("diagnose", native_program.DIAGNOSE)):
        f = functions[name]
        ours = loop.rows(program.address["step"], mode, inputs, ts, ys, f.out_size)
        fn = jax.jit(jax.extend.core.jaxpr_as_fun(f.closed))
        for row, (t, y) in enumerate(zip(ts, ys)):
            theirs = np.concatenate([np.ravel(v) for v in fn(t, y, *arrays)])
            np.testing.assert_allclose(ours[row], theirs, rtol=1e-12,
                                       atol=1e-14 * np.max(np.abs(theirs)))


# --- the loop ---------------------------------------------------------------------------

def test_the_first_step_is_diffrax_s():
    """diffeqsolve wraps its terms, and the wrapped term never gets Hairer's starting step:
    the first step of a zero field (always accepted) ends at t0 + FIRST_STEP."""
    import diffrax

    sol = diffrax.diffeqsolve(diffrax.ODETerm(lambda t, y, args: jnp.zeros_like(y)),
                              diffrax.Dopri8(), 0.0, 1.0, None, jnp.ones(3),
                              saveat=diffrax.SaveAt(steps=True),
                              stepsize_controller=diffrax.PIDController(rtol=1e-8, atol=1e-10),
                              max_steps=4)
    assert float(sol.ts[0]) == dopri8.FIRST_STEP


def _agreement(key: ProgramKey, args, ours, theirs):
    """(displacement, final state) relative differences of two runs' outputs: the
    displacement relative to itself or a thousandth of link 1's length, whichever is larger
    (a reciprocal stroke in a Newtonian fluid does not move: the scallop theorem); the
    state's components relative to themselves or their unit of integration (link length,
    1 rad, drag energy), whichever is larger."""
    scale = np.asarray(state_scale(key.spec, args.system))
    layout = layout_of(key.spec, args.system)
    y0 = np.asarray(args.y0)
    a, b = ours["ys"][-1], theirs["ys"][-1]
    da, db = (np.hypot(*(position(layout.unpack(s).q) - position(layout.unpack(y0).q)))
              for s in (a, b))
    length = position(layout.unpack(scale).q)[0]
    displacement = abs(da - db) / max(db, 1e-3 * length)
    return displacement, float(np.max(np.abs(a - b) / np.maximum(np.abs(b), scale)))


def _bound(law, call, theirs):
    """AGREEMENT, or for a law that is not smooth at rest (a run through rest amplifies the
    backends' different rounding) the JAX path's own integration error: its change at a
    hundredth of the tolerances (``tests.support.native``)."""
    if law not in ROUGH_LAWS:
        return AGREEMENT, AGREEMENT
    args = call.args._replace(rtol=call.args.rtol / TIGHTER, atol=call.args.atol / TIGHTER)
    tight = run_program(call.key, args)
    return tuple(max(AGREEMENT, d) for d in _agreement(call.key, call.args, tight, theirs))


def _compare_outputs(call, ours, theirs, bound):
    assert set(ours) == set(OUTPUTS)
    for name in OUTPUTS:
        a, b = np.asarray(ours[name]), np.asarray(theirs[name])
        assert a.shape == b.shape and a.dtype == b.dtype, name
    for name in ("collided", "max_steps_reached", "failed"):
        assert bool(ours[name]) == bool(theirs[name]), name
    np.testing.assert_array_equal(np.isfinite(ours["ts"]), np.isfinite(theirs["ts"]))
    finite = np.isfinite(theirs["ts"])
    np.testing.assert_allclose(ours["ts"][finite], theirs["ts"][finite], rtol=bound, atol=0)
    # Every diagnostic at every output row, relative to its largest magnitude.
    for name in ("torque_N_m", "input_power_W", "dissipation_W", "kinetic_energy_J",
                 "grid_kinetic_energy_J"):
        a, b = np.asarray(ours[name]), np.asarray(theirs[name])
        rows = finite if a.shape[0] == finite.size else np.isfinite(theirs["grid_ts"])
        magnitude = np.max(np.abs(b[rows]), initial=0.0)
        np.testing.assert_allclose(a[rows], b[rows], rtol=0, atol=1e-6 * magnitude + 1e-300,
                                   err_msg=name)


@pytest.mark.slow
@pytest.mark.parametrize("kind,law,dynamics", cases())
def test_runs_agree_with_the_jax_path(kind, law, dynamics):
    call = case_call(kind, law, dynamics)
    theirs = run_program(call.key, call.args)
    ours = native.run_program(call.key, call.args)
    displacement_bound, state_bound = _bound(law, call, theirs)
    _compare_outputs(call, ours, theirs, max(displacement_bound, 1e-12))
    displacement, state = _agreement(call.key, call.args, ours, theirs)
    assert displacement <= displacement_bound, (kind, law, dynamics, displacement)
    assert state <= state_bound, (kind, law, dynamics, state)


def test_a_collision_ends_both_runs_at_the_same_instant():
    """A closing torque three times the zero-mean one folds the links shut: the event's
    bisection on the dense output finds the same instant."""
    params = RunParams().with_overrides({"solver.t_end_s": 6.0})
    tau = 3.0 * params.drive.zero_mean_tau_close_N_m()
    call = prepare(params, tau, 6.0, Layout.for_params(params))
    theirs = run_program(call.key, call.args)
    ours = native.run_program(call.key, call.args)
    assert bool(theirs["collided"]) and bool(ours["collided"])
    assert abs(ours["ts"][-1] - theirs["ts"][-1]) <= 1e-10 * theirs["ts"][-1]
    assert 0 < theirs["ts"][-1] < 6.0
    _compare_outputs(call, ours, theirs, 1e-10)


@pytest.mark.slow
def test_max_steps_stops_both_runs_at_the_same_step():
    """Both stop after 30 steps, where their step sizes have led them: the first steps' error
    estimates are at rounding level, so the instants agree to AGREEMENT, not to rounding."""
    params = RunParams().with_overrides({"solver.t_end_s": 4.0, "solver.max_steps": 30,
                                         "drive.tau_close_N_m": "zero_mean"})
    call = prepared(params)
    theirs = run_program(call.key, call.args)
    ours = native.run_program(call.key, call.args)
    assert bool(theirs["max_steps_reached"]) and bool(ours["max_steps_reached"])
    assert int(ours["steps"]) == int(theirs["steps"]) == 30
    _compare_outputs(call, ours, theirs, AGREEMENT)


# --- the cache and the refusal ------------------------------------------------------------

def test_a_cached_program_is_loaded_and_runs_the_same(tmp_path, monkeypatch):
    from scallop.model import jaxconfig

    monkeypatch.setitem(jaxconfig._cache, "dir", tmp_path)
    call = prepared(case_params("torque", "carreau", "inertial"))
    path = native_program.cache_path(call.key)
    assert path is not None and path.parent == tmp_path and not path.exists()
    first = native_program._program(call.key, path)
    assert path.exists()
    loaded = native_program.Program(call.key, native_program._load(path))
    a, b = first(call.args), loaded(call.args)
    for name, x, y in zip(OUTPUTS, a, b):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y), err_msg=name)


def test_runs_that_differ_only_in_the_loop_share_their_kernels():
    # A longer run at another output rate and step budget is another program key but the same
    # kernels: one cache file, one compilation in the process, and each run still saves its
    # own rows.
    params = case_params("torque", "newtonian", "inertial")
    short = prepared(params)
    long = prepared(params.with_overrides({
        "solver.t_end_s": 1.5 * params.solver.t_end_s, "solver.output_rate_Hz": 33.0,
        "solver.max_steps": params.solver.max_steps + 1}))
    assert short.key != long.key
    assert native_program.cache_path(short.key) == native_program.cache_path(long.key)
    first, second = native_program.program(short.key), native_program.program(long.key)
    assert first is not second and first.library is second.library
    ours = {n: np.asarray(v) for n, v in second(long.args)._asdict().items()}
    _compare_outputs(long, ours, run_program(long.key, long.args), 1e-9)


#: A process that loads the loop from the cache folder argv[1] with numba blocked, and
#: integrates dy/dt = -y over 2 s with it (a kernel built here): prints y(2) and whether
#: numba was imported.
DECAY = """
import sys
sys.modules["numba"] = None
import jax.numpy as jnp
import numpy as np
from scallop.model import jaxconfig
from scallop.native import kernels, loop
from scallop.native.graph import Graph
jaxconfig.enable_compilation_cache(sys.argv[1])
traced = kernels.trace("decay", lambda t, y: -y, jnp.zeros(()), jnp.ones(1), [])
library = kernels.Library(kernels.build([("decay", [kernels.lower(Graph(), traced)])])
                          .object_code, ["decay"])
out = loop.solve(library.addresses["decay"], 0, np.zeros(0, np.int64), np.ones(1), 0.0, 2.0,
                 np.array([2.0]), 1, np.full(8, np.inf), 1e-10, 1e-12, 10_000,
                 *loop.tableau(), True, np.zeros(1), False)
print(out[1][0, 0], out[4], sys.modules.get("numba") is not None)
"""


@pytest.mark.slow
def test_the_cached_loop_runs_without_numba(tmp_path, monkeypatch):
    """The loop compiled once by numba is object code in the cache: a process that finds it
    there neither needs nor imports numba, and its solve of y' = -y is exp(-2) at t = 2."""
    from scallop.model import jaxconfig

    monkeypatch.setitem(jaxconfig._cache, "dir", tmp_path)
    loop.library.cache_clear()
    try:
        loop.library()
        assert loop.cache_path().exists()
    finally:
        loop.library.cache_clear()
    out = subprocess.run([sys.executable, "-c", DECAY, str(tmp_path)], capture_output=True,
                         text=True, check=True).stdout.split()
    assert abs(float(out[0]) - np.exp(-2.0)) <= 1e-9 and out[1:] == [str(loop.SUCCESSFUL),
                                                                        "False"]


def test_batched_programs_and_other_methods_are_refused():
    call = prepared(case_params("torque", "carreau", "inertial"))
    with pytest.raises(native.NativeError, match="batch"):
        native.program(call.key._replace(batch=4))
    with pytest.raises(native.NativeError, match="tsit5"):
        native.program(call.key._replace(method="tsit5"))


def test_an_external_load_is_refused_in_one_line():
    """A run with a field (an external load) stays on the JAX path until a test compares it
    natively: refused before anything is traced."""
    key = case_call("free", "carreau", "inertial").key._replace(load="magnet", load_size=3)
    assert "external load" in native.refusal(key.spec, key.method)
    with pytest.raises(native.NativeError, match="external load") as caught:
        native.program(key)
    assert "\n" not in str(caught.value)


def test_a_driven_end_is_refused_in_one_line():
    """A filament pitched or heaved at its end (an imposed pose) stays on the JAX path until
    a test compares it natively: refused before anything is traced, and 'native' asked for
    is a one-line error naming solver.backend."""
    from scallop.core.errors import ParameterError
    from scallop.simulation import backend

    for kind in ("pitch", "heave"):
        params = scenario_params("pitched_filament", {
            "drive.kind": kind, "solver.method": "dopri8", "solver.backend": "native",
            **({"drive.amplitude_rad": None, "initial.theta_rad": 0.0} if kind == "heave"
               else {})})
        with pytest.raises(ParameterError, match="solver.backend") as caught:
            backend.check(params)
        assert "JAX backend only" in str(caught.value) and "\n" not in str(caught.value)


def test_without_numba_the_package_refuses_in_one_line():
    script = textwrap.dedent("""
        import sys
        sys.modules["numba"] = None
        from scallop import native
        assert not native.available()
        try:
            native.program(None)
        except native.NativeUnavailable as err:
            print(err)
        else:
            raise SystemExit("no refusal")
    """)
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         check=True).stdout
    lines = out.strip().splitlines()
    assert len(lines) == 1 and "numba" in lines[0] and "native" in lines[0]


@pytest.mark.parametrize("scenario", ["asymmetric", "long_period"])
def test_the_root_solve_agrees_with_the_jax_path(scenario):
    """The balanced closing torque: the same residual evaluations, their steps, and the
    torque within AGREEMENT (model.balance's pure steps are translated, its solves native)."""
    from scallop.model.balance import BalanceKey
    from scallop.model.balance import program as jax_program
    from scallop.simulation.closing import BALANCE_MAX_ITER, BALANCE_START, balance_arguments

    params = scenario_params(scenario)
    key, args = balance_arguments(
        params, BALANCE_START * params.drive.zero_mean_tau_close_N_m(), 1e-10)
    balance_key = BalanceKey(key, BALANCE_MAX_ITER)
    theirs = {k: np.asarray(v) for k, v in jax_program(balance_key)(args)._asdict().items()}
    ours = {k: np.asarray(v) for k, v in native.balance_program(balance_key)(args)
            ._asdict().items()}
    assert int(ours["status"]) == int(theirs["status"]) == 0
    assert int(ours["evaluations"]) == int(theirs["evaluations"])
    assert abs(ours["tau_close_N_m"] - theirs["tau_close_N_m"]) <= (
        AGREEMENT * abs(theirs["tau_close_N_m"]))
    assert abs(ours["log_slope_rad"] - theirs["log_slope_rad"]) <= 1e-4 * abs(
        theirs["log_slope_rad"])


def _covered_functions():
    """Small functions that use, between them, every covered primitive the model does not
    use today: (name, fn(t, y, x), x)."""
    from jax import lax

    @jax.custom_vjp
    def doubled(v):
        return 2.0 * v

    doubled.defvjp(lambda v: (2.0 * v, None), lambda _, g: (2.0 * g,))

    def elementwise(t, y, x):
        u = jnp.tanh(y)  # in (-1, 1)
        return jnp.concatenate([
            jnp.abs(y), jnp.sign(y - 0.25), jnp.floor(3 * y), jnp.ceil(3 * y),
            jnp.round(3 * y), lax.round(3 * y, lax.RoundingMethod.TO_NEAREST_EVEN),
            jnp.expm1(y), jnp.exp2(y), jnp.tan(u), jnp.sinh(y), jnp.cosh(y), jnp.arcsin(u),
            jnp.arccos(u), jnp.arctan(y), jnp.arctan2(y, x), jnp.arcsinh(y),
            jnp.arccosh(1.5 + y * y), jnp.arctanh(0.9 * u), jnp.cbrt(y),
            jax.scipy.special.erf(y), jax.scipy.special.erfc(y), lax.rsqrt(1 + y * y),
            jax.nn.sigmoid(y), jnp.isfinite(y / (y - y[0])).astype(float),
            jnp.nextafter(y, x), lax.clamp(-0.5, y, 0.5), lax.square(y), jax.nn.relu(y),
            doubled(y), jnp.power(1.5 + y * y, x)])

    def structural(t, y, x):
        m = jnp.reshape(jnp.concatenate([y, x]), (2, 3))
        i = jnp.argmax(y) + jnp.argmin(x)
        updated = lax.dynamic_update_slice(m, jnp.full((1, 2), t), (i % 2, i % 3))
        branch = lax.cond(t > 0.5, lambda v: v * 2.0, lambda v: v - 1.0, y)
        kept = lax.optimization_barrier(jnp.copy(y)) + lax.reduce_precision(y, 11, 52)
        return jnp.concatenate([
            kept, (y >= x).astype(float), jax.checkpoint(jnp.sin)(y), y.at[1].add(t),
            jnp.flip(m, axis=1).ravel(), jnp.expand_dims(y, 0).ravel(), updated.ravel(),
            branch, jnp.prod(m, axis=0), jnp.all(m > 0, axis=1).astype(float),
            jnp.any(m > 0.8, axis=0).astype(float), jnp.asarray([i], float),
            jnp.asarray([jnp.max(m), jnp.min(m)]).ravel()])

    def integers(t, y, x):
        k = (jnp.abs(y) * 100).astype(jnp.int32) + 1
        j = (jnp.abs(x) * 37).astype(jnp.int32)
        return jnp.concatenate([k << 2, k >> 1, k ^ j, k | j, ~k, k // (j - 3), k % (j - 3),
                                jnp.sign(j - 5), jnp.abs(j - 20)]).astype(float)

    return [("elementwise", elementwise), ("structural", structural), ("integers", integers)]


#: The kernels' libm calls one by one, and (where the host has it) four at a time by libmvec.
VECTOR_MATH = [False, True] if kernels.vector_math() else [False]


@pytest.mark.parametrize("vector", VECTOR_MATH)
@pytest.mark.parametrize("name", ["elementwise", "structural", "integers"])
def test_covered_primitives_the_model_does_not_use_agree_with_xla(name, vector):
    fn = dict(_covered_functions())[name]
    rng = np.random.default_rng(11)
    x = rng.uniform(0.2, 0.9, size=3)
    traced = kernels.trace(name, fn, jnp.zeros(()), jnp.zeros(3), [jnp.asarray(x)])
    graph = Graph(vector=vector)
    built = kernels.build([(name, [kernels.lower(graph, traced)])])
    library = kernels.Library(built.object_code, [name])
    inputs = np.array([x.ctypes.data], dtype=np.int64)
    ts, ys = np.array([0.2, 0.7]), rng.normal(size=(2, 3))
    ours = loop.rows(library.addresses[name], 0, inputs, ts, ys, traced.out_size)
    for row, (t, y) in enumerate(zip(ts, ys)):
        theirs = np.asarray(jax.jit(fn)(t, y, x), dtype=float)
        np.testing.assert_allclose(ours[row], theirs, rtol=1e-13, atol=1e-15, err_msg=name)



@pytest.mark.parametrize("vector", VECTOR_MATH)
def test_libm_calls_by_lanes_agree_with_numpy(vector):
    """An array's exp, log1p, pow and atan2 with more elements than a vector call takes
    (two calls, the last one's lanes partly unused), two elements equal (one lane) and one
    constant (folded): each within a few ulp of NumPy's (libmvec's within 4, libm's 1)."""
    def fn(t, y, x):
        v = jnp.concatenate([y, y[:1], jnp.ones(1)])  # 7 elements, y[0] twice, one constant
        return jnp.concatenate([jnp.exp(v * x[0]), jnp.log1p(v * v), jnp.power(1.5 + v * v, x[1]),
                                jnp.arctan2(v, x[2] + v * v), jnp.exp(v[:1])])

    rng = np.random.default_rng(5)
    x = rng.uniform(0.2, 0.9, size=3)
    traced = kernels.trace("lanes", fn, jnp.zeros(()), jnp.zeros(5), [jnp.asarray(x)])
    built = kernels.build([("lanes", [kernels.lower(Graph(vector=vector), traced)])])
    assert (b"_ZGVdN4v_exp" in built.object_code) == vector  # libmvec called, or not
    library = kernels.Library(built.object_code, ["lanes"])
    inputs = np.array([x.ctypes.data], dtype=np.int64)
    ts, ys = np.array([0.1, 0.4]), rng.normal(size=(2, 5))
    ours = loop.rows(library.addresses["lanes"], 0, inputs, ts, ys, traced.out_size)
    for row, y in enumerate(ys):
        v = np.concatenate([y, y[:1], [1.0]])
        theirs = np.concatenate([np.exp(v * x[0]), np.log1p(v * v), (1.5 + v * v) ** x[1],
                                 np.arctan2(v, x[2] + v * v), np.exp(v[:1])])
        np.testing.assert_allclose(ours[row], theirs, rtol=4e-15, atol=0)

# --- the default config ---------------------------------------------------------------------

def _default_points():
    """The five paper scenarios, the chains, the first point of each sweep of
    config/config.yaml, and the point of the n x mu0 sweep whose displacement is
    ill-conditioned at the default tolerances (n = 0.5, mu0 = 0.2): (name, RunParams)."""
    from pathlib import Path

    import yaml

    from scallop.pipeline.sweeps import SCENARIO_SWEEP, build_plan

    root = Path(__file__).resolve().parents[2]
    plan = build_plan(yaml.safe_load((root / "config/config.yaml").read_text()))
    points = [(p.scenario, p.params) for p in plan.sweeps[SCENARIO_SWEEP]]
    points += [(f"{name}[0]", sweep[0].params) for name, sweep in plan.sweeps.items()
               if name != SCENARIO_SWEEP]
    points += [("n_x_mu0[n=0.5,mu0=0.2]", p.params) for p in plan.sweeps["n_x_mu0"]
               if (p.params.fluid.n, p.params.fluid.mu0_Pa_s) == (0.5, 0.2)]
    return points


@pytest.mark.parametrize("name,params", [
    pytest.param(name, params, id=name,
                 marks=[] if name == "asymmetric" else [pytest.mark.slow])
    for name, params in _default_points()])
def test_every_kind_of_point_of_the_default_config_agrees_with_the_jax_path(name, params):
    """Whole runs through ``simulate`` (the balanced torque's root solve included) on each
    backend: the same status, and the closing torque, the final instant (a collision's),
    the displacement and the last cycle start's state within AGREEMENT, or within the JAX
    path's own integration error (its change at a hundredth of the tolerances) where larger;
    a point with an external field runs on the JAX path only (and 'native' is refused).
    It is for two points of the default config: the collision instant of a run whose links
    close slowly (n = 0.2, mu0 = 0.2: 3e-7) and the displacement of n = 0.5, mu0 = 0.2
    (1.3e-5; at rtol 1e-10 the two backends agree to 3e-10)."""
    check_backends(params, name)
