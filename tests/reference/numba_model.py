"""The microscallop as a compiled peer of the package: numba, no JAX, no allocation per step.

An independent implementation of the same equations, written the way one would by hand in a
compiled language, to measure what the package's diffrax run costs against a tight loop:

- the right-hand side works on scalars only: the mass matrix entry by entry, the 4 x 4 system
  M qddot = Q - c solved by eliminating x and y (whose block of M is m_total times the
  identity) and then the remaining 2 x 2 system by Cramer's rule; the fluid loads are one loop
  over the Gauss-Legendre nodes of each link, with the Carreau factor written in u_gamma^2;
- the integrator is Dormand and Prince's 5(4) pair with a PI step-size controller (Hairer's
  DOPRI5 constants), its dense output at the saved instants, and each constant-torque stroke
  integrated up to its end exactly, the next stroke re-evaluating the field at its start;
- the state is q, qdot and the running input work and fluid dissipation [J], with the
  absolute tolerance scaled per component as the package scales its state (link length,
  1 rad, drag energy b_perp k L^4 per second).

Only the numbers of a ``scallop.RunParams`` are read (duck-typed), so this module imports
nothing of the package. numba is a benchmark-only dependency (the ``bench`` extra).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .numpy_model import strokes

#: Dormand-Prince 5(4) tableau: nodes, stage coefficients, 5th-order weights, and the
#: difference of the 5th- and 4th-order weights (the error estimate).
C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
A = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1 / 5, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3 / 40, 9 / 40, 0.0, 0.0, 0.0, 0.0],
    [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0, 0.0],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0, 0.0],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0.0],
    [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84],
])
B = A[6].copy()
E = np.array([71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40])
#: Shampine's 4th-order dense output: y(t + x h) = y + h sum_i k_i sum_j P[i, j] x^(j+1).
P = np.array([
    [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
    [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
    [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408,
     701980252875 / 199316789632],
    [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
    [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
])
#: PI controller (Hairer, Norsett and Wanner, Solving ODEs I, section II.4; DOPRI5's values):
#: h_new = h err^-(0.2 - 0.75 BETA) err_prev^BETA / SAFETY, the factor kept in [0.2, 10].
BETA, SAFETY, FAC_MIN, FAC_MAX = 0.04, 0.9, 0.2, 10.0
DIM = 10


class Constants(NamedTuple):
    """Everything the right-hand side reads, per link where indexed [SI]."""

    length_m: np.ndarray  #: (2,)
    mass_kg: np.ndarray  #: (2,)
    b_par_Pa_s: np.ndarray  #: (2,) Newtonian drag coefficients along the link
    b_perp_Pa_s: np.ndarray  #: (2,) and across it
    wave_number_per_m: float
    s_m: np.ndarray  #: (2, k) distances of the quadrature nodes from the hinge
    ds_m: np.ndarray  #: (2, k) their weights
    par_weight: np.ndarray  #: (2,) 2 (b_par / b_perp)^2: u_gamma^2 = u_perp^2 + this u_par^2
    shear_sq_s2_per_m2: np.ndarray  #: (2,) (lambda gammadot / u_gamma)^2 [s^2/m^2]
    exponent: float  #: (n - 1) / 2
    beta: float  #: mu_inf / mu0


def constants(params, nodes: int | None = None) -> Constants:
    """The right-hand side's constants for ``params`` (eqs. 6-12 of the drag model)."""
    g, f = params.geometry, params.fluid
    length = np.array([g.length_1_m, g.length_2_m])
    thickness = np.array([g.thickness_1_m, g.thickness_2_m])
    xi, w = np.polynomial.legendre.leggauss(nodes or params.solver.quadrature_nodes)
    log_aspect = np.log(4 * (length / 2) ** 2 / (thickness / 2) ** 2)  # ln(4 l^2 / a^2)
    b_par = 4 * np.pi * f.mu0_Pa_s / (log_aspect - 1)
    b_perp = 8 * np.pi * f.mu0_Pa_s / (log_aspect + 1)
    shear_per_speed = b_perp / (2 * np.sqrt(2) * (thickness / 2) * np.pi * f.mu0_Pa_s)
    return Constants(
        length_m=length,
        mass_kg=np.array([g.mass_1_kg, g.mass_2_kg]),
        b_par_Pa_s=b_par,
        b_perp_Pa_s=b_perp,
        wave_number_per_m=float(g.wave_number_per_m),
        s_m=length[:, None] * (xi + 1) / 2,
        ds_m=length[:, None] * w / 2,
        par_weight=2 * (b_par / b_perp) ** 2,
        shear_sq_s2_per_m2=(f.lambda_s * shear_per_speed) ** 2,
        exponent=(f.n - 1) / 2,
        beta=f.mu_inf_Pa_s / f.mu0_Pa_s,
    )


