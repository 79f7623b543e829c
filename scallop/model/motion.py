"""The equations of motion closed by the drive: the vector field the integrator sees.

Inertial dynamics: a torque drive gives forward dynamics; an imposed gait gives inverse
dynamics of the joints, with the torques that realise it. Overdamped dynamics
(``overdamped``): the rates from the force balance. The state is q (n), qdot (n), then the
running input work and fluid dissipation [J], which make the power balance checkable to
solver tolerance (in the overdamped limit the qdot slots carry the balanced rates and are not
integrated).
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from .. import loads
from ..core.section import TWO_PI
from ..drives import traced
from .chain import contract, kinetic_energy, link_poses
from .dynamics import BODY, accelerations, accelerations_with_shape_imposed
from .fluid import LinkLoads, link_loads
from .overdamped import body_velocity, free_velocity
from .system import Spec, System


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

#: A trajectory's columns of the integrated state, the same for every N: the body's
#: coordinates and rates one number per row, the joints' angles and rates one array of N - 1
#: per row (``state_columns``), then the running input work and dissipation.
STATE_COLUMNS = ("x_m", "y_m", "theta_rad", "alpha_rad", "xdot_m_per_s", "ydot_m_per_s",
                 "thetadot_rad_per_s", "alphadot_rad_per_s", "work_in_J", "dissipated_J")
#: The columns of STATE_COLUMNS that hold one value per joint.
JOINT_STATE_COLUMNS = ("alpha_rad", "alphadot_rad_per_s")


def state_columns(states, n_links: int) -> dict:
    """(rows, 2n + 2) states (NumPy) as the named STATE_COLUMNS: (rows,) for the body,
    (rows, N - 1) for the joints."""
    n = n_links + 2
    q, rates = states[:, :n], states[:, n:2 * n]
    work, dissipated = work_index(n_links)
    values = (q[:, 0], q[:, 1], q[:, 2], q[:, BODY:], rates[:, 0], rates[:, 1], rates[:, 2],
              rates[:, BODY:], states[:, work], states[:, dissipated])
    return dict(zip(STATE_COLUMNS, values))


def state_of(columns: dict, row: int):
    """(2n,) q and qdot at ``row`` of trajectory columns (``state_columns``'s inverse)."""
    import numpy as np

    return np.concatenate([np.atleast_1d(columns[name][row]) for name in STATE_COLUMNS[:8]])


def shape_motion(shape, arrays, t: Array) -> tuple[Array, Array, Array]:
    """(angles [rad], rates [rad/s], accelerations [rad/s^2]), each (J,), of an imposed gait
    ``shape(arrays, t)`` at time t: its exact derivatives in time (forward-mode AD)."""

    def angle_and_rate(time):
        return jax.jvp(lambda tt: shape(arrays, tt), (time,), (jnp.ones_like(time),))

    (angles, rates), (_, accels) = jax.jvp(angle_and_rate, (t,), (jnp.ones_like(t),))
    return angles, rates, accels


class Response(NamedTuple):
    """The motion the drive and the fluid produce at one instant."""

    q: Array  #: (n,) configuration actually used (joint angles imposed by a gait)
    qdot: Array  #: (n,)
    qddot: Array  #: (n,) zero in the overdamped limit
    torque_N_m: Array  #: (J,) joint torques
    loads: LinkLoads  #: the fluid's
    external_N: Array | None = None  #: (n,) the external load's generalised force, if any


def load_force(spec: Spec, system: System, t: Array, q: Array) -> Array | None:
    """(n,) the external load's generalised force -dU/dq at q [N, N m], or None without a
    load. U is the load's energy of the links' centres and directions (``loads.base``)."""
    if not spec.load:
        return None
    kind = loads.traced(spec.load)

    def energy(coordinates):
        poses = link_poses(system.chain, coordinates)
        centres = 0.5 * (poses.base_m + poses.tip_m)
        return kind.energy(system.load, t, centres, poses.angle_rad)

    return -jax.grad(energy)(q)


def _loads(spec: Spec, system: System, q: Array, qdot: Array) -> LinkLoads:
    return link_loads(spec.law, system.medium, system.resistance, system.chain, system.quad,
                      q, qdot)


def respond(spec: Spec, system: System, t: Array, q: Array, qdot: Array,
            t_load: Array | None = None) -> Response:
    """Close the equations of motion with the drive and the external load (see the module
    docstring): a drive that sets the joint torques gives forward dynamics, one that imposes
    the joint angles inverse dynamics. ``t_load``: the instant the load is read at, if not t
    (the rescaled solve reads a torque drive in rescaled time, the load in physical time)."""
    drive = traced(spec.drive)
    if drive.ACTUATES == "torque":
        torque = drive.torque(system.drive, t)
        external = load_force(spec, system, t if t_load is None else t_load, q)
        applied = jnp.concatenate([jnp.zeros(BODY), torque])
        applied = applied if external is None else applied + external
        if spec.dynamics == "overdamped":
            qdot = free_velocity(spec.law, system, q, applied)
            return Response(q, qdot, jnp.zeros_like(qdot), torque,
                            _loads(spec, system, q, qdot), external)
        fluid = _loads(spec, system, q, qdot)
        qddot = accelerations(system.chain, q, qdot, fluid.generalized_N + applied)
        return Response(q, qdot, qddot, torque, fluid, external)
    angles, rates, accels = shape_motion(drive.shape, system.drive, t)
    q = jnp.concatenate([q[:BODY], angles])
    external = load_force(spec, system, t if t_load is None else t_load, q)
    if spec.dynamics == "overdamped":
        body_force = None if external is None else external[:BODY]
        qdot = jnp.concatenate([body_velocity(spec.law, system, q, rates, body_force), rates])
        fluid = _loads(spec, system, q, qdot)
        joints = fluid.generalized_N[BODY:]
        joints = joints if external is None else joints + external[BODY:]
        return Response(q, qdot, jnp.zeros_like(qdot), -joints, fluid, external)
    qdot = jnp.concatenate([qdot[:BODY], rates])
    fluid = _loads(spec, system, q, qdot)
    forces = fluid.generalized_N if external is None else fluid.generalized_N + external
    qddot, torque = accelerations_with_shape_imposed(system.chain, q, qdot, forces, accels)
    return Response(q, qdot, qddot, torque, fluid, external)


def input_power(r: Response) -> Array:
    """[W] the power the drive's joint torques and the external load put into the body."""
    power = contract(r.torque_N_m, r.qdot[BODY:])
    return power if r.external_N is None else power + jnp.sum(r.external_N * r.qdot)


def vector_field(spec: Spec):
    """The vector field of the integrated state in the units of ``state_scale``; ``args``
    are (System, scale) or (System, scale, t_load), t_load the instant the external load is
    read at if not t (``respond``)."""

    def field(t, ys, args):
        system, scale, *t_load = args
        y = ys * scale
        n = system.chain.n_links + 2
        r = respond(spec, system, t, y[:n], y[n:2 * n], *t_load)
        power = jnp.stack([input_power(r), r.loads.dissipation_W])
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
    system, scale = args[0], args[1]  # (System, scale, ...): any extra args ignored
    chain = system.chain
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
    input_power_W: Array  #: the drive's and the external load's [W]
    dissipation_W: Array
    kinetic_energy_J: Array
    carreau_factor_min: Array
    carreau_factor_max: Array
    field_T: Array  #: (2,) the external field at the links' mean centre [T] (0: none)


def diagnose(spec: Spec, system: System, t: Array, y: Array) -> tuple[Array, Diagnostics]:
    """The state a row reports (an imposed gait's angles, the overdamped rates) and the
    diagnostics at time t (y unscaled)."""
    n = system.chain.n_links + 2
    r = respond(spec, system, t, y[:n], y[n:2 * n])
    y = jnp.concatenate([r.q, r.qdot, y[2 * n:]])
    kinetic = (kinetic_energy(system.chain, r.q, r.qdot) if spec.dynamics == "inertial"
               else jnp.zeros(()))
    poses = link_poses(system.chain, r.q)
    centre = jnp.mean(0.5 * (poses.base_m + poses.tip_m), axis=0)
    field = (loads.traced(spec.load).field_at(system.load, t, centre[None])[0] if spec.load
             else jnp.zeros(2))
    return y, Diagnostics(
        r.torque_N_m,
        input_power(r),
        r.loads.dissipation_W,
        kinetic,
        jnp.min(r.loads.viscosity_ratio),
        jnp.max(r.loads.viscosity_ratio),
        field,
    )
