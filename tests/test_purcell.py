"""Purcell's three-link swimmer, overdamped, against the model GeometricSystemPlotter computes
(tests/reference/purcell_gsp.py, an independent NumPy/SciPy integration of its local
connection), and the geometric facts any such swimmer obeys: small loops move it in
proportion to the area they enclose, a mirrored gait mirrors the motion, a gait run backwards
undoes it, and reciprocal gaits do not swim in fluids whose drag is homogeneous in the
velocities (Newtonian, power law), while a Carreau fluid breaks that."""

import math

import numpy as np
import pytest

from scallop.model.simulation import simulate
from scallop.scenarios import scenario_params
from tests.reference import purcell_gsp as gsp

LINK_M = 1e-3  # the purcell scenarios' link length
TOTAL_M = 3 * LINK_M
TIGHT = {"solver.rtol": 1e-10, "solver.atol": 1e-12}


def middle_link_pose(columns, row):
    """(x, y) of the middle link's centre [m] and its heading from link 1 to link 3 [rad]."""
    angle = columns["link_angle_rad"][row, 1]  # link 2 points away from the base joint 1
    centre = np.array([columns["link_x_m"][row, 1], columns["link_y_m"][row, 1]])
    return centre + LINK_M / 2 * np.array([math.cos(angle), math.sin(angle)]), angle


def net_motion(params):
    """The middle link's net motion over the run, in its frame at t = 0: (x, y) in total
    lengths and the rotation [rad] (GSP's body frame and units)."""
    traj = simulate(params)
    assert traj.status == "ok"
    (p0, a0), (p1, a1) = (middle_link_pose(traj.columns, r) for r in (0, -1))
    c, s = math.cos(a0), math.sin(a0)
    d = np.array([[c, s], [-s, c]]) @ (p1 - p0) / TOTAL_M
    return np.array([d[0], d[1], a1 - a0])


def polygon(vertices_beta, **more):
    """A one-cycle polygon run of the purcell scenario with vertices given in GSP's relative
    angles beta (alpha = pi - beta)."""
    vertices = [[math.pi - b for b in v] for v in vertices_beta]
    return scenario_params("purcell_square", {
        "drive.vertices_rad": vertices, "solver.t_end_s": 1.0, **TIGHT, **more})


@pytest.mark.parametrize("amplitude", [math.pi / 6, math.pi / 4, math.pi / 3])
def test_square_gaits_agree_with_geometric_system_plotter(amplitude):
    ours = net_motion(scenario_params("purcell_square", {
        "drive.amplitude_rad": amplitude, "solver.t_end_s": 1.0, **TIGHT}))
    reference = gsp.integrate_gait(gsp.square_gait(amplitude), with_cost=False).net_pose
    assert reference[0] > 0.01
    np.testing.assert_allclose(ours, reference, rtol=0, atol=1e-8 * reference[0] + 1e-12)


def polygon_reference(corners):
    """GSP's motion round the closed polygon ``corners`` (relative angles), one side per unit
    of time at constant rate, integrated by the reference."""
    closed = np.vstack([corners, corners[:1]])
    pieces = tuple(
        gsp.GaitPiece(float(k), float(k + 1),
                      lambda t, a=a, b=b, k=k: a + (b - a) * (t - k), lambda t, a=a, b=b: b - a)
        for k, (a, b) in enumerate(zip(closed[:-1], closed[1:])))
    return gsp.integrate_gait(gsp.Gait(pieces), with_cost=False).net_pose


def test_a_lopsided_polygon_agrees_with_geometric_system_plotter_in_x_y_and_theta():
    corners = np.array([[0.9, 0.2], [0.1, -0.7], [-0.6, -0.2], [-0.1, 0.8], [0.5, 0.6]])
    ours = net_motion(polygon(corners.tolist()))
    reference = polygon_reference(corners)
    assert np.min(np.abs(reference)) > 1e-3  # it turns and drifts sideways too
    np.testing.assert_allclose(ours, reference, rtol=0, atol=1e-8)


def test_small_squares_move_the_swimmer_in_proportion_to_their_area():
    small = [net_motion(scenario_params("purcell_square", {
        "drive.amplitude_rad": a, "solver.t_end_s": 1.0, **TIGHT}))[0] for a in (0.01, 0.02)]
    # Displacement = area x curvature + O(a^3) relative: doubling the side quadruples it.
    assert abs(small[1] / small[0] - 4.0) < 4.0 * 1e-3


def test_a_mirrored_gait_mirrors_the_motion():
    corners = [[0.9, 0.2], [0.1, -0.7], [-0.6, -0.2], [-0.1, 0.8]]
    forward = net_motion(polygon(corners))
    # Reflecting the body across its middle link's axis negates every relative angle.
    mirrored = net_motion(polygon([[-a, -b] for a, b in corners]))
    assert np.min(np.abs(forward)) > 1e-3
    np.testing.assert_allclose(mirrored, forward * np.array([1.0, -1.0, -1.0]), atol=1e-9)


def test_a_gait_run_backwards_undoes_the_motion():
    corners = [[0.9, 0.2], [0.1, -0.7], [-0.6, -0.2], [-0.1, 0.8]]
    x, y, th = net_motion(polygon(corners))
    back = net_motion(polygon([corners[0], *corners[:0:-1]]))
    # The backward loop's net motion is the inverse rigid motion g^-1.
    c, s = math.cos(th), math.sin(th)
    inverse = np.array([-(c * x + s * y), s * x - c * y, -th])
    np.testing.assert_allclose(back, inverse, atol=1e-9)


RECIPROCAL = [[0.8, 0.3], [-0.5, -0.7]]  # back and forth along one segment of shape space


def reciprocal(fluid, opening_share=0.25):
    """Three cycles of a reciprocal stroke, faster one way than the other."""
    params = polygon(RECIPROCAL, **{
        "drive.side_fractions": [opening_share, 1 - opening_share],
        "drive.timing": "smoothstep", "solver.t_end_s": 3.0, **fluid})
    return net_motion(params)


def test_scallop_theorem_in_newtonian_and_power_law_fluids_and_its_breaking_in_carreau():
    newtonian = reciprocal({})
    # The power law regularised at 1e-4 1/s, far below the swimmer's shear rates (~1e2 1/s).
    power = reciprocal({"fluid.law": "power_law", "fluid.n": 0.5, "fluid.lambda_s": 1e4})
    carreau = reciprocal({"fluid.law": "carreau", "fluid.n": 0.5, "fluid.lambda_s": 0.05})
    assert np.max(np.abs(newtonian)) < 1e-10
    assert np.max(np.abs(power)) < 1e-7
    assert np.max(np.abs(carreau)) > 1e-4
