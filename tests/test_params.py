"""Parameters: round trips, and one clear error naming the field for each invalid value."""

import math

import pytest

from scallop.params import ParameterError, RunParams, parse_assignment

INVALID = [
    ("fluid.mu0_Pa_s", 0.0), ("fluid.mu0_Pa_s", -1.0),
    ("fluid.n", 0.0), ("fluid.n", -0.3),
    ("fluid.lambda_s", -0.1),
    ("fluid.mu_inf_Pa_s", -0.01), ("fluid.mu_inf_Pa_s", 0.377), ("fluid.mu_inf_Pa_s", 1.0),
    ("geometry.length_1_m", 0.0), ("geometry.length_2_m", -1e-3),
    ("geometry.thickness_1_m", 0.0), ("geometry.thickness_2_m", 2e-3),
    ("geometry.mass_1_kg", 0.0), ("geometry.mass_2_kg", -1.0),
    ("drive.period_s", 0.0), ("drive.period_s", -4.0),
    ("drive.opening_fraction", 0.0), ("drive.opening_fraction", 1.0), ("drive.opening_fraction", 1.5),
    ("drive.tau_open_N_m", 0.0),
    ("drive.tau_close_N_m", "sometimes"), ("drive.tau_close_N_m", -1e-14),
    ("solver.t_end_s", 0.0), ("solver.t_end_s", -1.0),
    ("solver.output_rate_Hz", 0.0), ("solver.quadrature_nodes", 1), ("solver.method", "euler"),
    ("initial.alpha_rad", 0.0), ("initial.alpha_rad", 7.0),
    ("fluid.n", "thin"), ("fluid.mu0_Pa_s", True), ("fluid.mu0_Pa_s", None),
    ("fluid.n", math.nan), ("solver.t_end_s", math.inf), ("geometry.length_1_m", [1.0]),
]


@pytest.mark.parametrize("key, value", INVALID)
def test_invalid_value_names_the_field(key, value):
    with pytest.raises(ParameterError) as err:
        RunParams().with_overrides({key: value})
    assert err.value.name == key
    assert str(err.value).startswith(f"{key} = ")


@pytest.mark.parametrize("data, name", [
    ({"fluid": {"viscosity": 1.0}}, "fluid.viscosity"),
    ({"fluids": {}}, "fluids"),
    ({"drive": {"kind": "magnetic"}}, "drive.kind"),
    ({"drive": {"kind": "prescribed", "tau_open_N_m": 1e-14}}, "drive.tau_open_N_m"),
    ({"solver": 3}, "solver"),
])
def test_unknown_or_malformed_keys(data, name):
    with pytest.raises(ParameterError) as err:
        RunParams.from_dict(data)
    assert err.value.name == name


def test_prescribed_gait_bounds():
    with pytest.raises(ParameterError, match="drive.alpha_max_rad"):
        RunParams.from_dict({"drive": {"kind": "prescribed", "alpha_min_rad": 1.0,
                                       "alpha_max_rad": 0.5}})


def test_round_trips():
    params = RunParams().with_overrides({"fluid.n": 0.2, "drive.tau_close_N_m": "zero_mean",
                                         "solver.quadrature_nodes": 8})
    assert RunParams.from_dict(params.to_dict()) == params
    assert RunParams.from_yaml(params.to_yaml()) == params
    gait = RunParams().with_overrides({"drive.kind": "prescribed", "drive.period_s": 3.0})
    assert gait.drive.kind == "prescribed" and gait.drive.period_s == 3.0
    assert RunParams.from_dict(gait.to_dict()) == gait


def test_parameters_are_frozen():
    params = RunParams()
    with pytest.raises(AttributeError):
        params.fluid.n = 0.5


@pytest.mark.parametrize("text, expected", [
    ("fluid.n=0.2", ("fluid.n", 0.2)), ("drive.tau_open_N_m=1e-14", ("drive.tau_open_N_m", 1e-14)),
    ("solver.quadrature_nodes=8", ("solver.quadrature_nodes", 8)),
    ("drive.tau_close_N_m=zero_mean", ("drive.tau_close_N_m", "zero_mean")),
])
def test_command_line_assignments(text, expected):
    assert parse_assignment(text) == expected


def test_override_key_shape():
    with pytest.raises(ParameterError, match="section.name"):
        RunParams().with_overrides({"n": 0.2})
