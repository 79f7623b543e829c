"""Magnetic loads (scallop.model.magnetic) and fields (scallop.model.magnetic_field): the
generalised force -dU/dq against the torques and forces on the links, a uniform field's lack
of net force, the reversed field, magpylib-jax's kernels against closed-form fields, their
gradients against finite differences, and the waveforms."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from scallop.model import magnetic
from scallop.model import magnetic_field as mf
from scallop.model.chain import Chain, link_poses

MU0 = 1.25663706127e-6  # vacuum permeability [T m / A] (CODATA 2018, magpylib's)


def chain_of(n_links):
    lengths = np.linspace(0.8e-3, 1.2e-3, n_links)
    return Chain.build(lengths, 0.1 * lengths, 1e-9 * np.ones(n_links), np.ones(n_links))


def state(n_links, seed=0):
    rng = np.random.default_rng(seed)
    return jnp.asarray(np.concatenate([rng.uniform(-1e-3, 1e-3, 2), [rng.uniform(-3, 3)],
                                       rng.uniform(0.6, 5.6, n_links - 1)]))


def moments(n_links):
    return (jnp.asarray(np.linspace(1e-6, 3e-6, n_links)),
            jnp.asarray(np.linspace(-0.4, 1.3, n_links)))


def centres(chain, q):
    poses = link_poses(chain, q)
    return (poses.base_m + poses.tip_m) / 2.0, poses.angle_rad


def generalized_force(chain, field, t, n_links, q):
    """-dU/dq, compiled as one program (eagerly, each of the chain's small operations would
    compile on its own: seconds per test)."""
    return jax.jit(lambda q: magnetic.generalized_force(energy(chain, field, t, n_links), q))(q)


def link_loads(field, t, n_links, c, phi):
    return jax.jit(lambda c, phi: magnetic.link_loads(field, *moments(n_links), t, c, phi))(
        c, phi)


def energy(chain, field, t, n_links):
    m, beta = moments(n_links)

    def u(q):
        c, phi = centres(chain, q)
        return magnetic.field_energy(field, m, beta, t, c, phi)

    return u


def sources():
    """A dipole and a magnetised sphere beside the chain (the other kinds' kernels take
    seconds to compile under grad; they are checked on their own below)."""
    kinds = ("dipole", "sphere")
    return kinds, (
        mf.Source(np.array([2e-3, -3e-3, 1e-3]), np.eye(3), np.zeros(0),
                  np.array([1e-4, 3e-4, -2e-4])),
        mf.Source(np.array([-4e-3, 1e-3, -1e-3]), np.eye(3), np.array([1e-3]),
                  np.array([0.2, -0.5, 1.0])),
    )


def other_sources():
    """A cuboid magnet and a coil whose axis lies in the plane of motion."""
    kinds = ("cuboid", "circle")
    return kinds, (
        mf.Source(np.array([1e-3, 4e-3, -2e-3]), np.eye(3), np.array([1e-3, 2e-3, 0.5e-3]),
                  np.array([1.0, 0.3, 0.2])),
        mf.Source(np.array([-6e-3, -2e-3, 0.0]), mf.axis_rotation([1.0, 0.2, 0.0]),
                  np.array([4e-3]), np.array([2.0])),
    )


def dipole_field(moment, position, points):
    """B of a point dipole [T], the textbook formula."""
    d = points - position
    r = np.linalg.norm(d, axis=-1, keepdims=True)
    return MU0 / (4 * np.pi) * (3 * d * np.sum(moment * d, -1, keepdims=True) / r**5
                                - moment / r**3)


UNIFORM = mf.uniform(lambda t: mf.rotating_field(t, 5e-3, 2.0, 0.3))


# --- loads ---------------------------------------------------------------------------------

@pytest.mark.parametrize("n_links", [2, 3, 5])
def test_uniform_field_exerts_torques_only(n_links):
    """Q = -dU/dq in a uniform field has no translational part, and its angular rows are the
    torques m_i x B mapped by the angle Jacobian (virtual work)."""
    chain, q, t = chain_of(n_links), state(n_links), 0.37
    force = generalized_force(chain, UNIFORM, t, n_links, q)
    c, phi = centres(chain, q)
    loads = link_loads(UNIFORM, t, n_links, c, phi)
    scale = float(jnp.max(jnp.abs(loads.torque_N_m))) / 1e-3  # torque / a link length
    assert float(jnp.max(jnp.abs(force[:2]))) < 1e-14 * scale
    assert float(jnp.max(jnp.abs(loads.force_N))) < 1e-14 * scale
    np.testing.assert_allclose(force[2:], chain.angle_jacobian.T @ loads.torque_N_m,
                               rtol=1e-13, atol=1e-13 * scale * 1e-3)


@pytest.mark.parametrize("field", ["uniform", "sources"])
def test_reversed_field_reverses_the_loads(field):
    n_links, t = 3, 0.2
    chain, q = chain_of(n_links), state(n_links, seed=1)
    if field == "uniform":
        forward, backward = UNIFORM, mf.uniform(lambda t: -UNIFORM(t, jnp.zeros((1, 2)))[0])
    else:
        kinds, srcs = sources()
        forward = mf.lab_field(kinds, srcs)
        backward = mf.lab_field(kinds, tuple(s._replace(strength=-s.strength) for s in srcs))
    q_forward = generalized_force(chain, forward, t, n_links, q)
    q_backward = generalized_force(chain, backward, t, n_links, q)
    np.testing.assert_allclose(q_backward, -q_forward, rtol=1e-12)


@pytest.mark.parametrize("n_links", [2, pytest.param(3, marks=pytest.mark.slow)])
def test_gradient_force_is_the_virtual_work_of_the_link_loads(n_links):
    """In the sources' non-uniform field, -dU/dq equals sum_i J_ci^T grad(m_i . B)(c_i) +
    J_phi^T (m_i x B): the forces at the centres and the torques, computed from B and its
    Jacobian alone; its (x, y) rows are the sum of the forces."""
    chain, q, t = chain_of(n_links), state(n_links, seed=2), 0.0
    field = mf.lab_field(*sources())
    force = generalized_force(chain, field, t, n_links, q)
    c, phi = centres(chain, q)
    loads = link_loads(field, t, n_links, c, phi)
    centre_jacobian = jax.jit(jax.jacfwd(lambda q: centres(chain, q)[0]))(q)  # (N, 2, n)
    virtual = (jnp.einsum("ikn,ik->n", centre_jacobian, loads.force_N)
               + jnp.concatenate([jnp.zeros(2), chain.angle_jacobian.T @ loads.torque_N_m]))
    np.testing.assert_allclose(force, virtual, rtol=1e-10)
    np.testing.assert_allclose(force[:2], jnp.sum(loads.force_N, axis=0), rtol=1e-10)
    assert float(jnp.linalg.norm(force[:2])) > 1e-3 * float(jnp.linalg.norm(loads.force_N))


def test_power_is_minus_the_rate_of_change_of_the_energy_in_a_static_field():
    n_links, t = 3, 0.0
    chain, q = chain_of(n_links), state(n_links, seed=3)
    qdot = jnp.asarray(np.random.default_rng(4).normal(size=n_links + 2)) * 1e-3
    u = energy(chain, mf.lab_field(*sources()), t, n_links)
    power, rate = jax.jit(lambda q, qdot: (
        magnetic.power_W(magnetic.generalized_force(u, q), qdot), jax.jvp(u, (q,), (qdot,))[1]))(
        q, qdot)
    assert float(power) == pytest.approx(-float(rate), rel=1e-12)


# --- magpylib-jax's fields -----------------------------------------------------------------

POINTS = np.array([[1.0e-3, 0.0, 0.0], [-2.0e-3, 3.0e-3, 0.0], [0.5e-3, -0.7e-3, 2.0e-3],
                   [7.0e-3, 4.0e-3, -1.0e-3]])


def test_dipole_kernel_is_the_analytic_dipole():
    moment, position = np.array([1e-4, 3e-4, -2e-4]), np.array([2e-3, -3e-3, 1e-3])
    source = mf.Source(position, np.eye(3), np.zeros(0), moment)
    np.testing.assert_allclose(mf.source_field("dipole", source, POINTS),
                               dipole_field(moment, position, POINTS), rtol=1e-13)


def test_sphere_is_exactly_a_dipole_outside():
    """A uniformly magnetised sphere's exterior field is that of its moment J V / mu0
    (checks the units of the polarization [T] and the diameter [m])."""
    diameter, polarization = 1e-3, np.array([0.2, -0.5, 1.0])
    moment = polarization * np.pi * diameter**3 / 6 / MU0
    source = mf.Source(np.zeros(3), np.eye(3), np.array([diameter]), polarization)
    np.testing.assert_allclose(mf.source_field("sphere", source, POINTS),
                               dipole_field(moment, np.zeros(3), POINTS), rtol=1e-12)


@pytest.mark.parametrize("kind", ["cuboid", "circle"])
def test_far_fields_are_those_of_the_moments(kind):
    """A cuboid magnet (moment J V / mu0) and a current loop (moment I pi R^2 along its
    axis), seen from afar, are dipoles: the relative difference falls as (size / r)^2."""
    axis = np.array([0.3, -0.4, 0.866])
    if kind == "cuboid":
        sides, polarization = np.array([1e-3, 2e-3, 0.5e-3]), np.array([1.0, 0.3, 0.2])
        source = mf.Source(np.zeros(3), np.eye(3), sides, polarization)
        moment, size = polarization * np.prod(sides) / MU0, 2e-3
    else:
        rotation = mf.axis_rotation(axis)
        source = mf.Source(np.zeros(3), rotation, np.array([2e-3]), np.array([1.5]))
        moment, size = 1.5 * np.pi * 1e-3**2 * rotation[:, 2], 2e-3
    direction = np.array([[0.6, 0.0, 0.8], [-0.36, 0.48, 0.8], [0.0, -1.0, 0.0]])
    errors = []
    for distance in (30 * size, 300 * size):
        points = distance * direction
        b = np.asarray(mf.source_field(kind, source, points))
        ref = dipole_field(moment, np.zeros(3), points)
        errors.append(np.max(np.linalg.norm(b - ref, axis=1) / np.linalg.norm(ref, axis=1)))
    assert errors[0] < 1e-2
    assert errors[0] / errors[1] == pytest.approx(100.0, rel=0.05)


def field_and_differences(field, point, step):
    """B at ``point`` (2,), its Jacobian by forward mode, and central differences of B at
    +-step along x and y, in one compiled program."""
    shifts = step * jnp.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])

    def run(point):
        jac = jax.jacfwd(lambda r: field(0.0, r[None])[0])(point)
        b = field(0.0, point[None] + shifts)
        return jac, jnp.stack([b[0] - b[1], b[2] - b[3]], axis=1) / (2 * step)

    return jax.jit(run)(point)


def test_loop_on_its_axis():
    """On a loop's axis B = mu0 I R^2 / (2 (R^2 + z^2)^(3/2)) along it; its gradient there is
    finite (magpylib-jax's own is NaN on the axis) and matches finite differences."""
    radius, current = 2e-3, 1.5
    axis = np.array([1.0, 0.0, 0.0])  # an in-plane axis: the loop stands across the plane
    source = mf.Source(np.array([-3e-3, 0.0, 0.0]), mf.axis_rotation(axis),
                       np.array([2 * radius]), np.array([current]))
    field = mf.lab_field(("circle",), (source,))
    on_axis = jnp.array([[0.0, 0.0], [2e-3, 0.0]])
    z = on_axis[:, 0] + 3e-3
    expected = MU0 * current * radius**2 / (2 * (radius**2 + z**2) ** 1.5)
    b = jax.jit(field)(0.0, on_axis)
    np.testing.assert_allclose(b[:, 0], expected, rtol=1e-8)
    assert float(jnp.max(jnp.abs(b[:, 1]))) < 1e-8 * float(expected[0])
    jac, fd = field_and_differences(field, on_axis[0], 1e-7)
    assert bool(jnp.all(jnp.isfinite(jac)))
    np.testing.assert_allclose(jac, fd, rtol=1e-5, atol=1e-6 * float(jnp.max(jnp.abs(jac))))


@pytest.mark.parametrize("kind", ["dipole", "sphere", "cuboid", "circle"])
def test_field_gradient_matches_finite_differences(kind):
    kinds, srcs = (a + b for a, b in zip(sources(), other_sources()))
    field = mf.lab_field((kind,), (srcs[kinds.index(kind)],))
    jac, fd = field_and_differences(field, jnp.array([0.3e-3, -0.2e-3]), 1e-8)
    np.testing.assert_allclose(jac, fd, rtol=1e-6, atol=1e-7 * float(jnp.max(jnp.abs(jac))))


def test_axis_rotation_takes_z_to_the_axis():
    for axis in ([1.0, 0.0, 0.0], [0.3, -0.4, 0.866], [0.0, 0.0, -1.0], [0.0, 0.0, 2.0]):
        rotation = mf.axis_rotation(axis)
        np.testing.assert_allclose(rotation @ [0.0, 0.0, 1.0], np.array(axis) /
                                   np.linalg.norm(axis), atol=1e-15)
        np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-15)
        assert np.linalg.det(rotation) == pytest.approx(1.0)


