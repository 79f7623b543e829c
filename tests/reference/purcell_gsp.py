"""Purcell's three-link swimmer as GeometricSystemPlotter (GSP) models it, in NumPy + SciPy.

An independent reference (it does not import ``scallop``) for validating an N-link swimmer.
It follows GSP's ``sysf_three_link_lowRe`` (OSU-LRAM/GeometricSystemPlotter, master,
commit 6a54e1e): ``LowRE_local_connection`` -> ``LowRE_connection_discrete`` (lumped drag per
link, pulled back to the base frame by the adjoint) and ``LowRE_dissipation_metric`` ->
``LowRE_metric_discrete``, with the chain kinematics of ``N_link_chain``.

Conventions (all quantities dimensionless, as in GSP: lengths in units of the total body
length, drag in units of the parallel drag per unit length, times in the gait's own units)

* Three links of length 1/3 (GSP: ``linklengths = [1 1 1]`` scaled to ``length = 1``).
* Shape r = (alpha1, alpha2). alpha1 is the angle of the middle link relative to link 1,
  alpha2 the angle of link 3 relative to the middle link, both counter-clockwise positive
  (GSP's chain: each joint rotates the next link). In the middle link's frame link 1 points
  along -alpha1 and link 3 along +alpha2; alpha1 = alpha2 is a "C", alpha1 = -alpha2 an "S".
* Base frame: the middle link's centre and orientation (GSP ``baseframe = 'center'``, which
  for an odd number of links is the middle link). +x points along the middle link from link 1
  (tail) to link 3 (head).
* Drag per link of length L (GSP ``drag_coefficient = 1``, ``drag_ratio = 2``), acting on the
  link's body velocity (longitudinal, lateral, rotational about its centre):
  diag(b_par L, b_perp L, b_perp L^3 / 12) with b_par = 1, b_perp = 2. The rotational term is
  exactly the integral of lateral resistive force theory over the link,
  int_{-L/2}^{L/2} b_perp s^2 ds, so point-by-point RFT with b_perp / b_par = 2 reproduces
  this model exactly (see ``pfaffian_rft``).
* Sign of the connection: here the body velocity of the middle link is xi = A(r) r_dot.
  GSP stores the opposite sign (xi = -A_GSP r_dot, "classical" geometric mechanics).
* Reconstruction: g_dot = T_e L_g xi, g = (x, y, theta) the middle link's pose in the world
  frame, which is the middle link's frame at the start of the gait.
* GSP's cost for drag systems is the gait's length in the dissipation metric M(r),
  int sqrt(r_dot^T M r_dot) dt (units sqrt(power) x time, independent of pacing), and GSP's
  efficiency is the net displacement along x divided by that length (``solvedifffmincon``:
  ``f = -lineint/totalstroke``, ``totalstroke = cost`` for 'pathlength metric'). GSP measures
  the displacement in its minimum-perturbation coordinates, rotated by their angle at the start
  shape; for a start shape on the diagonal alpha1 = alpha2 that angle vanishes by the
  swimmer's front-back symmetry, so it is the middle link's x there (and the mean link axis).

Not part of GSP: ``pfaffian_rft`` (point-by-point RFT quadrature, an independent check of the
lumped connection) and ``LEGACY_2016`` (the hard-coded connection GSP's three-link system had
when the stored optimal gaits were committed, see below).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from scipy.integrate import solve_ivp

# --------------------------------------------------------------------------------------------
# Parameters


class SwimmerParams(NamedTuple):
    """Three equal links with lumped anisotropic drag (dimensionless, see module docstring)."""

    link_length: float = 1.0 / 3.0
    drag_par: float = 1.0  # longitudinal drag per unit length
    drag_perp: float = 2.0  # lateral drag per unit length (GSP drag_ratio = 2)
    # Rotational drag of a link about its centre; None means the RFT integral b_perp L^3 / 12.
    drag_rot: float | None = None


def rotational_drag(params: SwimmerParams) -> float:
    """Rotational drag coefficient of one link about its centre."""
    if params.drag_rot is not None:
        return params.drag_rot
    return params.drag_perp * params.link_length**3 / 12.0


GSP = SwimmerParams()

# The local connection of GSP's sysf_three_link_lowRe.m when the stored optimal gaits below
# were committed (a8f69b6, 2016-11-21; replaced by the N_link_chain model in c4a9b97,
# 2018-09-02), presumably the model they were optimised for: a hand-coded connection with links
# of 0.33 (total 0.99) and drag multipliers written with the HALF-length l = L/2,
# diag(k l, 2 k l, k l^3), k = 1. Per unit length that is b_par = 0.5, b_perp = 1 and a
# rotational drag L^3/8, 1.5 x the RFT value b_perp L^3/12. The connection depends only on the
# ratios, so it differs from the current one through the rotational drag (and the 1% shorter
# body). Its metric was NOT from these multipliers: it was continuous RFT along a unit-length
# backbone with joints at -+1/6 (LowRE_dissipation_metric_from_curvature_bases, b_par 1,
# b_perp 2), which is the current ``dissipation_metric`` with ``GSP``; so evaluate the 2016
# model as ``integrate_gait(gait, LEGACY_2016, metric_params=GSP)``.
LEGACY_2016 = SwimmerParams(link_length=0.33, drag_par=0.5, drag_perp=1.0, drag_rot=0.165**3)


# --------------------------------------------------------------------------------------------
# Kinematics in the middle link's frame


def link_poses(shape: np.ndarray, params: SwimmerParams = GSP) -> np.ndarray:
    """Rows (x, y, theta) of each link's centre and orientation in the middle link's frame."""
    a1, a2 = shape
    h = params.link_length / 2.0
    return np.array(
        [
            [-h - h * np.cos(a1), h * np.sin(a1), -a1],
            [0.0, 0.0, 0.0],
            [h + h * np.cos(a2), h * np.sin(a2), a2],
        ]
    )


def link_pose_jacobians(shape: np.ndarray, params: SwimmerParams = GSP) -> np.ndarray:
    """d(x, y, theta)_link / d(alpha1, alpha2) in the middle link's frame, shape (3 links, 3, 2)."""
    a1, a2 = shape
    h = params.link_length / 2.0
    jac = np.zeros((3, 3, 2))
    jac[0, :, 0] = [h * np.sin(a1), h * np.cos(a1), -1.0]
    jac[2, :, 1] = [-h * np.sin(a2), h * np.cos(a2), 1.0]
    return jac


