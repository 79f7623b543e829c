"""Sensitivities of a run's settled metrics to its parameters: the forward sensitivity
equations integrated with the state, by the simulator's own solver.

The settled metrics (speed, axial displacement, actuation work and fluid dissipation per
cycle, and the efficiency: displacement per dissipated energy) depend on the states at the
cycle starts k T only.

Rescaled time. Every instant a joint's torque switches (joint j opens at T (k + phi_j) and
closes at T (k + phi_j + d_j)) and every cycle start is a breakpoint; sorted within one
period, 0 = b_0 < b_1 < ... < b_(m-1) < b_m = 1. Segment i of cycle k is mapped onto
s in [k + i/m, k + (i + 1)/m]:

    t(s) = T (k + b_i + (b_(i+1) - b_i) (m (s - k) - i)),      dy/ds = (dt/ds) f(t(s), y).

Two links without phase: m = 2, the opening stroke on [k, k + 1/2], the closing one on
[k + 1/2, k + 1]. The period, the opening fractions and the phases then enter the vector
field smoothly (through dt/ds and t(s)), while the switches and the cycle starts sit at fixed
s: no jump term has to be added to d/dT or d/dd. A torque drive's stroke is read at s (the
breakpoints are its switching instants, stepped onto by the controller), an imposed gait at
t(s). The smooth torque wave (``smooth_torque``) has no switches and is smooth in d: its
only breakpoint is the cycle start (m = 1, t = T s, nothing to step onto), its wave read at s.
A new drive kind plugs in as one entry of ``DRIVE_FORMS``.

Sensitivity equations. In the scaled state z = y / c (c the state's scale at the run's
parameters, a constant), along directions p_1 .. p_k of the parameter space, S_j = dz/dp_j
obeys

    dS_j/ds = (df/dz) S_j + df/dp_j,        S_j(0) = dz(0)/dp_j,

integrated together with z by the simulator's solver (``model.integrate.solver_setup``), the
step controlled on z alone. An explicit Runge-Kutta scheme applied to these equations with
the steps of z is the derivative of the discretised solution at those steps, so this is what
forward-mode differentiation through the solver gives, without differentiating the solver's
loop: only the vector field is (one ``jax.jvp`` per direction, batched, the primal evaluated
once), and what it reads that depends on the parameters is built with its derivatives once per
solve. On the paper's 100 s run, 10 parameters and the torque's direction cost 3.4 forward
runs of CPU time (compiled with ``jaxconfig.COMPILER_OPTIONS``; XLA's default scheduler: 7.7,
diffrax's ``ForwardMode``: 9.3; benchmarks/bench_gradients.py).

A balanced closing torque tau_c(p) makes the gait periodic: r(tau_c, p) = alpha(2 T) - alpha(T)
= 0. The first two periods of the run are the two-period solve of the root search, so r and
its derivatives are read off the same solve, tau_c being one more direction; the implicit
function theorem gives d tau_c / d p = -(dr/dp) / (dr/d tau_c), and the metrics' derivatives
are the total ones, through tau_c.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from ..model.chain import Chain
from ..model.drive import SmoothWave, SquareWave, pad_times
from ..model.fluid import Medium, Quadrature, Resistance, resistance
from ..model.gaits import Polygon
from ..model.integrate import _export_path, compiled, solver_setup, stopped
from ..model.motion import (
    PROGRAM_KINDS,
    Model,
    Spec,
    collision_margin,
    state_scale,
    vector_field,
    work_index,
)
from ..model.simulation import SimulationError, Trajectory, initial_state, resolve_tau_close
from ..params import TORQUE_DRIVES, RunParams

#: The settled metrics, units in the names, in the order of the derivative arrays.
METRICS = ("settled_speed_m_per_s", "axial_displacement_per_cycle_m", "energy_per_cycle_J",
           "dissipated_per_cycle_J", "efficiency_m_per_J")
#: Also differentiated, for constraints on a stroke: the closing torque used (joint 1's; a
#: function of the others when balanced), and joint 1's angle at the end of its last opening
#: stroke and of its last closing stroke (where a square-wave stroke turns: its largest and
#: smallest opening, to within the links' inertial overshoot; for the smooth wave, the largest
#: and smallest of SMOOTH_SAMPLES instants of the last period).
STROKE = ("tau_close_N_m", "alpha_opened_rad", "alpha_closed_rad")

#: Fluid parameters each law depends on (a law's others have no effect, so no derivative).
FLUID_KEYS = {
    "newtonian": ("mu0_Pa_s",),
    "carreau": ("mu0_Pa_s", "n", "lambda_s", "mu_inf_Pa_s"),
    "carreau_yasuda": ("mu0_Pa_s", "n", "lambda_s", "mu_inf_Pa_s", "yasuda_a"),
    "cross": ("mu0_Pa_s", "n", "lambda_s", "mu_inf_Pa_s"),
    "power_law": ("mu0_Pa_s", "n", "lambda_s"),
}
_FLUID_ENTRIES = ("mu0_Pa_s", "n", "lambda_s", "mu_inf_Pa_s", "yasuda_a")
#: The smooth wave's alpha extremes are read off this many instants of the last period.
SMOOTH_SAMPLES = 64
#: Breakpoints closer than this (as fractions of the period) are one.
_SAME_BREAK = 1e-12


# --- the parameters as one vector ------------------------------------------------------------
#
# Every scalar the model is built from is one entry of a vector, by name ('length[0]', 'd[1]',
# 'mu0_Pa_s', ...). A differentiable key is a direction in that vector: the entries it moves
# together (a number given for every link moves every link's). Lists of per-link or per-joint
# values are held fixed.


class Entries(NamedTuple):
    values: dict[str, float]  #: entry -> value
    keys: dict[str, tuple[str, ...]]  #: differentiable key -> the entries it moves


class Break(NamedTuple):
    """A breakpoint of the period: sum of the named entries minus ``wrap`` (a fraction of the
    period in [0, 1))."""

    names: tuple[str, ...]
    wrap: float
    value: float


def _geometry_entries(params: RunParams) -> Entries:
    g = params.geometry
    values, keys = {}, {}
    for quantity, unit in (("length", "m"), ("thickness", "m"), ("mass", "kg"), ("width", "m")):
        listed = getattr(g, f"{quantity}_{unit}")
        if quantity == "width" and (listed is None or g.shape != "plate"):
            continue  # square plates: the width is the length; a filament has none
        names = tuple(f"{quantity}[{i}]" for i in range(g.links))
        values.update(zip(names, g.per_link(quantity)))
        if listed is None:  # two links, numbered keys
            keys.update({f"geometry.{quantity}_{i + 1}_{unit}": (names[i],) for i in range(2)})
        elif not isinstance(listed, tuple):
            keys[f"geometry.{quantity}_{unit}"] = names
    if g.shape == "plate":
        values["wave_number"] = g.wave_number_per_m
        keys["geometry.wave_number_per_m"] = ("wave_number",)
    return Entries(values, keys)


def _fluid_entries(params: RunParams) -> Entries:
    f = params.fluid
    values = {name: getattr(f, name) for name in _FLUID_ENTRIES}
    keys = {f"fluid.{name}": (name,) for name in FLUID_KEYS[f.law]}
    if f.given_drag is not None:
        values.update(b_par=f.b_par_Pa_s, b_perp=f.b_perp_Pa_s)
        keys.update({"fluid.b_par_Pa_s": ("b_par",), "fluid.b_perp_Pa_s": ("b_perp",)})
    return Entries(values, keys)


def _closing_entries(params: RunParams, tau_close_N_m) -> Entries:
    """A torque drive's closing torque at every joint; a key only when given as a number."""
    names = _closing_direction(params)
    values = dict(zip(names, np.broadcast_to(np.asarray(tau_close_N_m, dtype=float),
                                             (params.geometry.joints,))))
    given = not isinstance(params.drive.tau_close_N_m, str)
    return Entries(values, {"drive.tau_close_N_m": names} if given else {})


