"""The gait loop figure: the loop drawn is the run's own joint angles, closed, and the net
displacement per cycle it reports is the one built into a synthetic run."""

import math

import numpy as np
import pandas as pd
import pytest
from matplotlib.lines import Line2D

from scallop.pipeline.figures import cycle_displacement, gait_loop_figure

PERIOD_S, CYCLES, RATE_HZ = 2.0, 3, 50


def synthetic_run(links=3, step_m=(30e-6, -40e-6), lengths="[0.001, 0.002, 0.001]"):
    """A circle in (alpha_1, alpha_2) of radius 0.4 rad about (pi, pi); the base joint moves
    by ``step_m`` each cycle (a straight drift plus a wobble that vanishes at whole cycles)."""
    t = np.arange(CYCLES * PERIOD_S * RATE_HZ + 1) / RATE_HZ
    phase = 2 * math.pi * t / PERIOD_S
    columns = {"time_s": t,
               "x_m": step_m[0] * t / PERIOD_S + 5e-6 * np.sin(phase),
               "y_m": step_m[1] * t / PERIOD_S + 5e-6 * np.sin(2 * phase),
               "theta_rad": 0.1 * np.sin(phase)}
    for j in range(1, links):
        columns[f"alpha_{j}_rad"] = math.pi + 0.4 * np.cos(phase + (j - 1) * math.pi / 2)
    table = pd.DataFrame(columns)
    table["geometry_links"] = links
    table["geometry_length_m"] = lengths
    table["drive_period_s"] = PERIOD_S
    return table


def loop_line(fig):
    lines = [line for line in fig.axes[0].get_lines() if isinstance(line, Line2D)
             and line.get_label().startswith("net displacement")]
    assert len(lines) == 1
    return lines[0]


@pytest.mark.parametrize("links", [3, 5])
def test_gait_loop_is_the_runs_joint_angles_closed(links):
    run = synthetic_run(links)
    fig = gait_loop_figure(run, "test")
    x, y = (np.asarray(v) for v in loop_line(fig).get_data())
    one_cycle = run[run["time_s"] < PERIOD_S - 0.5 / RATE_HZ]
    np.testing.assert_array_equal(x[:-1], one_cycle["alpha_1_rad"])
    np.testing.assert_array_equal(y[:-1], one_cycle["alpha_2_rad"])
    assert (x[-1], y[-1]) == (x[0], y[0])  # closed
    # The whole circle is drawn: the points go all the way round (pi, pi).
    angles = np.unwrap(np.arctan2(y - math.pi, x - math.pi))
    assert abs(abs(angles[-1] - angles[0]) - 2 * math.pi) < 1e-9


def test_gait_loop_reports_the_displacement_per_cycle():
    run = synthetic_run(3, step_m=(30e-6, -40e-6), lengths="[0.001, 0.002, 0.001]")
    shift = cycle_displacement(run)
    assert shift.cycles == CYCLES
    assert shift.per_cycle_m == pytest.approx(50e-6, rel=1e-12)  # a 3-4-5 triangle
    assert shift.body_lengths == pytest.approx(50e-6 / 4e-3, rel=1e-12)
    fig = gait_loop_figure(synthetic_run(3, lengths="0.001"), "test")
    label = loop_line(fig).get_label()
    assert "0.01667 body lengths" in label and "50 um" in label  # 50 um / 3 mm
    assert "50 um per cycle" in fig.get_suptitle()


def test_gait_loop_needs_two_joints():
    with pytest.raises(ValueError, match="N >= 3"):
        gait_loop_figure(synthetic_run(2), "two links")
