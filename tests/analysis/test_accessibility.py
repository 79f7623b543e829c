"""Lie brackets and the accessibility rank: the bracket machinery against systems with known
answers, the model's own fields against the identities every Lie algebra obeys, and the
dimensionless rank against the dimensional one."""

import math
from itertools import product

import jax
import jax.numpy as jnp
import numpy as np
import pandas as pd
import pytest

from scallop.analysis.accessibility import (
    FLUIDS,
    PAPER_SET,
    Case,
    accessibility_table,
    bracket_vectors,
    control_fields,
    default_cases,
    dimensionless_fields,
    moving_state,
    rank_report,
    scales,
)
from scallop.analysis.lie import (
    bracket_values,
    hall_basis,
    lie_bracket,
    taylor_coefficients,
    witt_dimension,
    word_field,
    word_length,
    word_name,
)
from scallop.cli import main
from scallop.model.chain import link_torque_forces, mass_matrix, velocity_terms
from scallop.model.motion import fluid_loads
from scallop.model.state import state_names
from scallop.model.system import build, spec_of
from scallop.params import ParameterError, RunParams
from tests.support.chains import local_spec

REST = np.array([0.0, 0.0, 0.523, 0.5618, 0.0, 0.0, 0.0, 0.0])  # the paper's initial state
CARREAU = RunParams()
NEWTONIAN = RunParams().with_overrides(FLUIDS["newtonian"])
HALL4 = hall_basis(3, 4)
NAMES4 = [word_name(w) for w in HALL4]


@pytest.fixture(scope="module")
def moving():
    """Mid-opening-stroke state of the asymmetric run (t = 5 s), SI."""
    return moving_state()


def jet_brackets(fields, words, z):
    """Brackets by the Taylor-coefficient path, for fields given as a stacking function."""
    order = max(word_length(w) for w in words) - 1
    return bracket_values(taylor_coefficients(fields, jnp.asarray(z), order), words)


# --- the Philip Hall basis -------------------------------------------------------------------

def test_hall_basis_counts_follow_witt():
    lengths = [word_length(w) for w in HALL4]
    assert [lengths.count(n) for n in (1, 2, 3, 4)] == [3, 3, 8, 18]
    for m, n in product((2, 3, 4), range(1, 6)):
        assert sum(word_length(w) == n for w in hall_basis(m, 5)) == witt_dimension(m, n)
    assert lengths == sorted(lengths)  # basis order: shorter words first


def _expand(word):
    """The word as a non-commutative polynomial {letters: coefficient}, [u, v] = uv - vu."""
    if isinstance(word, int):
        return {(word,): 1}
    u, v = _expand(word[0]), _expand(word[1])
    out = {}
    for (a, ca), (b, cb) in product(u.items(), v.items()):
        out[a + b] = out.get(a + b, 0) + ca * cb
        out[b + a] = out.get(b + a, 0) - ca * cb
    return out


@pytest.mark.parametrize("m, depth", [(2, 5), (3, 4)])
def test_hall_words_are_independent_in_the_free_lie_algebra(m, depth):
    # Independent and as many as Witt's dimension: a basis, and in particular all distinct.
    words = hall_basis(m, depth)
    assert len({word_name(w) for w in words}) == len(words)
    for n in range(1, depth + 1):
        polys = [_expand(w) for w in words if word_length(w) == n]
        monomials = sorted({k for p in polys for k in p})
        matrix = np.array([[p.get(k, 0) for k in monomials] for p in polys], dtype=float)
        assert np.linalg.matrix_rank(matrix) == len(polys) == witt_dimension(m, n)


def test_paper_set_is_made_of_hall_words():
    assert set(PAPER_SET) <= set(HALL4)
    assert [word_name(w) for w in PAPER_SET] == [
        "f1", "f2", "[f0,f1]", "[f0,f2]", "[f0,[f0,f1]]", "[f0,[f0,f2]]", "[f1,[f0,f1]]",
        "[f1,[f0,[f0,f1]]]"]


# --- brackets against known answers ----------------------------------------------------------

def _matrix_word(word, mats):
    """[f_A, f_B] = f_{BA - AB} for linear fields f_A(z) = A z, with [f, g] = Dg f - Df g."""
    if isinstance(word, int):
        return mats[word]
    a, b = _matrix_word(word[0], mats), _matrix_word(word[1], mats)
    return b @ a - a @ b