def _closing_direction(params: RunParams) -> tuple[str, ...]:
    """The entries a torque drive's closing torque moves (every joint's)."""
    return tuple(f"tau_close[{j}]" for j in range(params.geometry.joints))


def _stroke_ends(segments: list[tuple[int, int]], m: int, n_cycles: int) -> list[float]:
    """s where joint 1's last opening stroke ends and where its last closing stroke ends."""
    i_open, i_close = segments[0]
    opened = n_cycles - 1 + i_close / m  # joint 1 starts closing: its opening ends
    closed = n_cycles - 1 + i_open / m if i_open else float(n_cycles)
    return [opened, closed]


def _stroke_turns(alpha):
    """(alpha opened, alpha closed) from joint 1's angle at ``_stroke_ends``."""
    return alpha[0], alpha[1]


class TorqueForm:
    """The square-wave torque at every joint (any number of joints, each with its phase)."""

    reads_time = False  #: the torque is read at s: its switches are the breakpoints
    smooth = False  #: the controller steps onto the breakpoints

    @staticmethod
    def entries(params: RunParams, tau_close_N_m) -> Entries:
        drive, joints = params.drive, params.geometry.joints
        values, keys = {"period": drive.period_s}, {"drive.period_s": ("period",)}
        for name, entry in (("opening_fraction", "d"), ("tau_open_N_m", "tau_open"),
                            ("phase", "phase")):
            names = tuple(f"{entry}[{j}]" for j in range(joints))
            values.update(zip(names, drive.per_joint(name, joints)))
            if entry != "phase" and not isinstance(getattr(drive, name), tuple):
                keys[f"drive.{name}"] = names
        closing = _closing_entries(params, tau_close_N_m)
        return Entries({**values, **closing.values}, {**keys, **closing.keys})

    closing_direction = staticmethod(_closing_direction)

    @staticmethod
    def breakpoints(params: RunParams) -> list[tuple[Break, Break]]:
        """Per joint: where it starts opening, where it starts closing."""
        drive, joints = params.drive, params.geometry.joints
        out = []
        for j, (d, phase) in enumerate(zip(drive.per_joint("opening_fraction", joints),
                                            drive.per_joint("phase", joints))):
            wrap = float(phase + d >= 1.0)
            out.append((Break((f"phase[{j}]",), 0.0, phase),
                        Break((f"phase[{j}]", f"d[{j}]"), wrap, phase + d - wrap)))
        return out

    @staticmethod
    def fixed(params: RunParams, segments: list[tuple[int, int]], m: int, n_cycles: int,
              n_jump: int):
        """Each joint's switching instants in s (+inf padded) and its stroke at s = 0."""
        drive, joints = params.drive, params.geometry.joints
        times, strokes = [], []
        for (i_open, i_close), d, phase in zip(segments,
                                               drive.per_joint("opening_fraction", joints),
                                               drive.per_joint("phase", joints)):
            s = np.sort(np.concatenate([np.arange(n_cycles + 1) + i / m
                                        for i in (i_open, i_close)]))
            times.append(pad_times(s[(s > 0) & (s < n_cycles)], n_jump))
            strokes.append(int(not (1.0 - phase) % 1.0 < d))  # as drive.joint_switch_times
        return jnp.asarray(np.stack(times)), jnp.asarray(strokes)

    @staticmethod
    def values(get: Callable, joints: int, rule: str):
        """(tau_open (J,), tau_close (J,)) [N m]: a zero-mean closing torque is
        tau_open d / (1 - d)."""
        tau_open = jnp.stack([get(f"tau_open[{j}]") for j in range(joints)])
        if rule == "zero_mean":
            d = jnp.stack([get(f"d[{j}]") for j in range(joints)])
            return tau_open, tau_open * d / (1.0 - d)
        return tau_open, jnp.stack([get(f"tau_close[{j}]") for j in range(joints)])

    @staticmethod
    def drive(values, fixed) -> SquareWave:
        return SquareWave(*fixed, *values)

    stroke_points = staticmethod(_stroke_ends)
    stroke = staticmethod(_stroke_turns)

    @staticmethod
    def closing(values):
        """The closing torque reported (joint 1's) [N m]."""
        return values[1][0]

    @staticmethod
    def start(values, y0):
        return y0


