"""The stiffness problem (``analysis.optimise.stiffness``): its linear thrust is the chain's
(``analysis.filament.end_response``), its gradient the differences', and the optimum under a
mean-stiffness budget is stiff at the pitched base and soft at the tip, as Dvoriashyna &
Lauga (2025) find for the continuum, with several times the uniform filament's thrust."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from scallop.analysis.filament import end_response, thrust_of_stiffness
from scallop.analysis.optimise import optimise
from scallop.analysis.optimise.stiffness import StiffnessProblem
from scallop.model.system import build
from scallop.params import ParameterError
from scallop.scenarios import scenario_params


def pitched(links, sperm=4.0, **changes):
    return scenario_params("pitched_filament", {
        "drive.base": "pinned", "geometry.links": links, "geometry.length_m": 1e-3 / links,
        "geometry.sperm_number": sperm, **changes})


@pytest.mark.slow
def test_the_thrust_function_is_the_chains_and_its_gradient_the_differences():
    params = pitched(6)
    thrust = thrust_of_stiffness(params)
    k = jnp.asarray(build(params).chain.stiffness_N_m_per_rad)
    assert float(thrust(k)) == pytest.approx(end_response(params).thrust, rel=1e-12)
    gradient = np.asarray(jax.grad(thrust)(k))
    for j in range(k.size):
        h = 1e-5 * float(k[j])
        step = jnp.zeros_like(k).at[j].set(h)
        difference = float(thrust(k + step) - thrust(k - step)) / (2 * h)
        assert gradient[j] == pytest.approx(difference, rel=1e-6, abs=1e-9 / float(k[j]))


@pytest.mark.slow  # SLSQP from three starts on ten links: about a minute
def test_the_optimal_filament_is_stiff_at_the_base_and_soft_at_the_tip():
    problem = StiffnessProblem(pitched(10))
    opt = optimise(problem)
    uniform = problem.evaluate(problem.profile("uniform"))
    ratio = opt.evaluation.values / uniform.values
    assert opt.evaluation.objective > 3 * uniform.objective
    assert ratio[0] > 2 and ratio[-1] < 0.1
    assert np.all(np.diff(ratio) <= 1e-9 * ratio[0])  # falling from base to tip
    assert abs(opt.evaluation.constraints[0]) < 1e-8  # the budget spent
    ends = [s.objective for s in opt.starts]
    assert np.ptp(ends) < 1e-6 * opt.evaluation.objective  # every start, one optimum
    assert opt.kkt_residual < 1e-5


def test_the_problem_refuses_a_filament_it_cannot_pitch():
    with pytest.raises(ParameterError, match="pinned end"):
        StiffnessProblem(pitched(6, **{"drive.base": "sliding"}))
    with pytest.raises(ParameterError, match="linear theory"):
        StiffnessProblem(pitched(6, **{"fluid.law": "carreau", "fluid.n": 0.5,
                                       "fluid.lambda_s": 1.0}))