def test_brackets_of_linear_fields_are_matrix_commutators():
    rng = np.random.default_rng(3)
    mats = [rng.normal(size=(5, 5)) for _ in range(3)]
    z = rng.normal(size=5)
    fields = [(lambda a: lambda z: a @ z)(jnp.asarray(m)) for m in mats]
    f, g = fields[0], fields[1]
    np.testing.assert_allclose(lie_bracket(f, g)(z), (mats[1] @ mats[0] - mats[0] @ mats[1]) @ z,
                               rtol=1e-12)
    expected = np.stack([_matrix_word(w, mats) @ z for w in HALL4], axis=1)
    got = jet_brackets(lambda z: jnp.stack([a @ z for a in map(jnp.asarray, mats)]), HALL4, z)
    np.testing.assert_allclose(got, expected, rtol=1e-11, atol=1e-11 * np.abs(expected).max())
    deep = HALL4[-1]
    np.testing.assert_allclose(word_field(deep, fields)(z), expected[:, -1], rtol=1e-11)


def _unicycle(z):
    return jnp.stack([jnp.array([jnp.cos(z[2]), jnp.sin(z[2]), 0.0]), jnp.array([0.0, 0.0, 1.0])])


def _heisenberg(z):
    return jnp.stack([jnp.array([1.0, 0.0, -z[1] / 2]), jnp.array([0.0, 1.0, z[0] / 2])])


@pytest.mark.parametrize("stacked, expected_bracket", [
    (_unicycle, lambda z: np.array([np.sin(z[2]), -np.cos(z[2]), 0.0])),
    (_heisenberg, lambda z: np.array([0.0, 0.0, 1.0])),
])
def test_nonholonomic_systems_have_full_rank_with_their_first_bracket(stacked, expected_bracket):
    z = np.array([0.3, -0.7, 1.1])
    fields = [lambda z, i=i: stacked(z)[i] for i in range(2)]
    np.testing.assert_allclose(lie_bracket(*fields)(z), expected_bracket(z), atol=1e-15)
    words = hall_basis(2, 3)
    vectors = jet_brackets(stacked, words, z)
    np.testing.assert_allclose(vectors[:, 2], expected_bracket(z), atol=1e-15)
    report = rank_report(vectors, [word_name(w, ("f1", "f2")) for w in words])
    assert report.rank == 3 and report.spans
    assert report.spanning == ("f1", "f2", "[f1,f2]")
    assert rank_report(vectors[:, :2], ["f1", "f2"]).rank == 2  # no bracket, no third direction


def test_rank_report_reads_a_known_spectrum():
    vectors = np.diag([2.0, 1e-3, 1e-13])[:, [0, 0, 1, 2]]  # repeated column, then a tiny one
    report = rank_report(vectors, ["a", "a again", "b", "c"], rtol=1e-10)
    assert report.rank == 2 and report.dimension == 3 and not report.spans
    np.testing.assert_allclose(report.singular_values, [2.0 * math.sqrt(2), 1e-3, 1e-13])
    assert report.tolerance == pytest.approx(1e-10 * 2.0 * math.sqrt(2))
    assert report.gap == pytest.approx(1e10)
    assert report.spanning == ("a", "b")
    np.testing.assert_allclose(report.missing, [[0.0, 0.0, 1.0]], atol=1e-15)
    with pytest.raises(ParameterError, match="rtol"):
        rank_report(vectors, ["a", "a again", "b", "c"], rtol=0.0)


def test_spanning_skips_columns_that_add_no_direction():
    e = np.eye(3)
    vectors = np.column_stack([e[0], 2 * e[0] + 1e-13 * e[1], 10 * e[0] + e[1], e[0] + e[1],
                               e[2], e[1]])
    report = rank_report(vectors, ["a", "a + tiny b", "10 a + b", "a + b", "c", "b"], rtol=1e-10)
    assert report.rank == 3 and report.spanning == ("a", "10 a + b", "c")


# --- the model's fields ----------------------------------------------------------------------

