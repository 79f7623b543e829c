"""The imposed-gait optimiser of an overdamped chain (scallop.analysis.optimise.gait) on
Purcell's three-link swimmer (Newtonian, drag ratio 2, equal links): GeometricSystemPlotter's
stored optimal gaits evaluated in the package agree with the independent reference
(tests/reference/purcell_gsp.py); from a generic small circle the optimiser reaches at least
their displacement per cycle and their efficiency in either measure, at a first-order
optimum; the derivatives agree with central differences; the optimum runs the same in the
simulator."""

import math

import numpy as np
import pytest

from scallop.analysis.optimise import gait as go
from scallop.analysis.optimise import optimise
from scallop.pipeline.optimisation.gait import SHOWN_CYCLES
from scallop.scenarios import scenario_params
from scallop.simulation.runs import simulate
from tests.reference import purcell_gsp as gsp

BASE = scenario_params("purcell_circle")  # T = 1 s, links of 1 mm, b_par 1 mPa s
TOTAL_M = 3e-3
B_PAR_PA_S = 1e-3
STORED = {"gsp_max_displacement": gsp.GSP_MAX_DISPLACEMENT_XV,
          "gsp_max_efficiency": gsp.GSP_MAX_EFFICIENCY_XV}
KKT_TOL = 1e-4  # relative gain per radian still open at the optimum


def problem(**changes):
    return go.GaitProblem(BASE, **changes)


def stored_x(name, prob):
    return prob.variables(*go.gsp_coefficients(STORED[name]))


def generic_start(prob):
    """A circle of radius 0.5 rad about the straight shape, every coefficient nudged."""
    rng = np.random.default_rng(7)
    return prob.start(0.5) + 0.02 * rng.standard_normal(prob.size)


def test_the_packaged_stored_gaits_are_the_references():
    assert go.GSP_STORED_GAITS == STORED


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(STORED))
def test_stored_gaits_evaluated_in_the_package_agree_with_the_reference(name):
    ev = go.evaluate(problem(), stored_x(name, problem()))
    # the reference in its own units: lengths in total lengths, drag per unit length b_par,
    # times in seconds (period 1)
    ref = gsp.integrate_gait(gsp.gsp_fourier_gait(STORED[name], period=1.0))
    m = ev.metrics
    assert ref.net_pose[0] > 0.05 and abs(ref.net_pose[2]) < 1e-12
    assert m["body_lengths"] == pytest.approx(ref.net_pose[0], rel=1e-9)
    assert abs(m["rotation_rad"]) < 1e-12
    assert m["gsp_efficiency"] == pytest.approx(gsp.gsp_efficiency(ref, np.zeros(2)), rel=1e-9)
    energy_J = ref.dissipated_energy * B_PAR_PA_S * TOTAL_M**3
    assert m["dissipated_J"] == pytest.approx(energy_J, rel=1e-9)
    assert m["efficiency_m_per_J"] == pytest.approx(ref.net_pose[0] * TOTAL_M / energy_J,
                                                    rel=1e-9)


@pytest.mark.slow
def test_derivatives_agree_with_central_differences():
    prob = problem(objective="gsp_efficiency")
    x = generic_start(prob) + 0.3 * np.random.default_rng(3).standard_normal(prob.size) / 3
    ev = go.evaluate(prob, x)
    h = 1e-5
    rows = {}
    for i in range(prob.size):
        step = np.zeros(prob.size)
        step[i] = h
        up, down = go.evaluate(prob, x + step), go.evaluate(prob, x - step)
        rows[i] = ({k: (up.metrics[k] - down.metrics[k]) / (2 * h) for k in ev.metrics},
                   (up.constraints - down.constraints) / (2 * h))
    jac = ev.metric_gradients
    for k, column in jac.items():
        differences = np.array([rows[i][0][k] for i in range(prob.size)])
        scale = np.max(np.abs(differences))
        if k == "rotation_rad":  # zero for every gait of the family
            assert np.max(np.abs(column)) < 1e-9 * np.max(np.abs(jac["displacement_per_cycle_m"]))
            continue
        np.testing.assert_allclose(column, differences, rtol=0, atol=1e-6 * scale)
    constraint_differences = np.stack([rows[i][1] for i in range(prob.size)], axis=1)
    np.testing.assert_allclose(ev.constraint_jacobian, constraint_differences, rtol=0,
                               atol=1e-7)