def state_scale(c: Constants) -> np.ndarray:
    """(10,) the unit of each state component in the error norm, as the package's: link 1's
    length for positions and velocities, 1 rad, and b_perp k L^4 [J s] for the energies."""
    length = c.length_m[0]
    energy = c.b_perp_Pa_s[0] * c.wave_number_per_m * length**4
    return np.array([length, length, 1, 1, length, length, 1, 1, energy, energy])


@njit(cache=True)
def rhs(y, torque, c, dy):
    """dy/dt of y = (q, qdot, work, dissipated) under actuation ``torque`` [N m], into dy."""
    xd, yd, thd, ald = y[4], y[5], y[6], y[7]
    fx = fy = tau_sum = tau_diff = power = 0.0
    cx = cy = 0.0  # velocity terms: the centripetal pull of each plate on the hinge
    m02 = m03 = m12 = m13 = s_sum = s_diff = 0.0  # mass matrix couplings, built per link
    k = c.wave_number_per_m
    for i in range(2):
        side = 1.0 if i == 0 else -1.0
        phi = y[2] + side * y[3] / 2
        rate = thd + side * ald / 2
        cs, sn = math.cos(phi), math.sin(phi)
        u_par = xd * cs + yd * sn
        u_across = -xd * sn + yd * cs  # the hinge's velocity across the link
        b_par, b_perp = c.b_par_Pa_s[i], c.b_perp_Pa_s[i]
        weight_par, shear_sq = c.par_weight[i], c.shear_sq_s2_per_m2[i]
        r_int = r_perp_int = r_moment_int = r_perp_sq_int = 0.0  # integrals of R ds, ...
        for j in range(c.s_m.shape[1]):
            s = c.s_m[i, j]
            u_perp = u_across + s * rate
            u_gamma_sq = u_perp * u_perp + weight_par * u_par * u_par
            r = c.beta + (1.0 - c.beta) * (1.0 + shear_sq * u_gamma_sq) ** c.exponent
            r_ds = r * c.ds_m[i, j]
            r_int += r_ds
            r_perp_int += r_ds * u_perp
            r_moment_int += r_ds * u_perp * s
            r_perp_sq_int += r_ds * u_perp * u_perp
        length, mass = c.length_m[i], c.mass_kg[i]
        # Loads: width L times the integral of the force density -R b u k along the length.
        f_par = -length * k * b_par * u_par * r_int
        f_perp = -length * k * b_perp * r_perp_int
        tau = -length * k * b_perp * r_moment_int
        power += length * k * (b_par * u_par * u_par * r_int + b_perp * r_perp_sq_int)
        fx += f_par * cs - f_perp * sn
        fy += f_par * sn + f_perp * cs
        tau_sum += tau
        tau_diff += side * tau
        first, second = mass * length / 2, mass * length * length / 3
        m02 -= first * sn
        m03 -= side * first * sn / 2
        m12 += first * cs
        m13 += side * first * cs / 2
        s_sum += second
        s_diff += side * second
        pull = mass * length * rate * rate / 2
        cx -= pull * cs
        cy -= pull * sn
    total = c.mass_kg[0] + c.mass_kg[1]
    m22, m23, m33 = s_sum, s_diff / 2, s_sum / 4
    r0, r1, r2, r3 = fx - cx, fy - cy, tau_sum, tau_diff / 2 + torque
    # Eliminate xddot and yddot (rows 0 and 1: total * identity plus couplings), leaving the
    # Schur complement for (thetaddot, alphaddot), solved by Cramer's rule.
    a22 = m22 - (m02 * m02 + m12 * m12) / total
    a23 = m23 - (m02 * m03 + m12 * m13) / total
    a33 = m33 - (m03 * m03 + m13 * m13) / total
    g2 = r2 - (m02 * r0 + m12 * r1) / total
    g3 = r3 - (m03 * r0 + m13 * r1) / total
    det = a22 * a33 - a23 * a23
    th_dd = (g2 * a33 - a23 * g3) / det
    al_dd = (a22 * g3 - a23 * g2) / det
    dy[0], dy[1], dy[2], dy[3] = xd, yd, thd, ald
    dy[4] = (r0 - m02 * th_dd - m03 * al_dd) / total
    dy[5] = (r1 - m12 * th_dd - m13 * al_dd) / total
    dy[6], dy[7] = th_dd, al_dd
    dy[8] = torque * ald
    dy[9] = power