def adjoint_inverse(pose: np.ndarray) -> np.ndarray:
    """Ad_{g^-1}: body velocity of a frame -> body velocity of the frame displaced by g.

    Same matrix as GSP's Adjinv(g) = TgLginv(g) TeRg(g).
    """
    x, y, th = pose
    c, s = np.cos(th), np.sin(th)
    return np.array([[c, s, x * s - y * c], [-s, c, y * s + x * c], [0.0, 0.0, 1.0]])


def link_body_jacobians(shape: np.ndarray, params: SwimmerParams = GSP) -> np.ndarray:
    """GSP's J_full: (middle-link body velocity, r_dot) -> each link's body velocity, (3, 3, 5)."""
    poses = link_poses(shape, params)
    jac = link_pose_jacobians(shape, params)
    full = np.zeros((3, 3, 5))
    for i in range(3):
        c, s = np.cos(poses[i, 2]), np.sin(poses[i, 2])
        to_link = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])  # TgLginv
        full[i, :, :3] = adjoint_inverse(poses[i])
        full[i, :, 3:] = to_link @ jac[i]
    return full


def link_drag_matrix(params: SwimmerParams = GSP) -> np.ndarray:
    """Positive drag matrix on a link's body velocity (longitudinal, lateral, rotational)."""
    length = params.link_length
    return np.diag([params.drag_par * length, params.drag_perp * length, rotational_drag(params)])


# --------------------------------------------------------------------------------------------
# Local connection and dissipation metric


def pfaffian_lumped(shape: np.ndarray, params: SwimmerParams = GSP) -> np.ndarray:
    """Net drag wrench on the body per unit (middle-link body velocity, r_dot), (3, 5).

    Rows: force x, force y (middle-link axes), torque about the middle link's centre; GSP's
    omega = sum_i Ad_{h_i^-1}^T D_i J_full_i (up to the overall sign of the drag).
    """
    full = link_body_jacobians(shape, params)
    poses = link_poses(shape, params)
    drag = link_drag_matrix(params)
    return -sum(adjoint_inverse(poses[i]).T @ drag @ full[i] for i in range(3))