class GaitForm:
    """The two-link imposed gait: alpha from alpha_min to alpha_max over d T, back over the
    rest, in physical time t(s)."""

    reads_time = True
    smooth = False

    @staticmethod
    def entries(params: RunParams, tau_close_N_m) -> Entries:
        drive = params.drive
        values = {"period": drive.period_s, "d[0]": drive.opening_fraction,
                  "alpha_min": drive.alpha_min_rad, "alpha_max": drive.alpha_max_rad}
        return Entries(values, {"drive.period_s": ("period",),
                                "drive.opening_fraction": ("d[0]",),
                                "drive.alpha_min_rad": ("alpha_min",),
                                "drive.alpha_max_rad": ("alpha_max",)})

    @staticmethod
    def breakpoints(params: RunParams) -> list[tuple[Break, Break]]:
        d = params.drive.opening_fraction
        return [(Break((), 0.0, 0.0), Break(("d[0]",), 0.0, d))]

    @staticmethod
    def fixed(params, segments, m, n_cycles, n_jump):
        return ()

    @staticmethod
    def values(get: Callable, joints: int, rule: str) -> Polygon:
        d = get("d[0]")
        return Polygon(get("period"), jnp.stack([get("alpha_min"), get("alpha_max")])[:, None],
                       jnp.stack([d, jnp.ones_like(d)]), jnp.asarray(1.0))

    @staticmethod
    def drive(values, fixed) -> Polygon:
        return values

    stroke_points = staticmethod(_stroke_ends)
    stroke = staticmethod(_stroke_turns)

    @staticmethod
    def closing(values):
        return jnp.zeros(())  # a gait has no torque rule

    @staticmethod
    def start(values, y0):
        return y0.at[3].set(values.vertices_rad[0, 0])


class SmoothForm:
    """The smooth torque wave (tanh edges and two harmonics), the same at every joint: smooth
    in time and in its parameters, so its only breakpoint is the cycle start, t = T s, and the
    wave (of period 1) is read at s."""

    reads_time = False
    smooth = True  #: nothing to step onto

    #: Its differentiable drive entries besides the closing torque, by key.
    KEYS = {"drive.period_s": "period", "drive.opening_fraction": "d[0]",
            "drive.tau_open_N_m": "tau_open", "drive.smoothing_fraction": "smoothing",
            "drive.cos_1_N_m": "cos[0]", "drive.sin_1_N_m": "sin[0]",
            "drive.cos_2_N_m": "cos[1]", "drive.sin_2_N_m": "sin[1]"}

    @staticmethod
    def entries(params: RunParams, tau_close_N_m) -> Entries:
        values = {entry: getattr(params.drive, key.split(".")[1])
                  for key, entry in SmoothForm.KEYS.items()}
        keys = {key: (entry,) for key, entry in SmoothForm.KEYS.items()}
        closing = _closing_entries(params, tau_close_N_m)
        return Entries({**values, **closing.values}, {**keys, **closing.keys})

    closing_direction = staticmethod(_closing_direction)

    @staticmethod
    def breakpoints(params: RunParams) -> list[tuple[Break, Break]]:
        return []  # the cycle start only

    @staticmethod
    def fixed(params, segments, m, n_cycles, n_jump):
        return ()

    @staticmethod
    def values(get: Callable, joints: int, rule: str) -> SmoothWave:
        """The wave in s (period 1); a zero-mean closing torque is tau_open d / (1 - d) (the
        harmonics have zero mean)."""
        d = get("d[0]")
        tau_open = jnp.full(joints, get("tau_open"))
        tau_close = (tau_open * d / (1.0 - d) if rule == "zero_mean"
                     else jnp.stack([get(f"tau_close[{j}]") for j in range(joints)]))
        return SmoothWave(jnp.ones(()), d, get("smoothing"), tau_open, tau_close,
                          jnp.stack([get("cos[0]"), get("cos[1]")]),
                          jnp.stack([get("sin[0]"), get("sin[1]")]))

    @staticmethod
    def drive(values, fixed) -> SmoothWave:
        return values

    @staticmethod
    def stroke_points(segments, m: int, n_cycles: int) -> list[float]:
        return list(n_cycles - 1.0 + np.arange(SMOOTH_SAMPLES) / SMOOTH_SAMPLES)

    @staticmethod
    def stroke(alpha):
        """(largest, smallest) joint-1 angle of the last period's samples."""
        return jnp.max(alpha), jnp.min(alpha)

    @staticmethod
    def closing(values):
        return values.tau_close_N_m[0]

    @staticmethod
    def start(values, y0):
        return y0


