"""The microscallop written the straightforward way: NumPy and scipy ``solve_ivp``.

This is an independent implementation of the model of docs/physics.md, sharing no code with
the ``scallop`` package: the mass matrix and velocity terms are the paper's eqs. 17-21 typed
in, the fluid loads are eqs. 6-16 vectorised over the quadrature nodes, and the square-wave
torque is handled by integrating each stroke separately. It serves as the speed baseline of
the benchmarks and as the reference integrator of the tests.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

SIDE = np.array([1.0, -1.0])


class NumpyScallop:
    """The model for one set of parameters (a ``scallop.RunParams``: only its numbers are read)."""

    def __init__(self, params, nodes: int | None = None):
        g, f = params.geometry, params.fluid
        self.L = np.array([g.length_1_m, g.length_2_m])
        self.h = np.array([g.thickness_1_m, g.thickness_2_m])
        self.m = np.array([g.mass_1_kg, g.mass_2_kg])
        self.k = g.wave_number_per_m
        nodes = nodes or params.solver.quadrature_nodes
        xi, w = np.polynomial.legendre.leggauss(nodes)
        self.s = self.L[:, None] * (xi + 1) / 2
        self.ds = self.L[:, None] * w / 2
        log_aspect = np.log(4 * (self.L / 2) ** 2 / (self.h / 2) ** 2)
        self.b_par = 4 * np.pi * f.mu0_Pa_s / (log_aspect - 1)
        self.b_perp = 8 * np.pi * f.mu0_Pa_s / (log_aspect + 1)
        a = self.h / 2
        self.shear_per_speed = self.b_perp / (2 * np.sqrt(2) * a * np.pi * f.mu0_Pa_s)
        self.lam, self.n, self.beta = f.lambda_s, f.n, f.mu_inf_Pa_s / f.mu0_Pa_s

    def mass_matrix(self, q):
        """Coefficients of the accelerations in the paper's eqs. 17-21."""
        (m1, m2), (L1, L2) = self.m, self.L
        p1, p2 = q[2] + q[3] / 2, q[2] - q[3] / 2
        s1, s2, c1, c2 = np.sin(p1), np.sin(p2), np.cos(p1), np.cos(p2)
        M = np.empty((4, 4))
        M[0] = [m1 + m2, 0, -(m1 * L1 * s1 + m2 * L2 * s2) / 2, -(m1 * L1 * s1 - m2 * L2 * s2) / 4]
        M[1] = [0, m1 + m2, (m1 * L1 * c1 + m2 * L2 * c2) / 2, (m1 * L1 * c1 - m2 * L2 * c2) / 4]
        M[2] = [M[0, 2], M[1, 2], (m1 * L1**2 + m2 * L2**2) / 3, (m1 * L1**2 - m2 * L2**2) / 6]
        M[3] = [M[0, 3], M[1, 3], M[2, 3], (m1 * L1**2 + m2 * L2**2) / 12]
        return M

    def velocity_terms(self, q, qd):
        """Eqs. 17-21 with the accelerations set to zero (moved to the inertia side)."""
        (m1, m2), (L1, L2) = self.m, self.L
        th, al, thd, ald = q[2], q[3], qd[2], qd[3]
        p1, p2 = th + al / 2, th - al / 2
        w1, w2 = thd + ald / 2, thd - ald / 2
        cx = -(thd / 2) * (m1 * L1 * np.cos(p1) * w1 + m2 * L2 * np.cos(p2) * w2) \
             - (ald / 4) * (m1 * L1 * np.cos(p1) * w1 - m2 * L2 * np.cos(p2) * w2)
        cy = -(thd / 2) * (m1 * L1 * np.sin(p1) * w1 + m2 * L2 * np.sin(p2) * w2) \
             - (ald / 4) * (m1 * L1 * np.sin(p1) * w1 - m2 * L2 * np.sin(p2) * w2)
        xd, yd = qd[0], qd[1]
        S1, S2 = m1 * L1 * np.sin(p1), m2 * L2 * np.sin(p2)
        C1, C2 = m1 * L1 * np.cos(p1), m2 * L2 * np.cos(p2)
        ct = (thd * yd / 2) * (S1 + S2) + (thd * xd / 2) * (C1 + C2) \
             + (ald * yd / 4) * (S1 - S2) + (ald * xd / 4) * (C1 - C2) \
             - (yd / 2) * (S1 * w1 + S2 * w2) - (xd / 2) * (C1 * w1 + C2 * w2)
        ca = (thd * yd / 4) * (S1 - S2) + (thd * xd / 4) * (C1 - C2) \
             + (ald * yd / 8) * (S1 + S2) + (ald * xd / 8) * (C1 + C2) \
             - (yd / 4) * (S1 * w1 - S2 * w2) - (xd / 4) * (C1 * w1 - C2 * w2)
        return np.array([cx, cy, ct, ca])

    def fluid_force(self, q, qd):
        """Generalised fluid force (Q_x, Q_y, Q_theta, Q_alpha): eqs. 6-16 and 19."""
        phi = q[2] + SIDE * q[3] / 2
        phid = qd[2] + SIDE * qd[3] / 2
        c, s = np.cos(phi), np.sin(phi)
        u_par = (qd[0] * c + qd[1] * s)[:, None]
        u_perp = (-qd[0] * s + qd[1] * c)[:, None] + self.s * phid[:, None]
        u_gamma_sq = u_perp**2 + 2 * (self.b_par / self.b_perp)[:, None] ** 2 * u_par**2
        shear_sq = (self.lam * self.shear_per_speed[:, None]) ** 2 * u_gamma_sq
        r_c = (1 + shear_sq) ** ((self.n - 1) / 2)
        r = self.beta + (1 - self.beta) * r_c
        F_par = -r * self.b_par[:, None] * u_par * self.k
        F_perp = -r * self.b_perp[:, None] * u_perp * self.k
        f_par = self.L * np.sum(F_par * self.ds, axis=1)
        f_perp = self.L * np.sum(F_perp * self.ds, axis=1)
        tau = self.L * np.sum(self.s * F_perp * self.ds, axis=1)
        fx = f_par * c - f_perp * s
        fy = f_par * s + f_perp * c
        return np.array([fx.sum(), fy.sum(), tau.sum(), (tau[0] - tau[1]) / 2])

    def rhs(self, t, z, torque):
        q, qd = z[:4], z[4:]
        force = self.fluid_force(q, qd)
        force[3] += torque
        qdd = np.linalg.solve(self.mass_matrix(q), force - self.velocity_terms(q, qd))
        return np.concatenate([qd, qdd])