class RftLink(NamedTuple):
    """Quadrature points of one link for point-by-point RFT, in the middle link's frame."""

    tangent: np.ndarray  # (2,) unit tangent, tail -> head
    points: np.ndarray  # (2, n) positions
    points_jacobian: np.ndarray  # (2, n, 2) d position / d (alpha1, alpha2)
    weights: np.ndarray  # (n,) arclength weights


def rft_links(shape: np.ndarray, params: SwimmerParams = GSP, n_points: int = 4) -> list[RftLink]:
    """Gauss-Legendre points along each link from explicit joint positions.

    Written from the geometry (joints at (-+L/2, 0) in the middle link's frame, outer links
    along angles -alpha1 and +alpha2), not from ``link_poses``, so it checks those too.
    """
    a1, a2 = shape
    length = params.link_length
    half = length / 2.0
    nodes, weights = np.polynomial.legendre.leggauss(n_points)
    sigma = (nodes + 1.0) * half  # arclength from the link's joint end (or tail), in [0, L]
    w = weights * half
    t1 = np.array([np.cos(a1), -np.sin(a1)])
    t3 = np.array([np.cos(a2), np.sin(a2)])
    jac1 = np.zeros((2, n_points, 2))
    jac1[:, :, 0] = np.array([np.sin(a1), np.cos(a1)])[:, None] * sigma
    jac3 = np.zeros((2, n_points, 2))
    jac3[:, :, 1] = np.array([-np.sin(a2), np.cos(a2)])[:, None] * sigma
    return [
        # link 1 runs backwards from joint 1 at (-L/2, 0)
        RftLink(t1, np.array([-half, 0.0])[:, None] - t1[:, None] * sigma, jac1, w),
        RftLink(
            np.array([1.0, 0.0]),
            np.vstack([sigma - half, np.zeros(n_points)]),
            np.zeros((2, n_points, 2)),
            w,
        ),
        # link 3 runs forwards from joint 2 at (L/2, 0)
        RftLink(t3, np.array([half, 0.0])[:, None] + t3[:, None] * sigma, jac3, w),
    ]


def _point_velocity_maps(link: RftLink) -> np.ndarray:
    """(n, 2, 5): velocity of each point per unit (vx, vy, omega, alpha1_dot, alpha2_dot)."""
    n = link.weights.size
    vel = np.zeros((n, 2, 5))
    vel[:, 0, 0] = 1.0
    vel[:, 1, 1] = 1.0
    vel[:, 0, 2] = -link.points[1]
    vel[:, 1, 2] = link.points[0]
    vel[:, :, 3:] = np.transpose(link.points_jacobian, (1, 0, 2))
    return vel


def _resistance(link: RftLink, params: SwimmerParams) -> np.ndarray:
    t = link.tangent
    n = np.array([-t[1], t[0]])
    return params.drag_par * np.outer(t, t) + params.drag_perp * np.outer(n, n)


def pfaffian_rft(shape: np.ndarray, params: SwimmerParams = GSP, n_points: int = 4) -> np.ndarray:
    """The same wrench map as ``pfaffian_lumped`` from point-by-point resistive force theory.

    Force density -(b_par t t^T + b_perp n n^T) v at Gauss-Legendre points along each link,
    force and torque about the middle link's centre summed (exact for n_points >= 2, the
    integrand being quadratic in arclength). There is no separate rotational drag:
    ``params.drag_rot`` is ignored, and RFT's own value is b_perp L^3 / 12.
    """
    wrench = np.zeros((3, 5))
    for link in rft_links(shape, params, n_points):
        force = -np.einsum("ij,njk->nik", _resistance(link, params), _point_velocity_maps(link))
        force *= link.weights[:, None, None]
        wrench[:2] += force.sum(axis=0)
        wrench[2] += (
            link.points[0][:, None] * force[:, 1] - link.points[1][:, None] * force[:, 0]
        ).sum(axis=0)
    return wrench


def dissipated_power_rft(
    shape: np.ndarray, shape_velocity: np.ndarray, params: SwimmerParams = GSP, n_points: int = 4
) -> float:
    """Power dissipated by point-by-point RFT, sum over points of v . (K v) ds.

    The body velocity comes from ``local_connection_rft``; an independent check of
    ``dissipation_metric``.
    """
    xi = local_connection_rft(shape, params) @ shape_velocity
    qdot = np.concatenate([xi, shape_velocity])
    power = 0.0
    for link in rft_links(shape, params, n_points):
        vel = _point_velocity_maps(link) @ qdot  # (n, 2)
        power += float(np.einsum("n,ni,ij,nj->", link.weights, vel, _resistance(link, params), vel))
    return power