# --- uniform waveforms ---------------------------------------------------------------------

@pytest.mark.parametrize("timing", mf.TIMINGS)
def test_oscillation_keeps_its_magnitude_and_swings_between_the_two_directions(timing):
    period, fraction, b0, start, end = 2.0, 0.75, 4e-3, 0.2, 1.1
    t = jnp.linspace(0.0, 3 * period, 601)
    b = jax.vmap(lambda t: mf.oscillating_field(t, b0, start, end, period, fraction, timing))(t)
    np.testing.assert_allclose(jnp.linalg.norm(b, axis=1), b0, rtol=1e-14)
    psi = jnp.arctan2(b[:, 1], b[:, 0])
    assert float(jnp.min(psi)) >= start - 1e-12 and float(jnp.max(psi)) <= end + 1e-12
    at = {p: float(mf.swing(p * period + 2 * period, period, fraction, timing))
          for p in (0.0, 0.5 * fraction, 0.999 * fraction, fraction, 0.999)}
    if timing == "square":
        assert at == {0.0: 1.0, 0.5 * fraction: 1.0, 0.999 * fraction: 1.0, fraction: 0.0,
                      0.999: 0.0}
    else:
        assert at[0.0] == pytest.approx(0.0, abs=1e-12)
        assert at[fraction] == pytest.approx(1.0)
        assert at[0.5 * fraction] == pytest.approx(0.5)