@njit(cache=True)
def _error_norm(err, y0, y1, rtol, atol):
    """RMS of err / (atol + rtol max(|y0|, |y1|)), the norm of the step-size controller."""
    total = 0.0
    for i in range(err.size):
        ratio = err[i] / (atol[i] + rtol * max(abs(y0[i]), abs(y1[i])))
        total += ratio * ratio
    return math.sqrt(total / err.size)


@njit(cache=True)
def _initial_step(y, f, torque, c, rtol, atol, work, fwork):
    """Hairer's starting step: a first-order guess, refined by a second derivative estimate."""
    zero = np.zeros(DIM)
    d0 = _error_norm(y, zero, y, rtol, atol)
    d1 = _error_norm(f, zero, y, rtol, atol)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    for i in range(DIM):
        work[i] = y[i] + h0 * f[i]
    rhs(work, torque, c, fwork)
    for i in range(DIM):
        fwork[i] -= f[i]
    d2 = _error_norm(fwork, zero, y, rtol, atol) / h0
    bound = max(d1, d2)
    h1 = max(1e-6, h0 * 1e-3) if bound <= 1e-15 else (0.01 / bound) ** 0.2
    return min(100 * h0, h1)


@njit(cache=True)
def integrate(y0, stroke_ends, stroke_torques, out_ts, rtol, atol, c):
    """DP5(4) from t = 0 through every stroke [stroke_ends[i-1], stroke_ends[i]] with its
    torque, saving at out_ts (sorted, in (0, t_end]) by dense output.

    Returns (saved states (len(out_ts), 10), accepted steps, rejected steps, field
    evaluations)."""
    stages = np.empty((7, DIM))
    y, y_new, work = y0.copy(), np.empty(DIM), np.empty(DIM)
    err = np.empty(DIM)
    out = np.empty((out_ts.size, DIM))
    rhs(y, stroke_torques[0], c, stages[0])
    h = _initial_step(y, stages[0], stroke_torques[0], c, rtol, atol, work, err)
    evaluations, accepted, rejected = 2, 0, 0
    err_prev, t, saved = 1e-4, 0.0, 0
    for stroke in range(stroke_ends.size):
        t_stop, torque = stroke_ends[stroke], stroke_torques[stroke]
        if stroke > 0:  # the torque jumps: the last stage of the previous step is stale
            rhs(y, torque, c, stages[0])
            evaluations += 1
        last_rejected = False
        while t < t_stop:
            wanted = h
            clipped = t + 1.01 * h >= t_stop  # land on the switch rather than just short of it
            if clipped:
                h = t_stop - t
            for s in range(1, 7):
                for i in range(DIM):
                    acc = 0.0
                    for j in range(s):
                        acc += A[s, j] * stages[j, i]
                    work[i] = y[i] + h * acc
                if s < 6:
                    rhs(work, torque, c, stages[s])
            for i in range(DIM):
                y_new[i] = work[i]  # row 6 of A is B: the last stage point is the solution
            rhs(y_new, torque, c, stages[6])
            evaluations += 6
            for i in range(DIM):
                acc = 0.0
                for j in range(7):
                    acc += E[j] * stages[j, i]
                err[i] = h * acc
            norm = _error_norm(err, y, y_new, rtol, atol)
            grow = norm ** (0.2 - 0.75 * BETA)
            if norm <= 1.0:
                factor = min(1.0 / FAC_MIN, max(1.0 / FAC_MAX, grow / err_prev**BETA / SAFETY))
                h_next = h / factor
                if last_rejected:
                    h_next = min(h_next, h)
                if clipped:  # a short last step says little about the next stroke's scale
                    h_next = max(h_next, wanted)
                t_new = t_stop if clipped else t + h
                while saved < out_ts.size and out_ts[saved] <= t_new:
                    if out_ts[saved] == t_new:
                        out[saved, :] = y_new
                        saved += 1
                        continue
                    x = (out_ts[saved] - t) / h
                    for i in range(DIM):
                        acc = 0.0
                        for j in range(7):
                            poly = 0.0
                            for p in range(3, -1, -1):
                                poly = (poly + P[j, p]) * x
                            acc += stages[j, i] * poly
                        out[saved, i] = y[i] + h * acc
                    saved += 1
                y[:] = y_new
                stages[0, :] = stages[6]
                t = t_new
                err_prev = max(norm, 1e-4)
                accepted += 1
                last_rejected = False
                h = h_next
            else:
                h = h / min(1.0 / FAC_MIN, grow / SAFETY)
                rejected += 1
                last_rejected = True
            if h < 1e-14 * max(1.0, t):
                raise RuntimeError("step size collapsed")
    return out, accepted, rejected, evaluations