@pytest.mark.slow
def test_fields_at_rest_are_inverse_mass_times_link_torques():
    f0, f1, f2 = control_fields(CARREAU)
    z = jnp.asarray(REST)
    chain = build(CARREAU).chain
    mass = np.asarray(mass_matrix(chain, z[:4]))
    for field, torque in ((f1, [0, 0, 1, 0.5]), (f2, [0, 0, 1, -0.5])):
        value = np.asarray(field(z))
        np.testing.assert_array_equal(value[:4], 0.0)
        np.testing.assert_allclose(value[4:], np.linalg.solve(mass, torque), rtol=1e-12)
    np.testing.assert_array_equal(link_torque_forces(chain), [[0, 0, 1, 0.5], [0, 0, 1, -0.5]])
    np.testing.assert_allclose(f0(z), 0.0, atol=0.0)


@pytest.mark.slow
def test_drift_is_the_simulators_equation_of_motion(moving):
    model = build(CARREAU)
    q, qdot = jnp.asarray(moving[:4]), jnp.asarray(moving[4:])
    force = fluid_loads(local_spec("carreau"), model, q,
                       qdot).generalized_N
    mass = np.asarray(mass_matrix(model.chain, q))
    # M qddot = Q - c with c the centripetal pull (dynamics.velocity_terms): check M f0 + c = Q.
    qddot = np.asarray(control_fields(CARREAU)[0](jnp.asarray(moving)))[4:]
    residual = mass @ qddot + np.asarray(velocity_terms(model.chain, q, qdot)) - np.asarray(force)
    assert np.abs(residual).max() <= 1e-12 * np.abs(np.asarray(force)).max()
    np.testing.assert_array_equal(np.asarray(control_fields(CARREAU)[0](jnp.asarray(moving)))[:4],
                                  moving[4:])


def _relative(a, b):
    return float(np.abs(np.asarray(a) - np.asarray(b)).max() / np.abs(np.asarray(b)).max())


@pytest.mark.slow
def test_antisymmetry_and_jacobi_on_the_model_fields(moving):
    f0, f1, f2 = dimensionless_fields(CARREAU)
    z = jnp.asarray(moving * scales(CARREAU).state)
    b01, b10 = jax.jit(lambda z: (lie_bracket(f0, f1)(z), lie_bracket(f1, f0)(z)))(z)
    assert np.abs(np.asarray(b01)).max() > 0.1
    assert _relative(b01, -b10) < 1e-14
    terms = jax.jit(lambda z: [lie_bracket(a, lie_bracket(b, c))(z)
                               for a, b, c in ((f0, f1, f2), (f1, f2, f0), (f2, f0, f1))])(z)
    scale = max(np.abs(np.asarray(t)).max() for t in terms)
    assert scale > 0.1
    assert np.abs(np.asarray(sum(terms))).max() < 1e-12 * scale


@pytest.mark.slow
@pytest.mark.parametrize("params", [CARREAU, NEWTONIAN], ids=["carreau", "newtonian"])
def test_jacobi_at_depth_four_on_the_model_fields(params, moving):
    # Triples whose brackets reach length 4, on the Taylor-coefficient path (any words).
    triples = [(0, 1, (0, 2)), (1, 2, (0, 1)), ((0, 1), 0, 2), (1, 1, (0, 1)), (0, 0, (0, 1)),
               (2, (0, 1), 0)]
    words = [w for a, b, c in triples for w in ((a, (b, c)), (b, (c, a)), (c, (a, b)))]
    vectors = bracket_vectors(params, words, moving)
    nontrivial = 0
    for k in range(len(triples)):
        terms = vectors[:, 3 * k: 3 * k + 3]
        scale = np.abs(terms).max()
        nontrivial += scale > 1e-3
        assert np.abs(terms.sum(axis=1)).max() < 1e-11 * max(scale, 1.0)
    assert nontrivial >= 4  # in Newtonian fluid, words with three controls vanish (no d3/dv3)
    flipped = bracket_vectors(params, [(0, (1, (0, 2))), ((1, (0, 2)), 0)], moving)
    assert _relative(flipped[:, 0], -flipped[:, 1]) < 1e-14


@pytest.mark.slow
def test_taylor_path_equals_nested_closures_on_the_model_fields(moving):
    words = hall_basis(3, 3)
    fields = dimensionless_fields(CARREAU)
    z = jnp.asarray(moving * scales(CARREAU).state)
    closures = np.asarray(jax.jit(lambda z: jnp.stack(
        [word_field(w, fields)(z) for w in words], axis=1))(z))
    taylor = bracket_vectors(CARREAU, words, moving)
    for j, w in enumerate(words):
        scale = max(np.abs(taylor[:, j]).max(), 1e-300)
        assert np.abs(closures[:, j] - taylor[:, j]).max() <= 1e-12 * scale, word_name(w)