#: Drive kind -> how its parameters enter the rescaled solve.
DRIVE_FORMS = {"torque": TorqueForm, "smooth_torque": SmoothForm, "prescribed": GaitForm}


def _all_entries(params: RunParams, tau_close_N_m) -> Entries:
    parts = (_fluid_entries(params),
             DRIVE_FORMS[params.drive.kind].entries(params, tau_close_N_m),
             _geometry_entries(params))
    return Entries({k: float(v) for p in parts for k, v in p.values.items()},
                   {k: v for p in parts for k, v in p.keys.items()})


def parameter_keys(params: RunParams) -> tuple[str, ...]:
    """Every parameter the metrics of ``params`` can be differentiated by: fluid (those its
    law depends on, and given drag coefficients), drive and geometry, each given as one
    number. A balanced or zero-mean closing torque is a function of the others, not a
    parameter."""
    _require_supported(params)
    return tuple(_all_entries(params, 0.0).keys)


def parameter_values(params: RunParams, tau_close_N_m: float | None) -> dict[str, float]:
    """The value of every differentiable parameter, with the closing torque actually used."""
    entries = _all_entries(params, 0.0 if tau_close_N_m is None else tau_close_N_m)
    return {key: entries.values[names[0]] for key, names in entries.keys.items()}


def _merge_breaks(params: RunParams, keys: Mapping[str, tuple[str, ...]]
                  ) -> tuple[list[Break], list[tuple[int, int]]]:
    """The distinct breakpoints of a period, sorted, the cycle start first, and the indices
    of each joint's two (opening, closing). Breakpoints that coincide must move alike along
    every key, or the metrics have a kink there."""
    pairs = DRIVE_FORMS[params.drive.kind].breakpoints(params)
    flat = [Break((), 0.0, 0.0)] + [b for pair in pairs for b in pair]
    merged: list[Break] = []
    where = []
    for b in sorted(flat, key=lambda b: b.value):
        if merged and b.value - merged[-1].value <= _SAME_BREAK:
            if any(len(set(names) & set(b.names)) != len(set(names) & set(merged[-1].names))
                   for names in keys.values()):
                raise SimulationError("two joints switch at the same instant and move apart "
                                      "with a parameter: the metrics have a kink there")
        else:
            merged.append(b)
        where.append((b, len(merged) - 1))
    index = {id(b): i for b, i in where}
    return merged, [(index[id(a)], index[id(b)]) for a, b in pairs]


# --- the solve with its sensitivities ------------------------------------------------------


class Structure(NamedTuple):
    """What fixes a compiled sensitivity program (static)."""

    spec: Spec
    form: str  #: drive kind, a key of DRIVE_FORMS
    closing: str  #: 'given', 'balanced' (implicit function theorem) or 'zero_mean' (a formula)
    method: str
    max_steps: int
    nodes: int
    links: int
    plate: bool
    widths: bool  #: plate widths given (else square plates)
    given_drag: bool
    names: tuple[str, ...]  #: the entries, in the order of the parameter vector
    breaks: tuple[tuple[tuple[str, ...], float], ...]  #: (names, wrap) of each breakpoint
    n_jump: int  #: padded breakpoint count over the run


#: The chain's arrays that depend on its parameters (the others are the topology's).
_CHAIN_VARYING = ("length_m", "thickness_m", "mass_kg", "drag_width", "first_moment_kg_m",
                  "second_moment_kg_m2", "centre_inertia_kg_m2")


class FieldArgs(NamedTuple):
    """What the rescaled field reads that depends on the parameters. Built, with its
    derivative along every direction, once per solve: inside the field only the state's
    dependence is left to differentiate."""

    chain: tuple  #: the Chain's _CHAIN_VARYING arrays
    medium: Medium
    resistance: Resistance
    drive: tuple  #: the drive form's values
    period_s: jax.Array
    breaks: jax.Array  #: (m + 1,) breakpoints as fractions of the period, 0 first, 1 last


