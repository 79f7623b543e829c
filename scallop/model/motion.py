"""The equations of motion closed by the drive: the vector field the integrator sees.

Inertial dynamics: a torque drive gives forward dynamics; an imposed gait gives inverse
dynamics of the joints, with the torques that realise it. Overdamped dynamics
(``overdamped``): the rates from the force balance. The state is q (n), qdot (n), then the
running input work and fluid dissipation [J], which make the power balance checkable to
solver tolerance (in the overdamped limit the qdot slots carry the balanced rates and are not
integrated).
"""

from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import jax.numpy as jnp
import numpy as np
from jax import Array

from ..params import TWO_PI, RunParams
from .chain import Chain, contract, kinetic_energy, link_poses
from .drive import joint_torque
from .dynamics import BODY, accelerations, accelerations_with_shape_imposed
from .fluid import LinkLoads, Medium, Quadrature, Resistance, link_loads, resistance
from .gaits import shape_motion
from .overdamped import body_velocity, free_velocity

#: Drive kinds as the program sees them: the two-link 'prescribed' gait is a polygon.
PROGRAM_KINDS = {"torque": "torque", "smooth_torque": "smooth_torque",
                 "prescribed": "polygon", "polygon": "polygon", "fourier": "fourier"}
#: Program kinds driven by joint torques (forward dynamics).
TORQUE_KINDS = ("torque", "smooth_torque")


def state_names(n_links: int) -> tuple[str, ...]:
    """Names of q and qdot; two links keep the names x_m, ..., alpha_rad, alphadot_rad_per_s."""
    if n_links == 2:
        joints, rates = ["alpha_rad"], ["alphadot_rad_per_s"]
    else:
        joints = [f"alpha_{j}_rad" for j in range(1, n_links)]
        rates = [f"alphadot_{j}_rad_per_s" for j in range(1, n_links)]
    return ("x_m", "y_m", "theta_rad", *joints,
            "xdot_m_per_s", "ydot_m_per_s", "thetadot_rad_per_s", *rates)


STATE_NAMES = state_names(2)


def work_index(n_links: int) -> tuple[int, int]:
    """Indices of the running input work and dissipation in the state."""
    n = n_links + 2
    return 2 * n, 2 * n + 1


WORK, DISSIPATED = work_index(2)


class Spec(NamedTuple):
    """What the vector field is, as static names (part of a compiled program's key)."""

    kind: str  #: 'torque', 'smooth_torque', 'polygon' or 'fourier'
    law: str  #: fluid law (``fluid_laws.LAWS``)
    dynamics: str  #: 'inertial' or 'overdamped'


class Model(NamedTuple):
    """Everything the vector field needs besides the drive, as arrays."""

    chain: Chain
    medium: Medium
    resistance: Resistance
    quad: Quadrature

    @classmethod
    def from_params(cls, params: RunParams) -> Model:
        g = params.geometry
        length = g.per_link("length")
        if g.shape == "plate":
            drag_width = [w * g.wave_number_per_m for w in g.per_link("width")]
        else:
            drag_width = [1.0] * g.links
        chain = _chain(tuple(length), g.per_link("thickness"), g.per_link("mass"),
                       tuple(drag_width))
        medium = Medium.from_params(params.fluid)
        return cls(chain, medium, resistance(medium, chain, params.fluid.given_drag),
                   Quadrature.gauss_legendre(params.solver.quadrature_nodes))


# The points of a sweep share their geometry, and each point builds its model twice (root
# solve, run): built once, its chain spares each model about 1 ms of eager JAX operations
# (with the cached quadrature: asymmetric run 45 -> 43 ms, root solve 14 -> 12 ms). JAX arrays
# are immutable, so sharing them is safe. Chain.build itself also takes traced per-link
# values (analysis.sensitivity), which cannot be cache keys.
@lru_cache(maxsize=64)
def _chain(length, thickness, mass, drag_width) -> Chain:
    return Chain.build(length, thickness, mass, drag_width)


def spec_of(params: RunParams) -> Spec:
    return Spec(PROGRAM_KINDS[params.drive.kind], params.fluid.effective_law,
                params.solver.dynamics)


class Response(NamedTuple):
    """The motion the drive and the fluid produce at one instant."""

    q: Array  #: (n,) configuration actually used (joint angles imposed by a gait)
    qdot: Array  #: (n,)
    qddot: Array  #: (n,) zero in the overdamped limit
    torque_N_m: Array  #: (J,) joint torques
    loads: LinkLoads


def _loads(spec: Spec, model: Model, q: Array, qdot: Array) -> LinkLoads:
    return link_loads(spec.law, model.medium, model.resistance, model.chain, model.quad, q, qdot)


