"""Fluid loads: agreement with the independent NumPy implementation, dissipation as the power
of the loads, the Carreau limits, and quadrature convergence of the loads themselves."""

import jax.numpy as jnp
import numpy as np
import pytest

from benchmarks.numpy_model import NumpyScallop
from scallop.model.fluid import Medium, Quadrature, carreau_factor, generalized_force, link_loads
from scallop.model.geometry import Links, link_rates
from scallop.params import Fluid, Geometry, RunParams

GEOMETRY = Geometry(length_2_m=1.0e-3, thickness_2_m=0.15e-3)
LINKS = Links.from_params(GEOMETRY)
STATE = (jnp.array([1e-4, -2e-4, 0.4, 1.1]), jnp.array([3e-4, -1e-4, 0.3, -0.8]))


@pytest.mark.parametrize("fluid", [Fluid(), Fluid(n=1.0), Fluid(n=0.2, mu_inf_Pa_s=0.05)])
def test_generalized_force_matches_numpy_reference(fluid):
    params = RunParams(geometry=GEOMETRY, fluid=fluid)
    loads = link_loads(Medium.from_params(fluid), LINKS, Quadrature.gauss_legendre(16), *STATE)
    reference = NumpyScallop(params).fluid_force(*(np.asarray(a) for a in STATE))
    np.testing.assert_allclose(generalized_force(loads), reference, rtol=1e-12)


def test_dissipation_is_minus_the_power_of_the_loads():
    q, qdot = STATE
    loads = link_loads(Medium.from_params(Fluid()), LINKS, Quadrature.gauss_legendre(16), q, qdot)
    power = jnp.sum(loads.force_N @ qdot[:2]) + loads.torque_N_m @ link_rates(qdot)
    assert float(loads.dissipation_W) > 0
    np.testing.assert_allclose(-power, loads.dissipation_W, rtol=1e-12)
    # ... and equals minus the generalised force times the generalised velocity.
    np.testing.assert_allclose(-generalized_force(loads) @ qdot, loads.dissipation_W, rtol=1e-12)


def test_carreau_limits():
    u_par, u_perp = jnp.array([[1e-4], [2e-4]]), jnp.linspace(-1e-3, 1e-3, 11)[None, :].repeat(2, 0)
    newtonian = carreau_factor(Medium.from_params(Fluid(n=1.0)), LINKS, u_par, u_perp)
    np.testing.assert_array_equal(newtonian, 1.0)
    no_relaxation = carreau_factor(Medium.from_params(Fluid(lambda_s=0.0)), LINKS, u_par, u_perp)
    np.testing.assert_array_equal(no_relaxation, 1.0)
    thinning = carreau_factor(Medium.from_params(Fluid()), LINKS, u_par, u_perp)
    assert np.all(thinning < 1.0) and np.all(thinning > 0.0)
    # mu_inf sets the floor: R >= mu_inf / mu0 at any speed.
    floor = Fluid(mu_inf_Pa_s=0.1)
    fast = carreau_factor(Medium.from_params(floor), LINKS, 1e3 * u_par, 1e3 * u_perp)
    assert np.all(fast >= 0.1 / 0.377) and np.all(fast < 0.3)


def test_rest_has_no_load_and_unit_factor():
    loads = link_loads(Medium.from_params(Fluid()), LINKS, Quadrature.gauss_legendre(16),
                       STATE[0], jnp.zeros(4))
    np.testing.assert_array_equal(loads.force_N, 0.0)
    np.testing.assert_array_equal(loads.carreau_factor, 1.0)


def test_loads_converge_with_quadrature_nodes():
    medium = Medium.from_params(Fluid(n=0.2))
    forces = {k: np.asarray(generalized_force(
                  link_loads(medium, LINKS, Quadrature.gauss_legendre(k), *STATE)))
              for k in (2, 4, 8, 16, 64)}
    scale = np.max(np.abs(forces[64]))
    errors = [np.max(np.abs(forces[k] - forces[64])) / scale for k in (2, 4, 8, 16)]
    assert errors[0] > errors[1] > errors[2] > errors[3]
    assert errors[3] < 1e-8
