"""The non-local hydrodynamic model (``kind: stokeslets``): one straight link against
slender-body theory and the exact prolate spheroid, beside a wall against Katz, Blake &
Paveri-Fontana and the wall's first reflection, the loads' invariants on a chain (a symmetric
positive resistance, the dissipation the loads' power, frame indifference, linearity), the
generalised Newtonian approximation where it is exact, and the parameters' refusals."""

import math

import jax.numpy as jnp
import numpy as np
import pytest

from scallop import hydrodynamics
from scallop.core.errors import ParameterError
from scallop.hydrodynamics.stokeslets import resistance_matrix
from scallop.model.motion import fluid_loads
from scallop.model.system import build, spec_of
from scallop.params import RunParams
from scallop.scenarios import scenario_params
from scallop.simulation.backend import check
from tests.reference import slender
from tests.support.stokeslets import logarithms, straight_link

#: Far-wall first reflection: Lambda(h) = Lambda(inf) - kappa l / h (docs/actuation.md).
KAPPA = (3.0 / 8.0, 3.0 / 4.0)


@pytest.mark.parametrize("aspect", [20.0, 100.0, 1000.0])
def test_a_straight_link_is_slender_body_theorys_spheroid(aspect):
    """Johnson's logarithms ln(L/a) -+ 1/2 (and ln(L/a) - 1/2 turning) to within a / L, the
    regularisation's own scale; the exact spheroid is Johnson's to O((a/L)^2 ln)."""
    ours = logarithms(straight_link(aspect, panels=128))
    johnson = logarithms(slender.johnson_drag(1.0, 1.0 / aspect))
    exact = logarithms(slender.spheroid_drag(1.0, 1.0 / aspect))
    assert np.abs(ours - johnson).max() < 1.0 / aspect
    assert np.abs(exact - johnson).max() < 4.0 / aspect**2 * math.log(aspect)


@pytest.mark.slow
def test_a_straight_links_drag_converges_with_the_panels():
    """The turning link (the one whose velocity varies along it) at L/a = 100: the change per
    doubling of the panels falls, thirtyfold from 16 to 256 panels, to 1e-4 of the torque; a
    uniform or linear density moves a spheroid's regularised line uniformly or linearly to
    within the regularisation's end effects, so modes beyond two change 1e-5."""
    drags = [straight_link(100.0, panels) for panels in (16, 32, 64, 128, 256)]
    changes = np.abs(np.diff([d[2] for d in drags]))
    assert np.all(np.diff(changes) < 0) and changes[-1] < changes[0] / 20
    assert changes[-1] < 2e-4 * drags[-1][2]
    np.testing.assert_allclose(straight_link(100.0, 64, 2), straight_link(100.0, 64, 8),
                               rtol=2e-5)


def test_the_drag_ratio_across_over_along_tends_to_two():
    aspects = [10.0, 1e2, 1e3, 1e4, 1e6]
    ratios = [d[1] / d[0] for d in (straight_link(a) for a in aspects)]
    assert np.all(np.diff(ratios) > 0) and ratios[-1] < 2.0
    for aspect, ratio in zip(aspects[1:], ratios[1:]):  # Johnson's, to the logarithms' a / L
        log = math.log(aspect)
        assert abs(ratio - 2 * (log - 0.5) / (log + 0.5)) < 1.0 / aspect + 1e-5
    assert ratios[-1] > 1.85


@pytest.mark.parametrize("gap", [10.0, 30.0])
def test_close_to_a_wall_a_link_has_katz_blake_and_paveri_fontanas_drag(gap):
    """L/a = 10^4 at h = 10 a and 30 a from the wall (h/L = 1e-3, 3e-3): a << h << L, where
    their coefficients hold to O((a/h)^2) and O(h/L)."""
    aspect = 1e4
    along, across, _ = straight_link(aspect, modes=6, height=gap / aspect)
    kbp_along, kbp_across = slender.close_wall_drag(1.0, 1.0 / aspect, gap / aspect)
    np.testing.assert_allclose([along / kbp_along, across / kbp_across], 1.0, atol=3e-3)
    assert abs(across / along - 2.0) < 3e-3


def test_far_from_a_wall_a_link_feels_its_first_reflection():
    """(Lambda(inf) - Lambda(h)) h / l -> kappa = 3/8 along, 3/4 across, with an error that
    falls with l / h."""
    free = logarithms(straight_link(100.0))[:2]
    errors = []
    for distance in (3.0, 10.0, 30.0):
        walled = logarithms(straight_link(100.0, height=distance))[:2]
        kappa = (free - walled) * distance / 0.5
        errors.append(np.abs(kappa - KAPPA).max())
    assert errors[0] < 1e-2 and errors[1] < errors[0] / 2 and errors[2] < errors[1] / 2
    np.testing.assert_allclose(straight_link(100.0, height=1e6), straight_link(100.0),
                               rtol=1e-6)