# --- dimensionless and dimensional -----------------------------------------------------------

def _controls(word):
    """How many of the word's letters are f1 or f2."""
    return int(word != 0) if isinstance(word, int) else _controls(word[0]) + _controls(word[1])


@pytest.mark.slow
def test_dimensionless_brackets_are_the_dimensional_ones_rescaled(moving):
    # Z = S z, F0 = t S f0, F_i = t u S f_i: a word w rescales by t^len(w) u^(#controls) S.
    s = scales(CARREAU)
    words = [0, 1, (0, 1), (1, (0, 1)), (1, (0, (0, 2))), (2, (1, (0, 1)))]
    si = bracket_vectors(CARREAU, words, moving, dimensionless=False)
    pure = bracket_vectors(CARREAU, words, moving)
    for j, w in enumerate(words):
        controls = _controls(w)
        factor = s.time_s ** word_length(w) * s.torque_N_m ** controls
        assert _relative(factor * s.state * si[:, j], pure[:, j]) < 1e-12, word_name(w)
    # The paper's case in SI spans 20 decades: the rescaling is what makes the rank readable.
    report = rank_report(bracket_vectors(CARREAU, HALL4, REST, dimensionless=False), NAMES4)
    assert report.singular_values[0] / report.singular_values[-1] > 1e20


@pytest.mark.slow
def test_dimensionless_rank_equals_dimensional_rank_where_both_are_well_conditioned():
    # A scallop of unit size, so that SI is itself a reasonable scaling (t_v ~ 1 s).
    unit = RunParams().with_overrides({
        "geometry.length_1_m": 1.0, "geometry.length_2_m": 1.2, "geometry.thickness_1_m": 0.1,
        "geometry.thickness_2_m": 0.15, "geometry.mass_1_kg": 2.0, "geometry.mass_2_kg": 1.5,
        "fluid.mu0_Pa_s": 0.5, "fluid.lambda_s": 0.3})
    assert 0.5 < scales(unit).time_s < 2
    z = (0.1, -0.2, 0.4, 1.1, 0.05, -0.02, 0.1, 0.3)
    ranks = set()
    for params in (unit, unit.with_overrides(FLUIDS["newtonian"])):
        for words in (PAPER_SET, HALL4):
            names = [word_name(w) for w in words]
            both = [rank_report(bracket_vectors(params, words, z, dimensionless=d), names)
                    for d in (True, False)]
            for r in both:  # well conditioned: a clear decision either way
                assert r.gap > 1e8 and r.singular_values[r.rank - 1] > 1e-6 * r.singular_values[0]
            assert both[0].rank == both[1].rank
            ranks.add(both[0].rank)
    assert ranks == {6, 8}  # both a deficient and a full rank are compared


# --- what the brackets say about the scallop -------------------------------------------------

def _momentum_and_impulse(params, q):
    """Rows x, y of [D(q) | M(q)] in the coordinates Z: the planar momentum plus drag impulse,
    whose differential annihilates the linearisation at rest."""
    model = build(params)
    drag = -jax.jacfwd(lambda v: fluid_loads(spec_of(params), model, jnp.asarray(q),
                                             v).generalized_N)(jnp.zeros(4))
    covectors = np.concatenate([np.asarray(drag), np.asarray(mass_matrix(model.chain, q))], 1)
    return covectors[:2] / scales(params).state


@pytest.mark.slow
@pytest.mark.parametrize("alpha", [0.25, 0.5618, math.pi / 2, 2.5])
def test_paper_set_at_rest_misses_exactly_the_planar_translations(alpha):
    z = REST.copy()
    z[3] = alpha
    names = [word_name(w) for w in PAPER_SET]
    vectors = {p: bracket_vectors(p, PAPER_SET, z) for p in (CARREAU, NEWTONIAN)}
    # At rest R = 1 + O(|v|^2): the paper's brackets never see the Carreau correction.
    np.testing.assert_allclose(vectors[CARREAU], vectors[NEWTONIAN], rtol=1e-13, atol=1e-13)
    report = rank_report(vectors[CARREAU], names)
    assert report.rank == 6 and report.gap > 1e10
    expected = np.linalg.qr(_momentum_and_impulse(CARREAU, z[:4]).T)[0]
    cosines = np.linalg.svd(expected.T @ np.array(report.missing).T, compute_uv=False)
    np.testing.assert_allclose(cosines, 1.0, atol=1e-10)


