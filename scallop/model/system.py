"""The model assembled once: the parameters of a run as the arrays every solve reads.

Every scalar a run's arrays are made of is an *entry*, by name ('length[0]', 'mu0_Pa_s',
'd[1]', ...; ``entries``). ``assemble`` builds the ``System`` (the chain, the fluid, the
quadrature, the drive's and the loads' arrays) from a getter of the entries and the arrays
that are not differentiable (the drive's switching instants). It is the one assembly: a run
calls it with floats (``build``), the sensitivities with traced values, and differentiating it
along a direction in entry space is what d/d(parameter) means. ``Structure`` is what fixes it
statically (part of every compiled program's key); ``Spec`` what fixes the vector field.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any, NamedTuple

import jax.numpy as jnp
import numpy as np
from jax import Array

from .. import loads
from ..core.entries import Entries
from ..drives import DRIVES, Drive
from ..laws import LAWS
from ..loads import Load
from ..params import RunParams
from .chain import Chain
from .fluid import Medium, Quadrature, Resistance, resistance

#: The fluid law's entries, in the order of ``Medium``.
FLUID_ENTRIES = Medium._fields


class Spec(NamedTuple):
    """What the vector field is, as static names (part of a compiled program's key)."""

    drive: str  #: the drive's traced form (``Drive.TRACED``)
    law: str  #: fluid law (``laws.LAWS``)
    dynamics: str  #: 'inertial' or 'overdamped'
    load: str = ""  #: the external load's traced form (``Load.TRACED``; '': none)


class System(NamedTuple):
    """Everything the vector field reads, as arrays (a pytree)."""

    chain: Chain
    medium: Medium
    resistance: Resistance
    quad: Quadrature
    drive: Any  #: the drive kind's arrays (``Drive.arrays``)
    load: Any = ()  #: the load kind's arrays (``Load.arrays``)


class Structure(NamedTuple):
    """What fixes the assembly statically: the shapes and the forms, no values."""

    links: int  #: N
    nodes: int  #: quadrature nodes per link
    plate: bool  #: plates (force per area times width) or filaments
    widths: bool  #: plate widths given (else square plates)
    given_drag: bool  #: drag coefficients given (else from the slenderness)
    drive: str  #: drive.kind
    closing: str  #: how a closing torque depends on the others: 'given', 'balanced', 'zero_mean'
    field: str = ""  #: the field's traced form (``Load.traced_name``; '': none)
    wall: bool = False  #: a plane wall (``fluid.wall_distance_m``)


def spec_of(params: RunParams) -> Spec:
    return Spec(params.drive.TRACED, params.fluid.effective_law, params.solver.dynamics,
                params.field.traced_name)


def structure_of(params: RunParams, closing: str = "given") -> Structure:
    g = params.geometry
    return Structure(g.links, params.solver.quadrature_nodes, g.shape == "plate",
                     g.shape == "plate" and g.width_m is not None,
                     params.fluid.given_drag is not None, params.drive.kind, closing,
                     params.field.traced_name, params.fluid.has_wall)


def _merge(*parts: Entries) -> Entries:
    return Entries({k: float(v) for p in parts for k, v in p.values.items()},
                   {k: v for p in parts for k, v in p.keys.items()})


def geometry_entries(params: RunParams) -> Entries:
    """Per link: length[i], thickness[i], mass[i] (width[i] for plates of given width), and
    the plates' wave number. A key for each number given for one link or for all; lists of
    per-link values are held fixed."""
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


def fluid_entries(params: RunParams) -> Entries:
    """The law's parameters (keys for those the law depends on), given drag coefficients and
    the wall's distance."""
    f = params.fluid
    values = {name: getattr(f, name) for name in FLUID_ENTRIES}
    keys = {f"fluid.{name}": (name,) for name in LAWS[f.law].PARAMETERS}
    if f.given_drag is not None:
        values.update(b_par=f.b_par_Pa_s, b_perp=f.b_perp_Pa_s)
        keys.update({"fluid.b_par_Pa_s": ("b_par",), "fluid.b_perp_Pa_s": ("b_perp",)})
    if f.has_wall:
        values["wall_distance"] = f.wall_distance_m
        keys["fluid.wall_distance_m"] = ("wall_distance",)
    return Entries(values, keys)


def entries(params: RunParams, tau_close_N_m=None) -> Entries:
    """Every entry of the run, fluid, drive (with the closing torque used), field and
    geometry, and every differentiable key with the entries it moves."""
    return _merge(fluid_entries(params),
                  params.drive.entries(params.geometry.joints, tau_close_N_m),
                  params.field.entries(params.geometry), geometry_entries(params))


def drive_kind(structure: Structure) -> type[Drive]:
    return DRIVES[structure.drive]


def load_kind(structure: Structure) -> type[Load]:
    return loads.traced(structure.field)


def _per_link(structure: Structure, get, quantity: str) -> Array:
    return jnp.stack([jnp.asarray(get(f"{quantity}[{i}]"), float)
                      for i in range(structure.links)])


def _widths(structure: Structure, get) -> Array:
    """A plate's width along the hinge axis (square plates: its length) [m]."""
    return _per_link(structure, get, "width" if structure.widths else "length")


def chain_of(structure: Structure, get) -> Chain:
    """The chain from the entries: plates carry the force per area times their width (times
    the sheet's wave number), filaments the force per length."""
    length = _per_link(structure, get, "length")
    drag_width = (_widths(structure, get) * get("wave_number") if structure.plate
                  else jnp.ones(structure.links))
    return Chain.build(length, _per_link(structure, get, "thickness"),
                       _per_link(structure, get, "mass"), drag_width)


def wall_reach(structure: Structure, get) -> Array:
    """(N,) how far each link reaches towards the wall from its axis [m]: a filament its
    radius, a plate (standing across the gap, its width along the hinge axis) half its
    width."""
    if structure.plate:
        return _widths(structure, get) / 2
    return _per_link(structure, get, "thickness") / 2


def assemble(structure: Structure, get, drive_fixed: tuple, rescaled: bool = False,
             chain: Chain | None = None, load_fixed: tuple = ()) -> System:
    """The System from the entries (``get(name)``: floats, or traced values) and the drive's
    and the load's non-differentiable arrays; ``rescaled``: the drive as the rescaled solve
    reads it; ``chain``: the chain already built from the same entries."""
    chain = chain_of(structure, get) if chain is None else chain
    medium = Medium(*(jnp.asarray(get(name), float) for name in FLUID_ENTRIES))
    given = (get("b_par"), get("b_perp")) if structure.given_drag else None
    wall = (jnp.asarray(get("wall_distance"), float), wall_reach(structure, get)
            ) if structure.wall else (None, None)
    drive = drive_kind(structure).arrays(get, drive_fixed, structure.links - 1,
                                         structure.closing, rescaled)
    load = load_kind(structure).arrays(get, load_fixed, structure.links, rescaled)
    return System(chain, medium, resistance(medium, chain, given, *wall),
                  Quadrature.gauss_legendre(structure.nodes), drive, load)


def build(params: RunParams, tau_close_N_m=None, drive_fixed: tuple | None = None,
          load_fixed: tuple | None = None) -> System:
    """The System of a run (floats): its closing torque as resolved (a number; None: 0, for
    the consumers that read no drive), ``drive_fixed`` and ``load_fixed`` from
    ``params.drive.fixed`` and ``params.field.fixed`` (default: for the whole run, padded to
    its switches)."""
    structure = structure_of(params)
    t_end = params.solver.t_end_s
    if drive_fixed is None:
        drive, joints = params.drive, params.geometry.joints
        count = drive.jump_times(joints, t_end).size
        drive_fixed = drive.fixed(joints, t_end, max(8, 1 << max(0, count - 1).bit_length()))
    if load_fixed is None:
        count = params.field.jump_times(t_end).size
        load_fixed = params.field.fixed(params.geometry, t_end,
                                        max(8, 1 << max(0, count - 1).bit_length()))
    values = entries(params, tau_close_N_m).values
    geometry = tuple(sorted(geometry_entries(params).values.items()))
    chain = _chain(structure._replace(drive="", closing="", nodes=0, field="", wall=False),
                   geometry)
    return assemble(structure, values.__getitem__, drive_fixed, chain=chain,
                    load_fixed=load_fixed)


# The points of a sweep share their geometry, and each point builds its system twice (root
# solve, run): built once, its chain spares each about 1 ms of eager JAX operations (with the
# cached quadrature: asymmetric run 45 -> 43 ms, root solve 14 -> 12 ms). JAX arrays are
# immutable, so sharing them is safe. Traced entries (the sensitivities) are no cache keys.
@lru_cache(maxsize=64)
def _chain(structure: Structure, geometry: tuple) -> Chain:
    return chain_of(structure, dict(geometry).__getitem__)


def example_system(spec: Spec, links: int, nodes: int, size: int, n_jump: int,
                   lead: tuple = (), load_size: int = 0) -> System:
    """A System of the right shapes and dtypes (values irrelevant), for compiling; ``lead``
    prepends a batch axis to every array."""
    import jax

    from ..drives import traced

    def f64(*shape):
        return jnp.zeros(lead + shape)

    n = links
    chain = Chain(*(f64(n),) * 4, f64(n, n), f64(n), f64(n, n), f64(n), f64(n, n), f64(n))
    drive = traced(spec.drive).example(links - 1, size, n_jump)
    drive = type(drive)(*(jnp.zeros(lead + leaf.shape, leaf.dtype) for leaf in drive))
    load = jax.tree.map(lambda leaf: jnp.zeros(lead + np.shape(leaf), np.asarray(leaf).dtype),
                        loads.traced(spec.load).example(links, load_size, n_jump))
    return System(chain, Medium(*(f64(),) * len(FLUID_ENTRIES)),
                  Resistance(f64(n), f64(n), f64(n), f64(n)),
                  Quadrature(f64(nodes), f64(nodes)), drive, load)


def state_scale(system: System) -> Array:
    """(2n + 2,) the unit each state component is integrated in: link 1's length for
    positions, 1 rad for angles, and its drag energy w b_perp L^3 (1/s) for work, so that one
    absolute tolerance suits every component."""
    chain = system.chain
    length = chain.length_m[0]
    energy = chain.drag_width[0] * system.resistance.b_perp_Pa_s[0] * length**3
    angles = jnp.ones(chain.n_links)
    position = jnp.stack([length, length])
    return jnp.concatenate([position, angles, position, angles, jnp.stack([energy, energy])])
