"""The assembled M(q) and c(q, qdot) against two independent derivations: automatic
derivatives of the kinetic energy, and the paper's eqs. 17-21 typed in literally."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from benchmarks.numpy_model import NumpyScallop
from scallop.model.dynamics import kinetic_energy, mass_matrix, velocity_terms
from scallop.model.geometry import Links
from scallop.params import Geometry, RunParams

# Unequal links, so that terms that cancel for a symmetric scallop are exercised too.
GEOMETRY = Geometry(length_1_m=0.8e-3, length_2_m=1.1e-3, thickness_1_m=0.1e-3,
                    thickness_2_m=0.12e-3, mass_1_kg=61.76e-9, mass_2_kg=90e-9)
LINKS = Links.from_params(GEOMETRY)


def kinetic_energy_of_plates(q, qdot):
    """The kinetic energy of docs/physics.md, from the plates' point velocities, not from M."""
    total = 0.0
    for i, side in enumerate((1.0, -1.0)):
        m, L = LINKS.mass_kg[i], LINKS.length_m[i]
        phi, rate = q[2] + side * q[3] / 2, qdot[2] + side * qdot[3] / 2
        total += m / 2 * (qdot[0] ** 2 + qdot[1] ** 2
                          + L * rate * (-qdot[0] * jnp.sin(phi) + qdot[1] * jnp.cos(phi))
                          + L**2 * rate**2 / 3)
    return total


def random_states(count=20, seed=0):
    rng = np.random.default_rng(seed)
    q = rng.uniform([-1e-3, -1e-3, -np.pi, 0.1], [1e-3, 1e-3, np.pi, 6.0], size=(count, 4))
    qdot = rng.normal(size=(count, 4)) * np.array([1e-4, 1e-4, 0.5, 0.5])
    return [(jnp.asarray(a), jnp.asarray(b)) for a, b in zip(q, qdot)]


@pytest.mark.parametrize("q, qdot", random_states())
def test_mass_matrix_is_hessian_of_kinetic_energy(q, qdot):
    hessian = jax.hessian(kinetic_energy_of_plates, argnums=1)(q, qdot)
    np.testing.assert_allclose(mass_matrix(LINKS, q), hessian, rtol=1e-12, atol=1e-24)
    assert np.all(np.linalg.eigvalsh(np.asarray(mass_matrix(LINKS, q))) > 0)


@pytest.mark.parametrize("q, qdot", random_states())
def test_velocity_terms_are_euler_lagrange_of_kinetic_energy(q, qdot):
    # c = d/dt(dT/dqdot) - dT/dq with qddot = 0, i.e. (d2T/dqdot dq) qdot - dT/dq.
    mixed = jax.jacfwd(jax.grad(kinetic_energy_of_plates, argnums=1), argnums=0)(q, qdot)
    expected = mixed @ qdot - jax.grad(kinetic_energy_of_plates, argnums=0)(q, qdot)
    scale = float(jnp.max(jnp.abs(expected)))
    np.testing.assert_allclose(velocity_terms(LINKS, q, qdot), expected, rtol=0, atol=1e-12 * scale)


@pytest.mark.parametrize("q, qdot", random_states(seed=1))
def test_against_paper_equations_typed_literally(q, qdot):
    paper = NumpyScallop(RunParams(geometry=GEOMETRY))
    np.testing.assert_allclose(mass_matrix(LINKS, q), paper.mass_matrix(np.asarray(q)), rtol=1e-12)
    expected = paper.velocity_terms(np.asarray(q), np.asarray(qdot))
    scale = np.max(np.abs(expected))
    np.testing.assert_allclose(velocity_terms(LINKS, q, qdot), expected, rtol=0, atol=1e-12 * scale)


@pytest.mark.parametrize("q, qdot", random_states(seed=2))
def test_kinetic_energy_matches(q, qdot):
    np.testing.assert_allclose(kinetic_energy(LINKS, q, qdot), kinetic_energy_of_plates(q, qdot),
                               rtol=1e-12)
