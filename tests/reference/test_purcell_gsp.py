"""Checks of the Purcell three-link reference (tests/reference/purcell_gsp.py) on its own:
the lumped drag against resistive force theory point by point, geometric limits (small loops
move the body by the enclosed area times the total Lie bracket), the swimmer's symmetries,
time reversal and the scallop theorem."""

import numpy as np
import pytest

from tests.reference import purcell_gsp as pg

RNG = np.random.default_rng(20261213)
SHAPES = RNG.uniform(-2.5, 2.5, size=(6, 2))
SWAP = np.array([[0.0, 1.0], [1.0, 0.0]])

# A loop with no symmetry (off-centre, tilted ellipse), so that it turns the body and moves it
# sideways: the symmetry tests below then compare non-zero x, y and theta.
LOPSIDED = pg.mapped_gait(
    pg.gsp_fourier_gait((0.7, 0.4, 0.05, -0.03)),
    np.array([[1.0, 0.3], [-0.2, 0.9]]),
    offset=(0.5, -0.3),
)
SAMPLES = np.linspace(0.0, 2.0 * np.pi, 9)


def compose(g, h):
    """SE(2) product g h of poses (x, y, theta)."""
    c, s = np.cos(g[2]), np.sin(g[2])
    return np.array([g[0] + c * h[0] - s * h[1], g[1] + s * h[0] + c * h[1], g[2] + h[2]])


@pytest.mark.parametrize("n_points", [2, 5])
def test_lumped_link_drag_equals_rft_integrated_along_each_link(n_points):
    for shape in SHAPES:
        np.testing.assert_allclose(
            pg.pfaffian_lumped(shape), pg.pfaffian_rft(shape, n_points=n_points), atol=1e-14
        )


def test_a_different_rotational_drag_is_seen_by_the_rft_comparison():
    # GSP's first three-link model used L^3/8 instead of b_perp L^3/12 (per unit b_perp).
    legacy = pg.LEGACY_2016
    shape = SHAPES[0]
    diff = np.abs(pg.local_connection(shape, legacy) - pg.local_connection_rft(shape, legacy))
    assert diff.max() > 1e-3


def test_rft_points_lie_on_the_links_of_the_chain():
    for shape in SHAPES:
        poses = pg.link_poses(shape)
        for pose, link in zip(poses, pg.rft_links(shape)):
            centre = link.points @ link.weights / link.weights.sum()
            np.testing.assert_allclose(centre, pose[:2], atol=1e-15)
            np.testing.assert_allclose(link.tangent, [np.cos(pose[2]), np.sin(pose[2])])


def test_dissipation_metric_is_the_power_of_rft_point_by_point():
    for shape in SHAPES:
        rdot = RNG.normal(size=2)
        metric = pg.dissipation_metric(shape)
        np.testing.assert_allclose(metric, metric.T, atol=1e-15)
        assert np.all(np.linalg.eigvalsh(metric) > 0.0)
        np.testing.assert_allclose(
            rdot @ metric @ rdot, pg.dissipated_power_rft(shape, rdot), rtol=1e-12
        )


def test_link_pose_jacobians_are_derivatives_of_link_poses():
    step = 1e-6
    for shape in SHAPES[:3]:
        for j in range(2):
            e = np.zeros(2)
            e[j] = step
            fd = (pg.link_poses(shape + e) - pg.link_poses(shape - e)) / (2 * step)
            np.testing.assert_allclose(pg.link_pose_jacobians(shape)[:, :, j], fd, atol=1e-9)


def test_integrating_rft_force_balance_gives_the_same_motion_as_the_connection():
    gait = pg.gsp_fourier_gait(pg.GSP_MAX_EFFICIENCY_XV)
    lumped = pg.integrate_gait(gait, with_cost=False)
    rft = pg.integrate_gait(gait, connection=pg.local_connection_rft, with_cost=False)
    np.testing.assert_allclose(rft.net_pose, lumped.net_pose, atol=1e-11)


def test_small_square_displacement_is_area_times_total_lie_bracket():
    amplitudes = np.array([0.02, 0.04, 0.08])
    x = np.array(
        [pg.integrate_gait(pg.square_gait(a), with_cost=False).net_pose[0] for a in amplitudes]
    )
    exponent = np.polyfit(np.log(amplitudes), np.log(x), 1)[0]
    assert exponent == pytest.approx(2.0, abs=2e-3)
    # The square is clockwise: signed area -(2a)^2. The bracket is evaluated by differencing
    # the connection at the straight shape, independently of the reconstruction ODE.
    bracket_x = pg.total_lie_bracket(np.zeros(2))[0]
    assert x[0] / (-4.0 * amplitudes[0] ** 2) == pytest.approx(bracket_x, rel=1e-3)