def _arguments(st: Structure, vec) -> FieldArgs:
    """FieldArgs from the parameter vector."""
    index = {name: i for i, name in enumerate(st.names)}

    def get(name):
        return vec[index[name]]

    def per_link(quantity):
        return jnp.stack([get(f"{quantity}[{i}]") for i in range(st.links)])

    length = per_link("length")
    width = per_link("width") if st.widths else length
    drag_width = width * get("wave_number") if st.plate else jnp.ones(st.links)
    chain = Chain.build(length, per_link("thickness"), per_link("mass"), drag_width)
    medium = Medium(*(get(name) for name in _FLUID_ENTRIES))
    given = (get("b_par"), get("b_perp")) if st.given_drag else None
    breaks = jnp.stack([sum((get(n) for n in names), jnp.zeros(())) - wrap
                        for names, wrap in st.breaks] + [jnp.ones(())])
    return FieldArgs(tuple(getattr(chain, f) for f in _CHAIN_VARYING), medium,
                     resistance(medium, chain, given),
                     DRIVE_FORMS[st.form].values(get, st.links - 1, st.closing),
                     get("period"), breaks)


def _model(st: Structure, a: FieldArgs) -> Model:
    topology = Chain.build(*(np.ones(st.links),) * 4)  # constants: the chain's shape only
    chain = topology._replace(**dict(zip(_CHAIN_VARYING, a.chain)))
    return Model(chain, a.medium, a.resistance, Quadrature.gauss_legendre(st.nodes))


def _rescaled_field(st: Structure):
    """The simulator's vector field in the rescaled time s (module docstring), as a function
    of (s, z, FieldArgs, the drive's fixed arrays, the state's scale, the breakpoints in s)."""
    field = vector_field(st.spec)
    m = len(st.breaks)
    form = DRIVE_FORMS[st.form]

    def rescaled(s, z, a: FieldArgs, fixed, scale, jump_s):
        # Segment i of cycle k: breakpoints passed, counted exactly as the torque counts its
        # switches (the same values, which the controller steps onto).
        g = jnp.searchsorted(jump_s, s, side="right", method="compare_all")
        k, i = g // m, g % m
        lo, hi = a.breaks[i], a.breaks[i + 1]
        rate = a.period_s * m * (hi - lo)
        t = a.period_s * (k + lo + (hi - lo) * (m * (s - k) - i))
        drive = form.drive(a.drive, fixed)
        return rate * field(t if form.reads_time else s, z, (_model(st, a), drive, scale))

    return rescaled


def _row_metrics(st: Structure, rows, a: FieldArgs, skip, n_cycles, theta0):
    """METRICS then STROKE from the states (physical units) at (settle start, the drive
    form's stroke points, the end)."""
    start, end = rows[0], rows[-1]
    opened, closed = DRIVE_FORMS[st.form].stroke(rows[1:-1, 3])
    work, dissipated_at = work_index(st.links)
    along = jnp.stack([start[:2], end[:2]]) @ jnp.stack([jnp.cos(theta0), jnp.sin(theta0)])
    count = n_cycles - skip
    per_cycle = (along[1] - along[0]) / count
    dissipated = (end[dissipated_at] - start[dissipated_at]) / count
    return jnp.stack([per_cycle / a.period_s, per_cycle, (end[work] - start[work]) / count,
                      dissipated, per_cycle / dissipated, DRIVE_FORMS[st.form].closing(a.drive),
                      opened, closed])


class SensitivityKey(NamedTuple):
    """What fixes an exported sensitivity program: the Structure and the shapes and dtypes
    of the arguments' leaves (the direction count is the call's, not the Structure's)."""

    structure: Structure
    shapes: tuple[tuple[tuple[int, ...], str], ...]  #: (shape, dtype name) of each leaf
    kind: str = "sensitivity"  #: names the exported program


def _program(st: Structure, args: tuple) -> Callable:
    """The compiled program of ``_run(st)`` for arguments shaped as ``args``: exported to
    disk like the integrator's (``model.integrate.compiled``), keyed by the Structure, the
    arguments' shapes and dtypes and the traced code (this module and the model)."""
    key = _program_key(st, args)
    return _compiled(key, jax.tree.structure(args), _export_path(key, Path(__file__)))


def _program_key(st: Structure, args: tuple) -> SensitivityKey:
    """The SensitivityKey of ``st`` called with ``args`` (arrays or Python numbers)."""
    return SensitivityKey(st, tuple((tuple(np.shape(leaf)), jnp.result_type(leaf).name)
                                for leaf in jax.tree.leaves(args)))


@lru_cache(maxsize=16)
def _compiled(key: SensitivityKey, treedef, path: Path | None) -> Callable:
    run = _run(key.structure)

    def flat(*leaves):
        return run(*jax.tree.unflatten(treedef, leaves))

    call = compiled(flat, tuple(jax.ShapeDtypeStruct(*shape) for shape in key.shapes), path)
    return lambda *args: call(*jax.tree.leaves(args))