def strokes(period_s, opening_fraction, tau_open, tau_close, t_end_s):
    """(t_start, t_stop, torque) of each constant-torque stroke up to t_end."""
    out, t, k = [], 0.0, 0
    while t < t_end_s:
        for stop, torque in (((k + opening_fraction) * period_s, tau_open),
                             ((k + 1) * period_s, -tau_close)):
            stop = min(stop, t_end_s)
            if stop > t:
                out.append((t, stop, torque))
            t = stop
        k += 1
    return out


def simulate_numpy(params, tau_close_N_m, method="LSODA", rtol=None, atol=None, t_eval=None,
                   counts: dict | None = None):
    """Integrate stroke by stroke with ``solve_ivp``; returns (times, states (N, 8)).

    Tolerances default to the run's, with the absolute one scaled as scallop scales its state
    (link length for positions, 1 rad for angles). ``counts``, if given, receives the
    right-hand side evaluations and, without ``t_eval`` (then ``solve_ivp`` returns every
    step, and the steps do not depend on ``t_eval``), the steps."""
    model = NumpyScallop(params)
    solver, drive, ini = params.solver, params.drive, params.initial
    rtol = solver.rtol if rtol is None else rtol
    atol = solver.atol if atol is None else atol
    L = params.geometry.length_1_m
    atol_vec = atol * np.array([L, L, 1, 1, L, L, 1, 1])
    z = np.array([ini.x_m, ini.y_m, ini.theta_rad, ini.alpha_rad, 0, 0, 0, 0], dtype=float)
    times, states = [0.0], [z]
    for t0, t1, torque in strokes(drive.period_s, drive.opening_fraction, drive.tau_open_N_m,
                                  tau_close_N_m, solver.t_end_s):
        inside = None if t_eval is None else t_eval[(t_eval > t0) & (t_eval <= t1)]
        sol = solve_ivp(model.rhs, (t0, t1), z, method=method, rtol=rtol, atol=atol_vec,
                        args=(torque,), t_eval=inside)
        if not sol.success:
            raise RuntimeError(sol.message)
        if counts is not None:
            counts["evaluations"] = counts.get("evaluations", 0) + sol.nfev
            if t_eval is None:
                counts["steps"] = counts.get("steps", 0) + sol.t.size - 1
        z = sol.y[:, -1]
        if t_eval is None:
            times.append(t1)
            states.append(z)
        else:
            times.extend(sol.t)
            states.extend(sol.y.T)
    return np.array(times), np.array(states)