def connection_from_pfaffian(pfaffian: np.ndarray) -> np.ndarray:
    """A with xi = A r_dot from the zero-net-wrench condition Omega_g xi + Omega_r r_dot = 0."""
    return -np.linalg.solve(pfaffian[:, :3], pfaffian[:, 3:])


def local_connection(shape: np.ndarray, params: SwimmerParams = GSP) -> np.ndarray:
    """Body-frame local connection of the middle link, xi = A(r) r_dot, (3, 2). A_GSP = -A."""
    return connection_from_pfaffian(pfaffian_lumped(shape, params))


def local_connection_rft(shape: np.ndarray, params: SwimmerParams = GSP) -> np.ndarray:
    """The local connection from ``pfaffian_rft`` (force/torque balance of RFT along links)."""
    return connection_from_pfaffian(pfaffian_rft(shape, params))


def dissipation_metric(shape: np.ndarray, params: SwimmerParams = GSP) -> np.ndarray:
    """GSP's power metric M(r): dissipated power is r_dot^T M r_dot, (2, 2)."""
    full = link_body_jacobians(shape, params)
    drag = link_drag_matrix(params)
    lift = np.vstack([local_connection(shape, params), np.eye(2)])  # r_dot -> (xi, r_dot)
    return sum((full[i] @ lift).T @ drag @ (full[i] @ lift) for i in range(3))


# --------------------------------------------------------------------------------------------
# Gaits


class GaitPiece(NamedTuple):
    """A stretch of a gait on which r(t) is smooth (so the integrator can step across it)."""

    t_start: float
    t_end: float
    shape: Callable[[float], np.ndarray]
    shape_velocity: Callable[[float], np.ndarray]


class Gait(NamedTuple):
    """A closed (or reciprocal) shape trajectory over one period, as smooth pieces."""

    pieces: tuple[GaitPiece, ...]

    @property
    def period(self) -> float:
        return self.pieces[-1].t_end - self.pieces[0].t_start

    def shape_at(self, t: float) -> np.ndarray:
        for piece in self.pieces:
            if t <= piece.t_end:
                return piece.shape(t)
        return self.pieces[-1].shape(t)


def square_gait(amplitude: float, period: float = 2.0 * np.pi) -> Gait:
    """Purcell's stroke: a square with corners (+-a, +-a), one joint moving at a time.

    Corners (a, a) -> (a, -a) -> (-a, -a) -> (-a, a) -> (a, a), each side at constant rate in
    a quarter period: clockwise in the (alpha1, alpha2) plane, starting from the "C" (a, a),
    the same sense and start as GSP's stored gaits.
    """
    a = amplitude
    corners = np.array([[a, a], [a, -a], [-a, -a], [-a, a], [a, a]])
    quarter = period / 4.0
    pieces = []
    for k in range(4):
        start, end = corners[k], corners[k + 1]
        t0 = k * quarter
        rate = (end - start) / quarter
        pieces.append(
            GaitPiece(
                t0,
                t0 + quarter,
                lambda t, s=start, r=rate, t0=t0: s + r * (t - t0),
                lambda t, r=rate: r,
            )
        )
    return Gait(tuple(pieces))


# GSP's stored optimal gaits for this system (UserFiles/GenericUser/Shape_Changes/
# shchf_LowRe_MaxDisplacement.m and shchf_LowRe_MaxEfficiency.m, unchanged since 2016-11-21):
# XV = [a1 b1 a3 b3 a5 b5], r(t) = Rot45 [a1 cos t' + a3 cos 3t' + a5 cos 5t';
#                                          b1 sin t' + b3 sin 3t' + b5 sin 5t'],  t' = -t,
# t in [0, 2 pi], Rot45 = sqrt(2)/2 [[1, -1], [1, 1]] (the a-axis is the "C" diagonal).
GSP_MAX_DISPLACEMENT_XV = (
    2.017955906441066,
    1.353385144748382,
    0.013112519773635,
    0.263823759269392,
    -0.031456173657342,
    -0.003626287235861,
)
GSP_MAX_EFFICIENCY_XV = (
    1.495398722861924,
    1.326600886340017,
    0.083253854456986,
    0.089227148110158,
    -0.034695750579259,
    -0.044759551791058,
)