def test_negating_both_joints_reflects_the_motion_across_the_body_axis():
    forward = pg.integrate_gait(LOPSIDED, sample_times=SAMPLES, with_cost=False).poses
    mirror = pg.integrate_gait(
        pg.mapped_gait(LOPSIDED, -np.eye(2)), sample_times=SAMPLES, with_cost=False
    ).poses
    assert np.abs(forward[-1]).min() > 1e-3  # the loop does move, turn and drift
    np.testing.assert_allclose(mirror, forward * [1.0, -1.0, -1.0], atol=1e-11)


def test_swapping_the_joints_reflects_the_motion_front_to_back():
    forward = pg.integrate_gait(LOPSIDED, sample_times=SAMPLES, with_cost=False).poses
    swapped = pg.integrate_gait(
        pg.mapped_gait(LOPSIDED, SWAP), sample_times=SAMPLES, with_cost=False
    ).poses
    np.testing.assert_allclose(swapped, forward * [-1.0, 1.0, -1.0], atol=1e-11)


def test_running_the_gait_backwards_undoes_the_cycle():
    forward = pg.integrate_gait(LOPSIDED, with_cost=False).net_pose
    backward = pg.integrate_gait(pg.reversed_gait(LOPSIDED), with_cost=False).net_pose
    np.testing.assert_allclose(compose(forward, backward), 0.0, atol=1e-11)
    square = pg.integrate_gait(pg.square_gait(np.pi / 4), with_cost=False).net_pose
    square_back = pg.integrate_gait(
        pg.reversed_gait(pg.square_gait(np.pi / 4)), with_cost=False
    ).net_pose
    assert square[0] > 0.01
    np.testing.assert_allclose(square_back[:2], -square[:2], atol=1e-11)


def test_reciprocal_stroke_gives_no_net_motion():
    gait = pg.line_gait([-0.9, 1.2], [1.1, 0.4])
    motion = pg.integrate_gait(gait, sample_times=np.array([np.pi, 2 * np.pi]), with_cost=False)
    assert np.abs(motion.poses[0]).max() > 1e-2  # it does move during the stroke
    np.testing.assert_allclose(motion.net_pose, 0.0, atol=1e-11)


@pytest.mark.parametrize(
    "gait",
    [
        pg.square_gait(np.pi / 3),
        pg.circle_gait(1.0),
        pg.gsp_fourier_gait(pg.GSP_MAX_DISPLACEMENT_XV),
    ],
    ids=["square", "circle", "gsp_max_displacement"],
)
def test_gaits_symmetric_through_the_straight_shape_swim_straight(gait):
    net = pg.integrate_gait(gait, with_cost=False).net_pose
    assert net[0] > 0.01
    np.testing.assert_allclose(net[1:], 0.0, atol=1e-11)


def test_metric_length_is_pacing_independent_and_energy_scales_with_speed():
    slow = pg.integrate_gait(pg.circle_gait(0.8, period=4.0 * np.pi))
    fast = pg.integrate_gait(pg.circle_gait(0.8, period=np.pi))
    np.testing.assert_allclose(slow.net_pose, fast.net_pose, atol=1e-11)
    assert slow.metric_length == pytest.approx(fast.metric_length, rel=1e-9)
    assert slow.dissipated_energy == pytest.approx(fast.dissipated_energy / 4.0, rel=1e-9)
    # on a circle the speed in the metric varies, so E T >= length^2 (Cauchy-Schwarz), not =
    assert slow.dissipated_energy * 4.0 * np.pi > slow.metric_length**2


@pytest.mark.slow
@pytest.mark.parametrize("params", [pg.GSP, pg.LEGACY_2016], ids=["current", "legacy_2016"])
def test_gsp_stored_gaits_rank_as_their_names_say(params):
    def efficiency(gait):
        motion = pg.integrate_gait(gait, params, metric_params=pg.GSP)
        return motion.net_pose[0], pg.gsp_efficiency(motion, gait.shape_at(0.0))

    disp_x, disp_eff = efficiency(pg.gsp_fourier_gait(pg.GSP_MAX_DISPLACEMENT_XV))
    eff_x, eff_eff = efficiency(pg.gsp_fourier_gait(pg.GSP_MAX_EFFICIENCY_XV))
    assert disp_x > eff_x
    assert eff_eff > disp_eff
    # and the efficient gait beats Purcell's square and a circle of a similar joint range
    assert eff_eff > efficiency(pg.square_gait(np.pi / 3))[1]
    assert eff_eff > efficiency(pg.circle_gait(1.4))[1]