def respond(spec: Spec, model: Model, drive, t: Array, q: Array, qdot: Array) -> Response:
    """Close the equations of motion with the drive (see the module docstring)."""
    if spec.kind in TORQUE_KINDS:
        torque = joint_torque(spec.kind, drive, t)
        actuation = jnp.concatenate([jnp.zeros(BODY), torque])
        if spec.dynamics == "overdamped":
            qdot = free_velocity(spec.law, model, q, actuation)
            return Response(q, qdot, jnp.zeros_like(qdot), torque, _loads(spec, model, q, qdot))
        loads = _loads(spec, model, q, qdot)
        qddot = accelerations(model.chain, q, qdot, loads.generalized_N + actuation)
        return Response(q, qdot, qddot, torque, loads)
    angles, rates, accels = shape_motion(spec.kind, drive, t)
    q = jnp.concatenate([q[:BODY], angles])
    if spec.dynamics == "overdamped":
        qdot = jnp.concatenate([body_velocity(spec.law, model, q, rates), rates])
        loads = _loads(spec, model, q, qdot)
        return Response(q, qdot, jnp.zeros_like(qdot), -loads.generalized_N[BODY:], loads)
    qdot = jnp.concatenate([qdot[:BODY], rates])
    loads = _loads(spec, model, q, qdot)
    qddot, torque = accelerations_with_shape_imposed(
        model.chain, q, qdot, loads.generalized_N, accels)
    return Response(q, qdot, qddot, torque, loads)


def state_scale(model: Model) -> Array:
    """(2n + 2,) the unit each state component is integrated in: link 1's length for
    positions, 1 rad for angles, and its drag energy w b_perp L^3 (1/s) for work, so that one
    absolute tolerance suits every component."""
    chain = model.chain
    length = chain.length_m[0]
    energy = chain.drag_width[0] * model.resistance.b_perp_Pa_s[0] * length**3
    angles = jnp.ones(chain.n_links)
    position = jnp.stack([length, length])
    return jnp.concatenate([position, angles, position, angles, jnp.stack([energy, energy])])


def vector_field(spec: Spec):
    def field(t, ys, args):
        model, drive, scale = args
        y = ys * scale
        n = model.chain.n_links + 2
        r = respond(spec, model, drive, t, y[:n], y[n:2 * n])
        power = jnp.stack([contract(r.torque_N_m, r.qdot[BODY:]), r.loads.dissipation_W])
        dy = jnp.concatenate([r.qdot, r.qddot, power])
        return dy / scale

    return field


def _segment_distance(p0, p1, q0, q1):
    """Distance between segments p0p1 and q0q1 that do not cross: the least of the four
    endpoint-to-segment distances. Each point (..., 2): any leading axes are pairs of
    segments, measured all at once."""
    def point_segment(x, a, b):
        d = b - a
        u = jnp.clip(jnp.sum((x - a) * d, axis=-1) / jnp.sum(d * d, axis=-1), 0.0, 1.0)
        return jnp.linalg.norm(x - (a + u[..., None] * d), axis=-1)

    return jnp.minimum(jnp.minimum(point_segment(p0, q0, q1), point_segment(p1, q0, q1)),
                       jnp.minimum(point_segment(q0, p0, p1), point_segment(q1, p0, p1)))


def contact_pairs(n_links: int) -> tuple[tuple[int, int], ...]:
    """Pairs of links that are not neighbours (0-based)."""
    return tuple((i, j) for i in range(n_links) for j in range(i + 2, n_links))


def collision_margin(t, y, args, **kwargs):
    """Positive while no joint has folded onto itself (every alpha_j in (0, 2 pi)) and no two
    links that are not neighbours touch (their distance exceeds their mean thickness); its
    zero is the collision. Joints in rad^2, contacts in units of link 1's length (y is scaled,
    angles integrated in radians).

    The (N - 1)(N - 2) / 2 pairs are measured as arrays, gathered by constant indices: one
    expression whatever N. Written out pair by pair, XLA took 10 s to compile the margin at
    N = 8 (21 pairs; a run's program holds three copies of it), and at N = 3 to 8 it ran
    1.0 to 5.4 times slower (docs/speed.md, "Cost with N")."""
    model, scale = args[0], args[2]  # (model, drive, scale, ...): any extra args ignored
    chain = model.chain
    n = chain.n_links + 2
    alpha = y[BODY:n]
    margin = jnp.min(alpha * (TWO_PI - alpha))
    pairs = contact_pairs(chain.n_links)
    if pairs:
        first, second = (np.asarray(side) for side in zip(*pairs))
        poses = link_poses(chain, y[:n] * scale[:n])
        base, tip, thickness = poses.base_m, poses.tip_m, chain.thickness_m
        gaps = (_segment_distance(base[first], tip[first], base[second], tip[second])
                - (thickness[first] + thickness[second]) / 2) / chain.length_m[0]
        margin = jnp.minimum(margin, jnp.min(gaps))
    return margin


class Diagnostics(NamedTuple):
    torque_N_m: Array  #: (J,)
    input_power_W: Array
    dissipation_W: Array
    kinetic_energy_J: Array
    carreau_factor_min: Array
    carreau_factor_max: Array


def diagnose(spec: Spec, model: Model, drive, t: Array, y: Array) -> tuple[Array, Diagnostics]:
    n = model.chain.n_links + 2
    r = respond(spec, model, drive, t, y[:n], y[n:2 * n])
    y = jnp.concatenate([r.q, r.qdot, y[2 * n:]])
    kinetic = (kinetic_energy(model.chain, r.q, r.qdot) if spec.dynamics == "inertial"
               else jnp.zeros(()))
    return y, Diagnostics(
        r.torque_N_m,
        contract(r.torque_N_m, r.qdot[BODY:]),
        r.loads.dissipation_W,
        kinetic,
        jnp.min(r.loads.viscosity_ratio),
        jnp.max(r.loads.viscosity_ratio),
    )