# --- on a chain, through the model --------------------------------------------------------

PURCELL = {"fluid.b_par_Pa_s": None, "fluid.b_perp_Pa_s": None,
           "hydrodynamics.kind": "stokeslets", "hydrodynamics.panels_per_link": 16,
           "hydrodynamics.modes_per_link": 4}
Q = jnp.array([1e-4, -2e-4, 0.4, 2.0, 2.6])
QDOT = jnp.array([3e-4, -1e-4, 0.3, -0.8, 0.5])


def purcell(**more):
    return scenario_params("purcell_square", {**PURCELL, **more})


def loads(params, q=Q, qdot=QDOT):
    return fluid_loads(spec_of(params), build(params), q, qdot)


def resistance(params, q=Q):
    """The generalised resistance K(q): Q_fluid = -K qdot, column by column."""
    return -np.stack([np.asarray(loads(params, q, e).generalized_N)
                      for e in np.eye(q.shape[0])], axis=1)


@pytest.mark.parametrize("wall", [None, 3e-4])
def test_the_resistance_is_symmetric_positive_and_dissipates_the_loads_power(wall):
    params = purcell(**{"fluid.wall_distance_m": wall})
    matrix = resistance(params)
    np.testing.assert_allclose(matrix, matrix.T, rtol=0, atol=1e-12 * np.abs(matrix).max())
    assert np.linalg.eigvalsh(matrix).min() > 0
    result = loads(params)
    np.testing.assert_allclose(float(result.dissipation_W), float(QDOT @ matrix @ QDOT),
                               rtol=1e-12)
    np.testing.assert_allclose(float(-result.generalized_N @ QDOT), float(result.dissipation_W),
                               rtol=1e-12)


def test_the_loads_are_frame_indifferent():
    """The chain moved and turned as a whole: the same forces turned with it, the same
    torques about the same (moved) points."""
    params = purcell()
    turn = 0.9
    c, s = math.cos(turn), math.sin(turn)
    rotation = np.array([[c, -s], [s, c]])
    moved = Q.at[:2].set(jnp.asarray(rotation @ np.asarray(Q[:2]) + [2e-3, -1e-3]))
    moved = moved.at[2].add(turn)
    qdot = QDOT.at[:2].set(jnp.asarray(rotation @ np.asarray(QDOT[:2])))
    here, there = loads(params), loads(params, moved, qdot)
    np.testing.assert_allclose(np.asarray(there.force_N), np.asarray(here.force_N) @ rotation.T,
                               rtol=0, atol=1e-12 * np.abs(here.force_N).max())
    np.testing.assert_allclose(there.torque_N_m, here.torque_N_m, rtol=1e-10)


def test_newtonian_loads_are_linear_in_the_rates_and_the_kind_says_so():
    params = purcell()
    assert spec_of(params).fluid.LINEAR
    np.testing.assert_allclose(loads(params, qdot=-2.5 * QDOT).generalized_N,
                               -2.5 * np.asarray(loads(params).generalized_N), rtol=1e-12)


def test_a_uniform_viscosity_ratio_scales_the_newtonian_loads():
    """A straight chain translating: every panel moves alike, so the Carreau ratio R is the
    same at every panel and the loads are R times the Newtonian ones, with the local model's
    R at that speed."""
    straight = jnp.array([0.0, 0.0, 0.0, math.pi, math.pi])
    sliding = jnp.array([2e-4, 1e-4, 0.0, 0.0, 0.0])
    carreau = {"fluid.law": "carreau", "fluid.n": 0.4, "fluid.lambda_s": 0.5}
    ours = loads(purcell(**carreau), straight, sliding)
    newtonian = loads(purcell(), straight, sliding)
    local = loads(scenario_params("purcell_square", {
        "fluid.b_par_Pa_s": None, "fluid.b_perp_Pa_s": None, **carreau}), straight, sliding)
    ratio = float(local.viscosity_ratio[0, 0])
    assert 0.2 < ratio < 0.95
    np.testing.assert_allclose(ours.viscosity_ratio, ratio, rtol=1e-12)
    np.testing.assert_allclose(ours.generalized_N, ratio * np.asarray(newtonian.generalized_N),
                               rtol=1e-10, atol=1e-22)
    assert not spec_of(purcell(**carreau)).fluid.LINEAR