def _run(st: Structure) -> Callable:
    """(vec, dirs, y0, fixed, jump_s, save_s, pick, skip, n_cycles, theta0, rtol, atol) ->
    (metrics, their derivatives (metric, direction), and whether the solve collided, reached
    max_steps or failed otherwise). ``dirs`` (k, P) are the directions; for a balanced closing
    torque the last is the torque's, and the derivatives returned are the total ones along
    the others (k - 1 columns)."""
    import diffrax
    import optimistix as optx

    rescaled = _rescaled_field(st)
    form = DRIVE_FORMS[st.form]

    def run(vec, dirs, y0, fixed, jump_s, save_s, pick, skip, n_cycles, theta0, rtol, atol):
        batched = dict(in_axes=0, out_axes=(None, 0))
        a, a_dot = jax.vmap(lambda d: jax.jvp(lambda v: _arguments(st, v), (vec,), (d,)),
                            **batched)(dirs)
        model = _model(st, a)
        scale = state_scale(model)

        def start(args):
            return form.start(args.drive, y0) / scale

        z0, s0 = jax.vmap(lambda da: jax.jvp(start, (a,), (da,)), **batched)(a_dot)
        size = z0.size  # one flat state: z, then each direction's S (one array for the solver)

        def augmented(s, state, args):
            z, sens = state[:size], state[size:].reshape(-1, size)

            def f(zz, aa):
                return rescaled(s, zz, aa, fixed, scale, jump_s)

            dz, dsens = jax.vmap(lambda dz, da: jax.jvp(f, (z, a), (dz, da)),
                                 **batched)(sens, a_dot)
            return jnp.concatenate([dz, dsens.ravel()])

        solver, controller, event = solver_setup(
            st.method, rtol, atol, jump_s, norm=lambda error: optx.rms_norm(error[:size]))
        collided = diffrax.Event(
            lambda t, y, args, **kw: collision_margin(t, y[:size], (model, None, scale)),
            root_finder=event.root_finder)
        sol = diffrax.diffeqsolve(
            diffrax.ODETerm(augmented), solver, t0=0.0, t1=n_cycles, dt0=None,
            y0=jnp.concatenate([z0, s0.ravel()]), saveat=diffrax.SaveAt(ts=save_s),
            stepsize_controller=controller, event=collided, max_steps=st.max_steps, throw=False)
        saved = sol.ys[pick]
        rows = saved[:, :size] * scale  # METRIC rows, then s = 1 and s = 2
        tangents = jnp.moveaxis(saved[:, size:].reshape(saved.shape[0], -1, size), 1, 0) * scale

        def metrics(r, args):
            return _row_metrics(st, r[:-2], args, skip, n_cycles, theta0)

        values, jac = jax.vmap(lambda dr, da: jax.jvp(metrics, (rows, a), (dr, da)),
                               **batched)(tangents, a_dot)
        jac = jac.T  # (metric, direction)
        if st.closing == "balanced":
            # r = alpha(2 T) - alpha(T) along each direction, the torque's last.
            dr = tangents[:, -1, 3] - tangents[:, -2, 3]
            dtau = -dr[:-1] / dr[-1]
            jac = jac[:, :-1] + jac[:, -1:] * dtau[None, :]
        return values, jac, *stopped(sol)

    return run


def _save_points(form, segments, m: int, skip: int, n_cycles: int) -> np.ndarray:
    """s of: the settle start, the drive form's stroke points (joint 1's last opening and
    closing ends), the end, then s = 1 and s = 2 (the balance residual's instants, clipped to
    the run)."""
    return np.array([skip, *form.stroke_points(segments, m, n_cycles), n_cycles,
                     min(1, n_cycles), min(2, n_cycles)], dtype=float)


# --- the public interface ----------------------------------------------------------------


def cycle_metrics(traj: Trajectory) -> dict[str, float]:
    """The settled metrics of METRICS from a simulated run's cycle starts, by the rules of
    ``analysis.metrics.run_metrics`` (the first ``settle_cycles`` cycles are transient)."""
    states = traj.cycle_states
    cycles = states.shape[0] - 1
    skip = traj.params.solver.settle_cycles if cycles > traj.params.solver.settle_cycles else 0
    theta0 = traj.params.initial.theta_rad
    work, dissipated_at = work_index(traj.params.geometry.links)
    along = states[:, :2] @ np.array([math.cos(theta0), math.sin(theta0)])
    count = cycles - skip
    per_cycle = (along[-1] - along[skip]) / count
    dissipated = (states[-1, dissipated_at] - states[skip, dissipated_at]) / count
    return {
        "settled_speed_m_per_s": per_cycle / traj.params.drive.period_s,
        "axial_displacement_per_cycle_m": per_cycle,
        "energy_per_cycle_J": (states[-1, work] - states[skip, work]) / count,
        "dissipated_per_cycle_J": dissipated,
        "efficiency_m_per_J": per_cycle / dissipated,
    }


def derivative_name(metric: str, parameter: str) -> str:
    """Column name of d metric / d parameter, e.g. 'd_settled_speed_m_per_s/d_fluid.n'."""
    return f"d_{metric}/d_{parameter}"