_ROT45 = np.sqrt(2.0) / 2.0 * np.array([[1.0, -1.0], [1.0, 1.0]])


def gsp_fourier_gait(xv: tuple[float, ...], period: float = 2.0 * np.pi) -> Gait:
    """GSP's odd-harmonic ellipse family (strokedef in the shchf_LowRe_* files).

    GSP runs it over t in [0, 2 pi]; ``period`` rescales time only (displacement and metric
    length do not depend on pacing).
    """
    a = np.asarray(xv[0::2])  # a1, a3, a5
    b = np.asarray(xv[1::2])  # b1, b3, b5
    k = np.arange(1, 2 * len(a), 2)  # 1, 3, 5
    omega = 2.0 * np.pi / period

    def shape(t: float) -> np.ndarray:
        tp = -omega * t
        return _ROT45 @ np.array([a @ np.cos(k * tp), b @ np.sin(k * tp)])

    def shape_velocity(t: float) -> np.ndarray:
        tp = -omega * t
        return _ROT45 @ np.array([a @ (k * np.sin(k * tp)), -(b @ (k * np.cos(k * tp)))]) * omega

    return Gait((GaitPiece(0.0, period, shape, shape_velocity),))


def circle_gait(radius: float, period: float = 2.0 * np.pi) -> Gait:
    """A circle about the straight shape, in GSP's sense and start (clockwise, from the "C")."""
    return gsp_fourier_gait((radius, radius), period)


def line_gait(start: np.ndarray, end: np.ndarray, period: float = 2.0 * np.pi) -> Gait:
    """A reciprocal stroke: start -> end -> start along a straight line, smooth in time."""
    start, end = np.asarray(start, float), np.asarray(end, float)
    omega = 2.0 * np.pi / period

    def shape(t: float) -> np.ndarray:
        return start + (end - start) * (1.0 - np.cos(omega * t)) / 2.0

    def shape_velocity(t: float) -> np.ndarray:
        return (end - start) * omega * np.sin(omega * t) / 2.0

    return Gait((GaitPiece(0.0, period, shape, shape_velocity),))


def mapped_gait(gait: Gait, matrix: np.ndarray, offset: np.ndarray = (0.0, 0.0)) -> Gait:
    """The gait under an affine map r -> matrix r + offset of the shape plane."""
    m = np.asarray(matrix, float)
    b = np.asarray(offset, float)
    return Gait(
        tuple(
            GaitPiece(
                p.t_start,
                p.t_end,
                lambda t, f=p.shape: m @ f(t) + b,
                lambda t, f=p.shape_velocity: m @ f(t),
            )
            for p in gait.pieces
        )
    )


def reversed_gait(gait: Gait) -> Gait:
    """The gait run backwards in time from the same start shape."""
    t_end = gait.pieces[-1].t_end
    t_start = gait.pieces[0].t_start
    return Gait(
        tuple(
            GaitPiece(
                t_start + t_end - p.t_end,
                t_start + t_end - p.t_start,
                lambda t, f=p.shape: f(t_start + t_end - t),
                lambda t, f=p.shape_velocity: -f(t_start + t_end - t),
            )
            for p in reversed(gait.pieces)
        )
    )


# --------------------------------------------------------------------------------------------
# Reconstruction


class GaitMotion(NamedTuple):
    """Motion of the middle link over one period, started at the world origin."""

    net_pose: np.ndarray  # (x, y, theta) after one period, in the start frame of the middle link
    metric_length: float  # GSP's cost: int sqrt(r_dot^T M r_dot) dt
    dissipated_energy: float  # int r_dot^T M r_dot dt (depends on the pacing)
    times: np.ndarray  # sample times (the requested ones, else the piece ends)
    poses: np.ndarray  # (n, 3) poses at those times