def test_frozen_ratios_make_the_carreau_loads_linear():
    params = purcell(**{"fluid.law": "carreau", "fluid.n": 0.4, "fluid.lambda_s": 0.5})
    frozen = loads(params).frozen
    spec, system = spec_of(params), build(params)
    from scallop.model.fluid import chain_loads

    def at(qdot):
        return chain_loads(spec.fluid, system.fluid, system.chain, Q, qdot, jnp.zeros(0),
                           frozen).generalized_N

    np.testing.assert_allclose(at(3 * QDOT), 3 * np.asarray(at(QDOT)), rtol=1e-12)
    np.testing.assert_allclose(at(QDOT), loads(params).generalized_N, rtol=1e-12)


def test_a_plates_loads_are_linear_in_its_drag_width():
    """The paper's plates: the force per area times the width times the sheet's wave number,
    the same for both plates, so the non-local loads scale with it exactly."""
    base = RunParams().with_overrides({"hydrodynamics.kind": "stokeslets",
                                       "hydrodynamics.panels_per_link": 16,
                                       "fluid.n": 1.0})
    q, qdot = jnp.array([0.0, 0.0, 0.5, 0.8]), jnp.array([1e-5, 2e-5, 0.1, -0.3])
    one = loads(base, q, qdot).generalized_N
    two = loads(base.with_overrides({"geometry.wave_number_per_m": 2.0}), q, qdot).generalized_N
    np.testing.assert_allclose(two, 2 * np.asarray(one), rtol=1e-12)


def test_without_the_flow_between_links_each_link_has_its_own_resistance():
    """``interactions: self``: the links' resistance is block-diagonal, each block that of
    the link computed alone, where it is; with the flow between links it is not."""
    import jax

    from scallop.model.fluid import link_motion

    system = build(purcell())
    motion = link_motion(system.chain, Q, QDOT)
    viscosity = jnp.ones((3, 16))
    apart = np.asarray(resistance_matrix(system.fluid, motion, viscosity, 4, False, False))
    coupled = np.asarray(resistance_matrix(system.fluid, motion, viscosity, 4, False))
    for i in range(3):
        one = jax.tree.map(lambda a, i=i: a[i:i + 1] if np.ndim(a) and a.shape[0] == 3 else a,
                           system.fluid)
        alone = resistance_matrix(one, jax.tree.map(lambda a, i=i: a[i:i + 1], motion),
                                  viscosity[:1], 4, False)
        block = apart[3 * i:3 * i + 3]
        np.testing.assert_allclose(block[:, 3 * i:3 * i + 3], alone, rtol=1e-12)
        np.testing.assert_array_equal(np.delete(block, np.s_[3 * i:3 * i + 3], axis=1), 0.0)
    assert np.abs(coupled - apart).max() > 1e-2 * np.abs(apart).max()


def test_the_traced_form_names_the_law_the_modes_and_the_wall():
    params = purcell(**{"hydrodynamics.modes_per_link": 5, "fluid.wall_distance_m": 1e-4})
    name = spec_of(params).hydrodynamics
    assert name == "stokeslets:newtonian:5:wall"
    kind = hydrodynamics.traced(name)
    assert (kind.MODES, kind.WALL, kind.LAW, kind.LINEAR) == (5, True, "newtonian", True)
    assert not hydrodynamics.traced("stokeslets:newtonian:5").WALL
    alone = purcell(**{"hydrodynamics.interactions": "self"})
    assert spec_of(alone).hydrodynamics == "stokeslets:newtonian:4:self"
    assert not spec_of(alone).fluid.BETWEEN and spec_of(params).fluid.BETWEEN
    assert params.solver.quadrature_nodes == 16  # the kind's panels are the run's nodes


@pytest.mark.parametrize("overrides,key", [
    ({"fluid.b_par_Pa_s": 1e-3, "fluid.b_perp_Pa_s": 2e-3}, "fluid.b_par_Pa_s"),
    ({"solver.quadrature_nodes": 8}, "solver.quadrature_nodes"),
    ({"hydrodynamics.modes_per_link": 20}, "hydrodynamics.modes_per_link"),
    ({"hydrodynamics.regularisation_per_radius": 0.0},
     "hydrodynamics.regularisation_per_radius"),
])
def test_what_the_kind_cannot_take_is_refused_naming_the_key(overrides, key):
    with pytest.raises(ParameterError) as err:
        scenario_params("purcell_square", {**PURCELL, **overrides})
    assert err.value.name == key and "\n" not in str(err.value)


def test_the_native_backend_is_refused_before_any_work():
    with pytest.raises(ParameterError) as err:
        check(purcell(**{"solver.backend": "native"}))
    assert err.value.name == "solver.backend" and "JAX backend only" in str(err.value)
    assert check(purcell()) == "jax"