@pytest.mark.slow
def test_the_displacement_does_not_depend_on_where_the_cycle_starts():
    prob = problem()
    mean, cos, sin = go.gsp_coefficients(STORED["gsp_max_efficiency"])
    k = np.arange(1, cos.shape[1] + 1)
    shift = 0.37  # of 2 pi: alpha(t + shift T / (2 pi))
    shifted_cos = cos * np.cos(k * shift) + sin * np.sin(k * shift)
    shifted_sin = sin * np.cos(k * shift) - cos * np.sin(k * shift)
    a = go.evaluate(prob, prob.variables(mean, cos, sin)).metrics
    b = go.evaluate(prob, prob.variables(mean, shifted_cos, shifted_sin)).metrics
    for key in ("displacement_per_cycle_m", "dissipated_J", "gsp_efficiency"):
        assert b[key] == pytest.approx(a[key], rel=1e-9)


def stored_metric(name, prob):
    return go.evaluate(prob, stored_x(name, prob)).objective


@pytest.mark.slow
def test_from_a_small_circle_the_optimiser_reaches_the_stored_largest_displacement():
    prob = problem(objective="displacement", bound_rad=2.0)
    start = generic_start(prob)
    assert go.evaluate(prob, start).metrics["body_lengths"] < 0.02
    opt = optimise(prob, [start])
    target = stored_metric("gsp_max_displacement", prob)
    assert opt.evaluation.objective >= target * (1 - 1e-6)
    assert opt.kkt_residual < KKT_TOL
    assert opt.details["max_excursion_rad"] <= 2.0 + 1e-2
    assert len(opt.history) == opt.starts[0].iterations


@pytest.mark.slow
@pytest.mark.parametrize("objective", ["gsp_efficiency", "efficiency"])
def test_from_a_small_circle_the_optimiser_reaches_the_stored_largest_efficiency(objective):
    stored = go.evaluate(problem(), stored_x("gsp_max_efficiency", problem())).metrics
    # the project's efficiency at the stored gait's displacement per cycle (without a
    # required displacement its optimum is the vanishing loop)
    prob = problem(objective=objective, min_body_lengths=(
        stored["body_lengths"] if objective == "efficiency" else None))
    opt = optimise(prob, [generic_start(prob)])
    assert opt.evaluation.objective >= stored[go.OBJECTIVES[objective]] * (1 - 1e-6)
    assert opt.kkt_residual < KKT_TOL
    if objective == "efficiency":  # the required displacement is what limits it
        assert opt.evaluation.constraints[-1] < 1e-6


@pytest.mark.slow  # compiles the simulator's program for a five-harmonic gait
def test_the_optimal_gait_runs_the_same_in_the_simulator():
    prob = problem(objective="gsp_efficiency")
    x = stored_x("gsp_max_efficiency", prob) * 1.05  # any gait of the family
    ours = go.evaluate(prob, x).metrics
    # as many cycles as the pipeline simulates, so that both share one compiled program
    traj = simulate(prob.params(x, cycles=SHOWN_CYCLES).with_overrides(
        {"solver.rtol": 1e-10, "solver.atol": 1e-12}))
    assert traj.status == "ok"
    c = traj.columns
    # without net rotation the body moves by the same vector every cycle
    shift = np.hypot(c["x_m"][-1] - c["x_m"][0], c["y_m"][-1] - c["y_m"][0]) / SHOWN_CYCLES
    assert shift == pytest.approx(ours["displacement_per_cycle_m"], rel=1e-7)
    assert c["dissipated_J"][-1] / SHOWN_CYCLES == pytest.approx(ours["dissipated_J"], rel=1e-7)