@pytest.mark.slow
def test_in_newtonian_fluid_f1_f0_f1_stays_in_the_span_of_the_controls(moving):
    # Linear drag has no second velocity derivative and inertia conserves planar momentum,
    # so [f1,[f0,f1]] lies in span(f1, f2) at every state: the paper's set has rank <= 6.
    vectors = bracket_vectors(NEWTONIAN, [1, 2, (1, (0, 1))], moving)
    coefficients, *_ = np.linalg.lstsq(vectors[:, :2], vectors[:, 2], rcond=None)
    assert _relative(vectors[:, :2] @ coefficients, vectors[:, 2]) < 1e-12
    carreau = bracket_vectors(CARREAU, [1, 2, (1, (0, 1))], moving)
    coefficients, *_ = np.linalg.lstsq(carreau[:, :2], carreau[:, 2], rcond=None)
    assert _relative(carreau[:, :2] @ coefficients, carreau[:, 2]) > 1e-3  # moving Carreau: not


@pytest.mark.slow
def test_newtonian_hall_basis_at_rest_misses_the_axial_translation():
    report = rank_report(bracket_vectors(NEWTONIAN, HALL4, REST), NAMES4)
    assert report.rank == 7 and report.gap > 1e10
    axis = np.array([math.cos(REST[2]), math.sin(REST[2])])
    axial = axis @ _momentum_and_impulse(NEWTONIAN, REST[:4])
    assert abs(np.dot(axial / np.linalg.norm(axial), report.missing[0])) > 1 - 1e-10
    carreau = rank_report(bracket_vectors(CARREAU, HALL4, REST), NAMES4)
    assert carreau.spans and "[f1,[f1,[f0,f1]]]" in carreau.spanning


# --- the table and the command line ----------------------------------------------------------

@pytest.mark.slow
def test_accessibility_table_of_the_default_cases(tmp_path):
    cases = default_cases()
    assert {(c.name, c.fluid) for c in cases} == {
        (n, f) for n in ("initial", "small", "right_angle", "wide", "moving") for f in FLUIDS}
    assert sum(not c.at_rest for c in cases) == 2
    table = accessibility_table(cases, depth=4)
    assert len(table) == 2 * len(cases)
    assert set(table.bracket_set) == {"paper", "hall-4"}
    for column in ("case", "fluid", "bracket_set", *state_names(2), "rank", "dimension",
                   "singular_values", "tolerance", "gap", "spanning", "n_brackets",
                   "dimensionless"):
        assert column in table.columns
    for row in table.itertuples():
        assert row.dimension == 8 and row.dimensionless
        assert row.n_brackets == (8 if row.bracket_set == "paper" else 32)
        assert len(row.singular_values) == 8
        assert list(row.singular_values) == sorted(row.singular_values, reverse=True)
        assert len(row.spanning) == row.rank == 8 - len(row.missing)
        assert len(row.rank_by_depth) == 4 and row.rank_by_depth[-1] == row.rank
        assert list(row.rank_by_depth) == sorted(row.rank_by_depth)
        assert row.tolerance == pytest.approx(row.rtol * row.singular_values[0])
    path = tmp_path / "brackets.parquet"
    table.to_parquet(path, index=False)
    back = pd.read_parquet(path)
    assert list(back["rank"]) == list(table["rank"])
    assert list(back["spanning"].iloc[0]) == list(table["spanning"].iloc[0])


def test_case_rejects_a_bad_state():
    with pytest.raises(ParameterError, match="state"):
        Case("x", "carreau", (0.0,) * 7, CARREAU)
    with pytest.raises(ParameterError, match="alpha"):
        Case("x", "carreau", (0, 0, 0, 7.0, 0, 0, 0, 0), CARREAU)