@dataclass(frozen=True)
class Sensitivities:
    """The settled metrics of a run and their derivatives: ``derivatives[metric][parameter]``
    is d metric / d parameter in SI units (the metric's unit per the parameter's), total
    derivatives through a balanced closing torque."""

    params: RunParams
    tau_close_N_m: float | tuple[float, ...] | None
    closing_rule: str
    values: dict[str, float]  #: metric (METRICS, then STROKE) -> value
    parameters: dict[str, float]  #: parameter -> value
    derivatives: dict[str, dict[str, float]]  #: metric -> parameter -> derivative

    def flat(self) -> dict[str, float]:
        """{'d_<metric>/d_<parameter>': derivative}, every pair."""
        return {derivative_name(m, p): v for m, row in self.derivatives.items()
                for p, v in row.items()}

    def elasticity(self, metric: str, parameter: str) -> float:
        """(p / m) dm/dp: the relative change of the metric per relative change of p."""
        value = self.values[metric]
        return self.derivatives[metric][parameter] * self.parameters[parameter] / value


def _closing(params: RunParams, tau_close_N_m, closing_rule):
    """(closing torque used, how it was chosen, how it depends on the others)."""
    drive = params.drive
    if not isinstance(drive, TORQUE_DRIVES):
        return None, "prescribed gait", "given"
    if tau_close_N_m is None:
        tau_close_N_m, closing_rule = resolve_tau_close(params)
    closing_rule = closing_rule or "given"
    if closing_rule not in ("balanced", "given", "zero_mean"):
        raise SimulationError(f"no derivative through the closing rule {closing_rule!r}")
    # The parameters say how the closing torque depends on the others; a value passed for a
    # balanced run must be its balanced root.
    closing = drive.tau_close_N_m if isinstance(drive.tau_close_N_m, str) else "given"
    return tau_close_N_m, closing_rule, closing


def _setup(params: RunParams, keys: Sequence[str], tau_close_N_m, closing: str):
    """The compiled program's Structure and its arguments (``_program``) for the derivatives
    by ``keys`` (and, for a balanced closing torque, along the torque last)."""
    drive, solver, g = params.drive, params.solver, params.geometry
    n_cycles = int(np.floor(solver.t_end_s / drive.period_s + 1e-12))
    if n_cycles < 1 or (closing == "balanced" and n_cycles < 2):
        raise SimulationError("sensitivities need at least one whole period before t_end_s "
                              "(two for a balanced closing torque)")
    skip = solver.settle_cycles if n_cycles > solver.settle_cycles else 0
    entries = _all_entries(params, 0.0 if tau_close_N_m is None else tau_close_N_m)
    breaks, segments = _merge_breaks(params, entries.keys)
    m = len(breaks)
    form = DRIVE_FORMS[drive.kind]
    jump = (np.zeros(0) if form.smooth
            else (np.arange(n_cycles)[:, None] + np.arange(m)[None, :] / m).ravel()[1:])
    n_jump = max(8, 1 << max(0, jump.size - 1).bit_length())
    names = tuple(entries.values)
    moved = [entries.keys[k] for k in keys]
    if closing == "balanced":
        moved.append(form.closing_direction(params))
    dirs = np.array([[float(n in group) for n in names] for group in moved])
    st = Structure(Spec(PROGRAM_KINDS[drive.kind], params.fluid.law, solver.dynamics),
                   drive.kind, closing, solver.method, solver.max_steps,
                   solver.quadrature_nodes, g.links, g.shape == "plate",
                   g.shape == "plate" and g.width_m is not None,
                   params.fluid.given_drag is not None, names,
                   tuple((b.names, b.wrap) for b in breaks), n_jump)
    fixed = form.fixed(params, segments, m, n_cycles, n_jump)
    save = _save_points(form, segments, m, skip, n_cycles)
    order = np.argsort(save, kind="stable")
    return st, (jnp.asarray([entries.values[n] for n in names]), jnp.asarray(dirs),
                jnp.asarray(initial_state(params)), fixed, jnp.asarray(pad_times(jump, n_jump)),
                jnp.asarray(save[order]), jnp.asarray(np.argsort(order)), float(skip),
                float(n_cycles), float(params.initial.theta_rad), solver.rtol, solver.atol)


def sensitivities(params: RunParams, wrt: Sequence[str] | None = None,
                  tau_close_N_m: float | None = None, closing_rule: str | None = None
                  ) -> Sensitivities:
    """Metrics of METRICS (then STROKE) and their derivatives with respect to ``wrt``
    (default: every key of ``parameter_keys``).

    ``tau_close_N_m`` is the closing torque the run uses if already known (e.g. from its
    simulation, with ``closing_rule``; for a balanced run it must be the balanced root);
    otherwise it is resolved as ``simulate`` does. Raises SimulationError if the links
    collide or the solver fails. Any chain, fluid law and dynamics; a torque drive (square or
    smooth wave) or the two-link imposed gait (DRIVE_FORMS)."""
    allowed = parameter_keys(params)
    keys = tuple(allowed if wrt is None else wrt)
    for k in keys:
        if k not in allowed:
            raise ValueError(f"cannot differentiate by {k!r} for this run; choose from {allowed}")
    tau_close_N_m, closing_rule, closing = _closing(params, tau_close_N_m, closing_rule)
    st, args = _setup(params, keys, tau_close_N_m, closing)
    metric_values, jac, *stops = _program(st, args)(*args)
    _check(*stops)
    metric_values, jac = np.asarray(metric_values), np.asarray(jac)
    if not (np.all(np.isfinite(metric_values)) and np.all(np.isfinite(jac))):
        raise SimulationError("the differentiated solve gave non-finite values")
    values = parameter_values(params, tau_close_N_m)
    return Sensitivities(
        params=params, tau_close_N_m=tau_close_N_m, closing_rule=closing_rule,
        values={m: float(v) for m, v in zip(METRICS + STROKE, metric_values)},
        parameters={k: values[k] for k in keys},
        derivatives={m: {k: float(jac[i, j]) for j, k in enumerate(keys)}
                     for i, m in enumerate(METRICS + STROKE)},
    )