def test_smooth_swing_is_continuously_differentiable():
    """At the turning points the smooth swing's rate vanishes from both sides, the linear
    swing's rates are 1 / (d T) and -1 / ((1 - d) T)."""
    period, fraction = 2.0, 0.75

    def rate(t, timing):
        return float(jax.grad(lambda t: mf.swing(t, period, fraction, timing))(t))

    for corner in (period, fraction * period):
        for side in (-1e-6, 1e-6):
            assert abs(rate(corner + side, "smooth")) < 1e-9
    assert rate(0.1, "linear") == pytest.approx(1.0 / (fraction * period))
    assert rate(1.8, "linear") == pytest.approx(-1.0 / ((1 - fraction) * period))


def test_rotating_field_turns_at_its_frequency():
    frequency = 3.0
    t = jnp.linspace(0.0, 1.0, 257)
    b = jax.vmap(lambda t: mf.rotating_field(t, 2e-3, frequency, 0.4))(t)
    angle = np.unwrap(np.arctan2(b[:, 1], b[:, 0]))
    np.testing.assert_allclose(np.diff(angle) / np.diff(t), 2 * np.pi * frequency, rtol=1e-10)
    assert angle[0] == pytest.approx(0.4)


def test_fourier_field_is_its_series():
    period = 1.5
    mean, cos, sin = np.array([1e-3, -2e-3]), np.array([[1e-3, 0.0], [0.0, 5e-4]]), np.array(
        [[0.0, 2e-3], [-1e-3, 0.0]])
    for t in (0.0, 0.3, 1.1):
        w = 2 * np.pi / period
        expected = (mean + cos[0] * np.cos(w * t) + sin[0] * np.sin(w * t)
                    + cos[1] * np.cos(2 * w * t) + sin[1] * np.sin(2 * w * t))
        np.testing.assert_allclose(mf.fourier_field(t, period, mean, cos, sin), expected,
                                   rtol=1e-14)
