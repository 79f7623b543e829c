"""The chain's M(q) and c(q, qdot) against independent derivations: for two links the paper's
eqs. 17-21 typed in literally (tests/reference/numpy_model.py) and the plates' kinetic energy; for
any N, automatic derivatives of the kinetic energy integrated from the velocities of points
along the links, placed by walking the chain joint by joint."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from scallop.model.chain import Chain, kinetic_energy, link_poses, mass_matrix, velocity_terms
from scallop.model.system import build
from scallop.params import Geometry, RunParams
from tests.reference.numpy_model import NumpyScallop
from tests.support.chains import random_states, walked_points

# Unequal links, so that terms that cancel for a symmetric scallop are exercised too.
GEOMETRY = Geometry(length_1_m=0.8e-3, length_2_m=1.1e-3, thickness_1_m=0.1e-3,
                    thickness_2_m=0.12e-3, mass_1_kg=61.76e-9, mass_2_kg=90e-9)
CHAIN = build(RunParams(geometry=GEOMETRY)).chain


def kinetic_energy_of_plates(q, qdot):
    """The kinetic energy of docs/physics.md, from the plates' point velocities, not from M."""
    total = 0.0
    for i, side in enumerate((1.0, -1.0)):
        m, L = CHAIN.mass_kg[i], CHAIN.length_m[i]
        phi, rate = q[2] + side * q[3] / 2, qdot[2] + side * qdot[3] / 2
        total += m / 2 * (qdot[0] ** 2 + qdot[1] ** 2
                          + L * rate * (-qdot[0] * jnp.sin(phi) + qdot[1] * jnp.cos(phi))
                          + L**2 * rate**2 / 3)
    return total




@pytest.mark.parametrize("q, qdot", random_states())
def test_mass_matrix_is_hessian_of_kinetic_energy(q, qdot):
    hessian = jax.hessian(kinetic_energy_of_plates, argnums=1)(q, qdot)
    np.testing.assert_allclose(mass_matrix(CHAIN, q), hessian, rtol=1e-12, atol=1e-24)
    assert np.all(np.linalg.eigvalsh(np.asarray(mass_matrix(CHAIN, q))) > 0)


@pytest.mark.parametrize("q, qdot", random_states())
def test_velocity_terms_are_euler_lagrange_of_kinetic_energy(q, qdot):
    # c = d/dt(dT/dqdot) - dT/dq with qddot = 0, i.e. (d2T/dqdot dq) qdot - dT/dq.
    mixed = jax.jacfwd(jax.grad(kinetic_energy_of_plates, argnums=1), argnums=0)(q, qdot)
    expected = mixed @ qdot - jax.grad(kinetic_energy_of_plates, argnums=0)(q, qdot)
    scale = float(jnp.max(jnp.abs(expected)))
    np.testing.assert_allclose(velocity_terms(CHAIN, q, qdot), expected, rtol=0, atol=1e-12 * scale)


@pytest.mark.parametrize("q, qdot", random_states(seed=1))
def test_against_paper_equations_typed_literally(q, qdot):
    paper = NumpyScallop(RunParams(geometry=GEOMETRY))
    np.testing.assert_allclose(mass_matrix(CHAIN, q), paper.mass_matrix(np.asarray(q)), rtol=1e-12)
    expected = paper.velocity_terms(np.asarray(q), np.asarray(qdot))
    scale = np.max(np.abs(expected))
    np.testing.assert_allclose(velocity_terms(CHAIN, q, qdot), expected, rtol=0, atol=1e-12 * scale)


@pytest.mark.parametrize("q, qdot", random_states(seed=2))
def test_kinetic_energy_matches(q, qdot):
    np.testing.assert_allclose(kinetic_energy(CHAIN, q, qdot), kinetic_energy_of_plates(q, qdot),
                               rtol=1e-12)


# --- any number of links -------------------------------------------------------------------





def kinetic_energy_of_points(q, qdot, lengths, masses):
    # Uniform rods: T = sum_i m_i / 2 * mean over the link of |v|^2, exact with 3 Gauss nodes
    # because |v(s)|^2 is quadratic in s.
    x, w = np.polynomial.legendre.leggauss(3)
    s, w = jnp.asarray((x + 1) / 2), jnp.asarray(w / 2)
    velocities = jax.jvp(lambda qq: walked_points(qq, lengths, s), (q,), (qdot,))[1]
    return sum(m / 2 * jnp.sum(w * jnp.sum(v**2, axis=0)) for m, v in zip(masses, velocities))


@pytest.mark.slow
@pytest.mark.parametrize("n_links", [3, 4, 5])
def test_chain_inertia_from_the_points_for_any_n(n_links):
    rng = np.random.default_rng(n_links)
    lengths = rng.uniform(0.5, 1.5, n_links)
    masses = rng.uniform(0.5, 2.0, n_links)
    chain = Chain.build(lengths, 0.05 * lengths, masses, np.ones(n_links))
    for q, qdot in random_states(5, seed=n_links, n_links=n_links):
        energy = lambda q, v: kinetic_energy_of_points(q, v, lengths, masses)  # noqa: E731
        hessian = jax.hessian(energy, argnums=1)(q, qdot)
        np.testing.assert_allclose(mass_matrix(chain, q), hessian, rtol=1e-12, atol=1e-14)
        mixed = jax.jacfwd(jax.grad(energy, argnums=1), argnums=0)(q, qdot)
        expected = mixed @ qdot - jax.grad(energy, argnums=0)(q, qdot)
        scale = float(jnp.max(jnp.abs(expected)))
        np.testing.assert_allclose(velocity_terms(chain, q, qdot), expected, rtol=0,
                                   atol=1e-12 * scale)
        # The chain's link poses are the walked ones.
        poses = link_poses(chain, q)
        ends = walked_points(q, lengths, jnp.array([0.0, 1.0]))
        for i, pts in enumerate(ends):
            np.testing.assert_allclose(poses.base_m[i], pts[:, 0], atol=1e-14)
            np.testing.assert_allclose(poses.tip_m[i], pts[:, 1], atol=1e-14)