class NumbaRun(NamedTuple):
    """A run of the compiled peer."""

    times_s: np.ndarray  #: (N,) 0, then the saved instants
    states: np.ndarray  #: (N, 10) q, qdot, work in, dissipated [SI]
    accepted: int  #: accepted steps
    rejected: int  #: rejected steps
    evaluations: int  #: right-hand side evaluations


def simulate_numba(params, tau_close_N_m: float, t_eval=None, rtol: float | None = None,
                   atol: float | None = None, nodes: int | None = None) -> NumbaRun:
    """Integrate the square-wave torque drive of ``params`` with the closing torque given.

    Tolerances default to the run's; ``t_eval`` (default: t_end only) are the saved instants
    after 0."""
    solver, drive, ini = params.solver, params.drive, params.initial
    c = constants(params, nodes)
    plan = strokes(drive.period_s, drive.opening_fraction, drive.tau_open_N_m, tau_close_N_m,
                   solver.t_end_s)
    ends = np.array([stop for _, stop, _ in plan])
    torques = np.array([torque for _, _, torque in plan])
    out_ts = np.array([solver.t_end_s]) if t_eval is None else np.asarray(t_eval, float)
    out_ts = out_ts[out_ts > 0]
    y0 = np.zeros(DIM)
    y0[:4] = (ini.x_m, ini.y_m, ini.theta_rad, ini.alpha_rad)
    atol_vec = (solver.atol if atol is None else atol) * state_scale(c)
    out, accepted, rejected, evaluations = integrate(
        y0, ends, torques, out_ts, solver.rtol if rtol is None else rtol, atol_vec, c)
    return NumbaRun(np.concatenate([[0.0], out_ts]), np.vstack([y0, out]),
                    accepted, rejected, evaluations)


def hinge_displacement_m(run: NumbaRun) -> float:
    """Distance from the hinge's start to its end [m]."""
    return float(np.hypot(*(run.states[-1, :2] - run.states[0, :2])))
