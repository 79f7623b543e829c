"""The Lie-bracket rank test for chains of any length: the machinery on a system whose rank
is known (a linear system, whose brackets are the Kalman directions), and the chain's fields:
state dimension 2 (N + 2), one input per joint, each [0; M^-1 e_alpha_j]."""

import jax.numpy as jnp
import numpy as np
import pytest

from scallop.analysis.accessibility import bracket_vectors, control_fields, rank_report
from scallop.analysis.lie import bracket_values, hall_basis, taylor_coefficients, word_name
from scallop.model.chain import mass_matrix
from scallop.model.system import build
from tests.support.chains import chain_params


def linear_fields(z, a, b):
    """f0 = A z and one constant input field f1 = b."""
    return jnp.stack([a @ z, b])


def test_rank_of_a_linear_system_is_its_kalman_rank():
    # x4 is driven by nothing and drives nothing: the controllable subspace has dimension 3.
    a = np.array([[0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [-2.0, -3.0, -1.0, 0.0],
                  [0.0, 0.0, 0.0, 0.5]])
    b = np.array([0.0, 0.0, 1.0, 0.0])
    words = hall_basis(2, 5)
    z = np.array([0.3, -0.2, 0.1, 0.7])
    vectors = bracket_values(taylor_coefficients(linear_fields, jnp.asarray(z), 4,
                                                 jnp.asarray(a), jnp.asarray(b)), words)
    # Without the drift itself the brackets are +-A^k b: the Kalman directions.
    ideal = [j for j, w in enumerate(words) if w != 0]
    report = rank_report(vectors[:, ideal], [word_name(words[j]) for j in ideal])
    kalman = np.linalg.matrix_rank(np.column_stack([np.linalg.matrix_power(a, k) @ b
                                                    for k in range(4)]))
    assert kalman == 3 and report.rank == 3 and report.dimension == 4
    np.testing.assert_allclose(np.abs(report.missing[0]), [0, 0, 0, 1], atol=1e-12)
    # The drift adds the uncontrollable direction wherever x4 != 0.
    assert rank_report(vectors, [word_name(w) for w in words]).rank == 4


@pytest.mark.slow
def test_three_link_fields_and_rank():
    params = chain_params(3)
    fields = control_fields(params)
    assert len(fields) == 3  # the drift and one torque per joint
    state = np.array([1e-5, -2e-5, 0.3, 2.4, 3.9, 1e-5, 2e-5, 0.2, 0.5, -0.4])
    mass = np.asarray(mass_matrix(build(params).chain, jnp.asarray(state[:5])))
    for j, field in enumerate(fields[1:]):
        value = np.asarray(field(jnp.asarray(state)))
        np.testing.assert_array_equal(value[:5], 0.0)
        np.testing.assert_allclose(value[5:], np.linalg.solve(mass, np.eye(5)[3 + j]),
                                   rtol=1e-12)
    words = hall_basis(3, 3)
    vectors = bracket_vectors(params, words, state)
    assert vectors.shape == (10, len(words)) and np.all(np.isfinite(vectors))
    report = rank_report(vectors, [word_name(w) for w in words])
    assert report.dimension == 10
    # The inputs and their first brackets with the drift are independent directions.
    assert report.rank >= 4


@pytest.mark.slow
def test_the_workflow_table_ranks_a_three_link_chain_beside_the_two_link_cases():
    from scallop.analysis.accessibility import accessibility_table, chain_cases, default_cases

    chains = chain_cases()
    assert {(c.name, c.fluid) for c in chains} == {
        (n, f) for n in ("three_links_rest", "three_links_moving") for f in ("carreau",
                                                                              "newtonian")}
    two_links = [c for c in default_cases(moving=False) if c.name == "initial"][:1]
    table = accessibility_table(two_links + chains, depth=2)
    chain_rows = table[table["links"] == 3]
    assert len(chain_rows) == len(chains)  # the Hall basis only: the paper's set is two-link
    assert set(chain_rows["bracket_set"]) == {"hall-2"}
    assert set(table[table["links"] == 2]["bracket_set"]) == {"paper", "hall-2"}
    for row in chain_rows.itertuples():
        assert row.n_brackets == 6  # f0, f1, f2 and [f0,f1], [f0,f2], [f1,f2]
        assert row.dimension == 10 and len(row.singular_values) == 6  # 10 x 6 matrix
        # The two joint torques push in two independent directions; the drift adds a third
        # only when the chain moves (at rest it vanishes).
        assert row.rank_by_depth[0] == (2 if row.case == "three_links_rest" else 3)
        assert row.rank >= 4
        assert row.alpha_1_rad == row.alpha_2_rad == 0.75 * np.pi
    moving = chain_rows[chain_rows["case"] == "three_links_moving"]
    assert list(moving["alphadot_1_rad_per_s"]) == [0.3, 0.3]
