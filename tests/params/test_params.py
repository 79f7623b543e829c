"""Parameters: round trips, and one clear error naming the field for each invalid value."""

import math

import pytest

from scallop.core.yamlio import load_yaml
from scallop.params import MAX_OUTPUT_ROWS, MAX_PERIODS, ParameterError, RunParams, parse_assignment

INVALID = [
    ("fluid.mu0_Pa_s", 0.0), ("fluid.mu0_Pa_s", -1.0),
    ("fluid.n", 0.0), ("fluid.n", -0.3),
    ("fluid.lambda_s", -0.1),
    ("fluid.mu_inf_Pa_s", -0.01), ("fluid.mu_inf_Pa_s", 0.377), ("fluid.mu_inf_Pa_s", 1.0),
    ("geometry.length_1_m", 0.0), ("geometry.length_2_m", -1e-3),
    ("geometry.thickness_1_m", 0.0), ("geometry.thickness_2_m", 2e-3),
    ("geometry.mass_1_kg", 0.0), ("geometry.mass_2_kg", -1.0),
    ("drive.period_s", 0.0), ("drive.period_s", -4.0),
    ("drive.opening_fraction", 0.0), ("drive.opening_fraction", 1.0),
    ("drive.opening_fraction", 1.5),
    ("drive.tau_open_N_m", 0.0),
    ("drive.tau_close_N_m", "sometimes"), ("drive.tau_close_N_m", -1e-14),
    ("solver.t_end_s", 0.0), ("solver.t_end_s", -1.0),
    ("solver.output_rate_Hz", 0.0), ("solver.quadrature_nodes", 1), ("solver.method", "euler"),
    ("initial.alpha_rad", 0.0), ("initial.alpha_rad", 7.0),
    ("fluid.n", "thin"), ("fluid.mu0_Pa_s", True), ("solver.t_end_s", "4_0"),
    ("fluid.n", math.nan), ("solver.t_end_s", math.inf), ("geometry.length_1_m", [1.0]),
    # Beyond the fluid law's range, and runs that could not be carried out: an integer too
    # large for the solver, 1e8 periods (2e8 stroke switches), 1e7 output rows.
    ("fluid.n", 5.0), ("fluid.n", 2.000001),
    ("solver.max_steps", 1e30), ("solver.max_steps", 10**10),
    ("drive.period_s", 1e-6), ("solver.output_rate_Hz", 1e5),
    # Far from the origin the displacement is lost in the position's rounding.
    ("initial.x_m", 1e300), ("initial.y_m", -2.0), ("initial.theta_rad", 1e4),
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


@pytest.mark.parametrize("n", [0.05, 1.0, 1.5, 2.0])
def test_power_index_range_covers_thinning_newtonian_and_thickening(n):
    assert RunParams().with_overrides({"fluid.n": n}).fluid.n == n


def test_limits_name_the_limit_and_allow_long_runs():
    with pytest.raises(ParameterError, match=f"at most {MAX_PERIODS}"):
        RunParams().with_overrides({"drive.period_s": 1e-6})
    with pytest.raises(ParameterError, match="at most 1e\\+06"):
        RunParams().with_overrides({"solver.output_rate_Hz": 2 * MAX_OUTPUT_ROWS / 100.0})
    # A long research run stays allowed: 2500 periods of 4 s at 100 rows per second.
    RunParams().with_overrides({"solver.t_end_s": 1e4, "solver.output_rate_Hz": 100.0})


@pytest.mark.parametrize("text, expected", [
    ("n: 1e-3", 1e-3), ("n: 1E5", 1e5), ("n: 2.5e-14", 2.5e-14), ("n: -1e+2", -100.0),
    ("n: .5", 0.5), ("n: 1.0e-3", 1e-3), ("n: 8", 8), ("n: 1e", "1e"), ("n: balanced", "balanced"),
])
def test_yaml_reads_numbers_as_yaml_1_2(text, expected):
    value = load_yaml(text)["n"]
    assert value == expected and type(value) is type(expected)


def test_yaml_exponent_floats_reach_the_parameters():
    params = RunParams.from_yaml("fluid: {n: 2e-1}\nsolver: {atol: 1e-12, rtol: 1e-9}\n")
    assert (params.fluid.n, params.solver.atol, params.solver.rtol) == (0.2, 1e-12, 1e-9)


@pytest.mark.parametrize("text, line", [
    ("fluid:\n  n: 0.2\nfluid:\n  mu0_Pa_s: 1.0\n", 3),    # a section twice
    ("fluid:\n  n: 0.2\n  n: 0.5\n", 3),                    # a key twice
    ("solver: {rtol: 1e-9, rtol: 1e-8}\n", 1),               # in a flow mapping
])
def test_yaml_repeated_key_is_an_error(text, line):
    with pytest.raises(ParameterError, match=f"line {line}, .*twice"):
        load_yaml(text, "--config")


@pytest.mark.parametrize("text, where", [
    ("fluid: {n: 0.2\n", "line 2, column 1"),
    ("fluid:\n  n: 0.2\n mu0_Pa_s: 1\n", "line 3, column 2"),
    ("fluid: [\n", "line 2, column 1"),
    ("a: b: c\n", "line 1, column 5"),
])
def test_yaml_syntax_error_gives_line_and_column(text, where):
    with pytest.raises(ParameterError) as err:
        load_yaml(text, "--config")
    message = str(err.value)
    assert message.startswith("--config: invalid YAML at " + where) and "\n" not in message


def test_yaml_file_not_utf8_or_unreadable(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_bytes(b"fluid:\n  n: 0.2 # caf\xe9\n")
    with pytest.raises(ParameterError, match="is not UTF-8 text .*line 2"):
        load_yaml(path)
    with pytest.raises(ParameterError, match="cannot be read"):
        load_yaml(tmp_path / "missing.yaml")