def integrate_gait(
    gait: Gait,
    params: SwimmerParams = GSP,
    connection: Callable[[np.ndarray, SwimmerParams], np.ndarray] = local_connection,
    sample_times: np.ndarray | None = None,
    with_cost: bool = True,
    metric_params: SwimmerParams | None = None,
    rtol: float = 1e-11,
    atol: float = 1e-13,
) -> GaitMotion:
    """Integrate g_dot = T_e L_g A(r) r_dot (and GSP's cost) around the gait with solve_ivp.

    The connection uses ``params``; the dissipation metric uses ``metric_params`` (default the
    same). Each smooth piece of the gait is a separate solve, so corners are stepped exactly.
    """
    metric_params = params if metric_params is None else metric_params

    def rhs_for(piece: GaitPiece):
        def rhs(t: float, state: np.ndarray) -> np.ndarray:
            r = piece.shape(t)
            rdot = piece.shape_velocity(t)
            xi = connection(r, params) @ rdot
            c, s = np.cos(state[2]), np.sin(state[2])
            out = np.empty(5)
            out[0] = c * xi[0] - s * xi[1]
            out[1] = s * xi[0] + c * xi[1]
            out[2] = xi[2]
            if with_cost:
                power = float(rdot @ dissipation_metric(r, metric_params) @ rdot)
                out[3] = np.sqrt(max(power, 0.0))
                out[4] = power
            else:
                out[3:] = 0.0
            return out

        return rhs

    state = np.zeros(5)
    times, poses = [], []
    for piece in gait.pieces:
        t_eval = None
        if sample_times is not None:
            inside = (sample_times >= piece.t_start) & (sample_times <= piece.t_end)
            t_eval = np.asarray(sample_times)[inside]
        sol = solve_ivp(
            rhs_for(piece),
            (piece.t_start, piece.t_end),
            state,
            method="DOP853",
            rtol=rtol,
            atol=atol,
            t_eval=t_eval,
        )
        if not sol.success:
            raise RuntimeError(sol.message)
        if sample_times is None:
            times.append([piece.t_end])
            poses.append(sol.y[:3, -1:].T)
        else:
            times.append(sol.t)
            poses.append(sol.y[:3].T)
        state = sol.y[:, -1]
    return GaitMotion(
        net_pose=state[:3].copy(),
        metric_length=float(state[3]),
        dissipated_energy=float(state[4]),
        times=np.concatenate(times),
        poses=np.concatenate(poses),
    )


# --------------------------------------------------------------------------------------------
# Reported quantities


def mean_axis_offset(shape: np.ndarray) -> float:
    """Mean link orientation minus the middle link's: links at -alpha1, 0, +alpha2."""
    return (shape[1] - shape[0]) / 3.0


def displacement_in_mean_axes(net_pose: np.ndarray, start_shape: np.ndarray) -> np.ndarray:
    """Net (x, y) displacement in axes along / across the mean body axis at the start shape.

    With zero net rotation (any gait symmetric under r -> -r) every point of the body moves by
    the same vector per cycle, so this is also the displacement of the middle link's centre.
    """
    phi = mean_axis_offset(start_shape)
    c, s = np.cos(phi), np.sin(phi)
    x, y = net_pose[:2]
    return np.array([c * x + s * y, -s * x + c * y])


def gsp_efficiency(motion: GaitMotion, start_shape: np.ndarray) -> float:
    """GSP's efficiency: x displacement per cycle over the metric length of the gait."""
    return float(displacement_in_mean_axes(motion.net_pose, start_shape)[0] / motion.metric_length)


def se2_bracket(xi_a: np.ndarray, xi_b: np.ndarray) -> np.ndarray:
    """Lie bracket [xi_a, xi_b] of se(2) twists (vx, vy, omega), matrix commutator."""
    return np.array(
        [
            -xi_a[2] * xi_b[1] + xi_b[2] * xi_a[1],
            xi_a[2] * xi_b[0] - xi_b[2] * xi_a[0],
            0.0,
        ]
    )


def total_lie_bracket(
    shape: np.ndarray, params: SwimmerParams = GSP, step: float = 1e-5
) -> np.ndarray:
    """d1 A_2 - d2 A_1 + [A_1, A_2] at a shape (central differences).

    For g_dot = g A r_dot a small loop of signed (counter-clockwise positive) area S around the
    shape moves the body by this twist times S, to second order in the loop size.
    """
    e1, e2 = np.array([step, 0.0]), np.array([0.0, step])
    d1_a2 = local_connection(shape + e1, params)[:, 1] - local_connection(shape - e1, params)[:, 1]
    d2_a1 = local_connection(shape + e2, params)[:, 0] - local_connection(shape - e2, params)[:, 0]
    a = local_connection(shape, params)
    return (d1_a2 - d2_a1) / (2.0 * step) + se2_bracket(a[:, 0], a[:, 1])