@pytest.mark.parametrize("changes, key", [
    ({"objective": "speed"}, "objective"), ({"bound_rad": 4.0}, "bound_rad"),
    ({"objective": "efficiency"}, "min_body_lengths"), ({"harmonics": 0}, "harmonics"),
])
def test_a_bad_problem_is_refused_naming_the_key(changes, key):
    from scallop.params import ParameterError

    with pytest.raises(ParameterError, match=key):
        problem(**changes)


def test_optimise_help_documents_the_gait_problem(capsys):
    from scallop.cli import main

    with pytest.raises(SystemExit) as done:
        main(["optimise", "--help"])
    assert done.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    for words in ("--problem gait", "displacement per cycle", "dissipated energy",
                  "GeometricSystemPlotter efficiency", "--angle-bound-rad", "--harmonics",
                  "--min-displacement-body-lengths", "SLSQP"):
        assert words in text, words


@pytest.mark.parametrize("argv, option", [
    (["--angle-bound-rad", "4"], "--angle-bound-rad"), (["--links", "2"], "--links"),
    (["--objective", "speed"], "--objective"), (["--harmonics", "0"], "--harmonics"),
    (["--objective", "efficiency", "--min-displacement-body-lengths", "0"],
     "--min-displacement-body-lengths"),
    (["--scenario", "asymmetric"], "--scenario"),
])
def test_the_gait_problem_refuses_bad_options_before_computing(tmp_path, capsys, argv, option):
    from scallop.cli import main

    out = tmp_path / "out"
    assert main(["optimise", "--problem", "gait", *argv, "--out-dir", str(out)]) == 2
    err = capsys.readouterr().err
    assert option in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


@pytest.mark.slow  # an optimisation, a simulated run, two figures and a recording
def test_the_gait_optimisation_writes_its_table_figures_and_recording(tmp_path):
    from scallop.io.recording import sample_counts
    from scallop.pipeline.optimisation import run_optimisation

    table = run_optimisation(problem(objective="gsp_efficiency", starts=((0.5, math.pi / 2),)),
                             tmp_path)
    assert list(table["gait"]) == ["optimum", "best start", "gsp_max_displacement",
                                   "gsp_max_efficiency"]
    best = table.set_index("gait")
    assert best.loc["optimum", "run_status"] == "ok"
    assert best.loc["optimum", "gsp_efficiency"] >= best.loc["gsp_max_efficiency",
                                                             "gsp_efficiency"]
    assert (best["winding"] == 1).all()
    for name in ("optimum.parquet", "history.parquet", "starts.parquet", "loop.png",
                 "loops.png", "optimum.rrd"):
        assert (tmp_path / name).stat().st_size > 0, name
    assert sum(sample_counts(tmp_path / "optimum.rrd").values()) > 0


@pytest.mark.parametrize("family", ["odd", "full"])
def test_variables_and_coefficients_are_inverse_in_numpy_and_jax(family):
    import jax.numpy as jnp

    prob = problem(family=family, harmonics=3)
    x = np.random.default_rng(1).standard_normal(prob.size)
    dense = prob.coefficients(x)
    np.testing.assert_array_equal(prob.variables(*dense), x)
    for a, b in zip(dense, prob.coefficients(jnp.asarray(x))):
        np.testing.assert_allclose(np.asarray(b), a, atol=0)
    if family == "odd":  # an even harmonic, or a bent mean, is outside the family
        mean, cos, sin = dense
        with pytest.raises(ValueError, match="harmonics"):
            prob.variables(mean, cos + np.eye(2, cos.shape[1], 1), sin)
        with pytest.raises(ValueError, match="mean"):
            prob.variables(mean + 0.1, cos, sin)