def test_cli_prints_a_block_per_case_and_set(capsys):
    assert main(["accessibility", "--state", "0,0,0.523,0.5618,0,0,0,0", "--fluid", "newtonian",
                 "--depth", "3"]) == 0
    out = capsys.readouterr().out
    assert ("given | newtonian | paper (8 brackets, dimensionless; inputs: a torque on each "
            "link)") in out
    assert "given | newtonian | hall-3 (14 brackets, dimensionless" in out
    assert "rank 6 of 8: does NOT span" in out
    assert "singular values: " in out and "tolerance" in out and "gap" in out


@pytest.mark.parametrize("args, needle", [
    (["--state", "1,2,3"], "--state"),
    (["--state", "0,0,0,7,0,0,0,0"], "--state"),
    (["--state", "0,0,0,a,0,0,0,0"], "--state"),
    (["--depth", "0"], "--depth"),
    (["--rtol", "2"], "--rtol"),
    (["--set", "fluid.n=-1"], "fluid.n"),
])
def test_cli_bad_input_is_one_line_naming_the_value(capsys, args, needle):
    assert main(["accessibility", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and needle in err and err.startswith("scallop: error:")


# --- the field as the inputs ----------------------------------------------------------

MAGNETS = {"geometry.magnetic_moment_A_m2": [2.5e-12, 1e-12],
           "geometry.magnetic_direction_rad": [0.0, 1.0]}


def test_the_field_inputs_forces_are_the_models_load_of_a_unit_field():
    """The generalised force of the input B_x (B_y) is the model's load (``load_force``) of a
    uniform field of 1 T along x (y), at any state: the same -dU/dq."""
    from scallop.analysis.accessibility import field_force
    from scallop.model.motion import load_force
    from scallop.model.system import build

    def forces(params, component, q):
        system, spec = build(params), spec_of(params)
        moment, direction = (jnp.asarray(params.geometry.magnetic(k))
                             for k in ("moment", "direction"))
        return jax.jit(lambda q: (load_force(spec, system, 0.1, q), field_force(
            system.chain, moment, direction, q, component)))(q)

    q = jnp.array([1e-4, 2e-4, 0.4, 0.9])
    for component, angle in ((0, 0.0), (1, math.pi / 2)):
        params = RunParams().with_overrides({
            **MAGNETS, "field.kind": "oscillating", "field.magnitude_T": 1.0,
            "field.open_angle_rad": angle, "field.close_angle_rad": angle})
        expected, ours = forces(params, component, q)
        np.testing.assert_allclose(ours, expected, rtol=1e-13,
                                   atol=1e-13 * float(jnp.max(jnp.abs(expected))))


@pytest.mark.parametrize("moments, rank", [
    ({"geometry.magnetic_moment_A_m2": [2.5e-12, 0.0]}, 1),  # one magnet: one torque direction
    (MAGNETS, 2),
])
def test_one_magnet_gives_the_field_one_direction_two_magnets_two(moments, rank):
    """The inputs B_x, B_y at one state: with one magnetised link both push along the same
    generalised direction (a torque on that link), so f1 and f2 are parallel; with two
    magnets not parallel to each other they are independent."""
    params = RunParams().with_overrides(moments)
    state = (0.0, 0.0, 0.523, 0.9, 0.0, 0.0, 0.0, 0.0)
    vectors = bracket_vectors(params, [1, 2], state, inputs="field")
    assert rank_report(vectors, ["f1", "f2"]).rank == rank


@pytest.mark.slow
def test_accessibility_by_the_field_alone_is_a_table_row():
    """The command's path: the default-shaped table with the field's components as the
    inputs, dimensionless (the field unit the torque unit over the largest moment) or not,
    of equal rank."""
    base = RunParams().with_overrides(MAGNETS)
    state = (0.0, 0.0, 0.523, 0.5618, 0.0, 0.0, 0.0, 0.0)
    cases = [Case("rest", "newtonian", state, base.with_overrides(FLUIDS["newtonian"]))]
    table = accessibility_table(cases, depth=3, inputs="field")
    si = accessibility_table(cases, depth=3, inputs="field", dimensionless=False)
    assert set(table["inputs"]) == {"field"}
    hall = table[table["bracket_set"] == "hall-3"].iloc[0]
    assert hall["rank_by_depth"][0] == 2 and hall["rank"] >= 4
    assert list(si["rank"]) == list(table["rank"])
    assert scales(base).field_T == pytest.approx(scales(base).torque_N_m / 2.5e-12)