def differentiable(params: RunParams) -> bool:
    """Whether ``sensitivities`` takes the run: any chain, fluid law (given drag too) and
    dynamics, with a drive that has a rescaled form (DRIVE_FORMS: the torque drives and the
    two-link imposed gait; not the imposed Fourier or polygon gaits)."""
    return params.drive.kind in DRIVE_FORMS


def _require_supported(params: RunParams) -> None:
    if not differentiable(params):
        raise SimulationError(f"sensitivities have no rescaled form for drive.kind = "
                              f"{params.drive.kind!r}; one of {sorted(DRIVE_FORMS)}")


def _check(collided, max_steps_reached, failed) -> None:
    if collided:
        raise SimulationError("the links collide before t_end_s: no settled metrics to "
                              "differentiate")
    if max_steps_reached:
        raise SimulationError("the differentiated solve failed: it reached solver.max_steps")
    if failed:
        raise SimulationError("the differentiated solve failed")


def format_table(sens: Sensitivities, metrics: Sequence[str] = METRICS) -> str:
    """Plain-text table: one row per parameter, its value, d metric / d parameter (SI) for
    each metric, then the elasticity of each metric ((p/m) dm/dp)."""
    head = ["parameter", "value"] + [f"d_{m}" for m in metrics] + [f"elasticity_{m}"
                                                                   for m in metrics]
    rows = [head]
    for p, value in sens.parameters.items():
        rows.append([p, f"{value:.6g}"]
                    + [f"{sens.derivatives[m][p]:.6e}" for m in metrics]
                    + [f"{sens.elasticity(m, p):+.5f}" for m in metrics])
    widths = [max(len(r[i]) for r in rows) for i in range(len(head))]
    lines = ["  ".join(cell.rjust(w) if i else cell.ljust(w)
                       for i, (cell, w) in enumerate(zip(row, widths))) for row in rows]
    values = ", ".join(f"{m} = {sens.values[m]:.6e}" for m in metrics)
    closing = ("" if sens.tau_close_N_m is None
               else "tau_close_N_m = " + ", ".join(f"{v:.6e}" for v in np.atleast_1d(
                   sens.tau_close_N_m)) + f" ({sens.closing_rule}); ")
    return f"{closing}{values}\n" + "\n".join(lines) + "\n"


#: The sweep slopes' tolerances, as a fraction of the run's; a balanced closing torque is
#: solved again at them. The slope by mu0 at n 0.5, mu0 0.2 Pa s (3.50e-6 m/s per Pa s by
#: central differences at rtol 1e-11) is a near-cancellation of the direct effect and the
#: torque's: the run's own balanced torque, 8.5e-12 relative off the converged one, puts it
#: 1.5 % off even with the slope solved ten times tighter, and 2.5 % at the run's own
#: tolerances. Torque and slope both at a tenth: 2.5e-3 there, 4e-5 at n 0.3.
SLOPE_TOLERANCE_FACTOR = 0.1


def swept_sensitivities(params: RunParams, swept: Sequence[str], traj: Trajectory
                        ) -> dict[str, float]:
    """d(settled speed)/d(swept key) for each differentiable swept key of a sweep point,
    under the names of ``derivative_name`` (for the run's metrics record), solved at
    SLOPE_TOLERANCE_FACTOR times the run's tolerances, a balanced closing torque too. Keys
    that are not differentiable (e.g. the solver's), and drives without a rescaled form, give
    nothing; a run that did not end ``ok``, or whose differentiated solve fails, gives NaN
    (its metrics are not settled values)."""
    if not differentiable(params):  # an imposed Fourier or polygon gait: no slope columns
        return {}
    keys = [k for k in swept if k in parameter_keys(params)]
    metric = "settled_speed_m_per_s"
    names = [derivative_name(metric, k) for k in keys]
    if not keys:
        return {}
    if traj.status == "ok":
        try:
            solver = params.solver
            tighter = params.with_overrides({
                "solver.rtol": solver.rtol * SLOPE_TOLERANCE_FACTOR,
                "solver.atol": solver.atol * SLOPE_TOLERANCE_FACTOR})
            tau, rule = ((traj.tau_close_N_m, traj.closing_rule)
                         if traj.closing_rule != "balanced" else resolve_tau_close(tighter))
            if rule == traj.closing_rule:  # else the tighter solve found no balance: NaN
                sens = sensitivities(tighter, keys, tau, rule)
                return {n: sens.derivatives[metric][k] for n, k in zip(names, keys)}
        except SimulationError:
            pass
    return {n: math.nan for n in names}


def as_mapping(sens: Sensitivities) -> Mapping[str, float]:
    """Metrics and every derivative in one flat mapping (e.g. for a JSON record)."""
    return {**sens.values, **sens.flat()}
