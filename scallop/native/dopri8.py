"""diffrax's solve of one run, compiled by numba: Dopri8, the PID controller as the package
configures it, the switches as ``jump_ts``, saving by dense output, the collision event.

Each rule is diffrax's (0.7), read from its source and kept in its order so that the two
paths take the same steps (file and function named at each):

- ``_select_initial_step`` (step_size_controller/pid.py): a first step of 0.01 s (see
  FIRST_STEP);
- ``AbstractERK.step`` (solver/runge_kutta.py): 14 stages, first same as last; the stages
  are k_i = dt f_i; the first is evaluated afresh on the first step and after a jump; the
  solution is the last stage's point (the tableau's last row is b_sol), the error
  b_error . k, a NaN error counts as infinite;
- ``PIDController.adapt_step_size`` with pcoeff 0, icoeff 1, dcoeff 0 (the defaults): the
  RMS of err / (atol + rtol max(|y0|, |y1|)) < 1 keeps the step; the factor
  0.9 (1 / error)^(1/8) is held in [1, 10] after an accepted step and [0.2, 0.9] after a
  rejected one;
- ``ClipStepSizeController`` (step_size_controller/clip.py): a step ends one float before the
  next jump and the following one starts one float after it (``_bump_next_t0``), with the
  first stage evaluated again;
- ``loop`` (integrate.py): the end of the solve is reached exactly once within 100 floats
  (``_clip_to_end``); the saved instants of a step are read off its dense output
  (``_Dopri8Interpolation``: y0 + sum_i k_i s polyval(c_i, s)); the event function is
  evaluated after each step, a change of its sign ends the solve, and the instant is found
  by optimistix's ``Bisection`` (flip detected, rtol = atol = 1e-12, at most 256 steps) on
  that step's dense output; the saves after it are set to +inf;
- ``max_steps`` bounds all steps, accepted and rejected.

The tableau and the interpolation's coefficients are diffrax's own arrays (``tableau()``),
passed in, not copied here. Everything is allocated once per solve.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .call import kernel_call

#: Status codes of a solve (diffrax's RESULTS as the package reads them).
SUCCESSFUL, EVENT, MAX_STEPS, FAILED = 0, 1, 2, 3
#: Dopri8: stages and the order its error estimate is controlled at.
STAGES, ERROR_ORDER = 14, 8
#: The PID controller's defaults (diffrax.PIDController).
SAFETY, FACTOR_MIN, FACTOR_MAX = 0.9, 0.2, 10.0
#: optimistix.root_find's default step bound, and the package's bisection tolerances
#: (model.solve.event_of).
ROOT_MAX_STEPS, ROOT_RTOL, ROOT_ATOL = 256, 1e-12, 1e-12


def tableau():
    """(a (13, 13) lower rows padded with zeros, c (13,), b_error (14,), dense (14, 6)):
    diffrax's Dopri8 tableau and its interpolation's polynomial coefficients."""
    from diffrax._solver.dopri8 import _dopri8_tableau, _Dopri8Interpolation

    tab = _dopri8_tableau
    a = np.zeros((STAGES - 1, STAGES - 1))
    for i, row in enumerate(tab.a_lower):
        a[i, :row.size] = row
    return (a, np.asarray(tab.c, float), np.asarray(tab.b_error, float),
            np.asarray(_Dopri8Interpolation.eval_coeffs, float))


@njit(cache=True)
def _nextafter(x):
    """eqxi.nextafter: the next float up, the smallest normal after 0."""
    if x == 0.0:
        return 2.2250738585072014e-308
    return np.nextafter(x, np.inf)


@njit(cache=True)
def _prevbefore(x):
    if x == 0.0:
        return -2.2250738585072014e-308
    return np.nextafter(x, -np.inf)


@njit(cache=True)
def _maximum(a, b):
    """jnp.maximum: NaN if either is."""
    if a != a or b != b:
        return math.nan
    return a if a > b else b


@njit(cache=True)
def _minimum(a, b):
    if a != a or b != b:
        return math.nan
    return a if a < b else b


@njit(cache=True)
def _rms_scaled(x, y0, y1, rtol, atol):
    """RMS of x / (atol + rtol max(|y0|, |y1|)) (lineax's rms_norm of the scaled error)."""
    total = 0.0
    for i in range(x.size):
        r = x[i] / (atol + _maximum(abs(y0[i]), abs(y1[i])) * rtol)
        total += r * r
    return math.sqrt(total) / math.sqrt(x.size)


@njit(cache=True)
def _contains(ts, x):
    """Whether the sorted ``ts`` holds x."""
    i = np.searchsorted(ts, x)
    return i < ts.size and ts[i] == x


@njit(cache=True)
def _index_after(ts, t, hint):
    """The first index whose instant exceeds t (``_find_idx_with_hint``)."""
    i = hint
    while i < ts.size and ts[i] <= t:
        i += 1
    while i > 0 and ts[i - 1] > t:
        i -= 1
    return i


@njit(cache=True)
def _jump_at(ts, i):
    return math.inf if i >= ts.size else ts[i]


@njit(cache=True)
def _dense(t, t0, t1, y0, k, coeffs, out):
    """The step's dense output at t into out (``_Dopri8Interpolation.evaluate``)."""
    s = 0.0 if t0 == t1 else (t - t0) / (t1 - t0)
    n = y0.size
    for i in range(n):
        out[i] = 0.0
    for j in range(k.shape[0]):
        poly = 0.0
        for p in range(coeffs.shape[1]):
            poly = poly * s + coeffs[j, p]
        w = poly * s
        for i in range(n):
            out[i] += w * k[j, i]
    for i in range(n):
        out[i] = y0[i] + out[i]


#: The first step [s]. diffrax's ``_select_initial_step`` returns 0.01 for any term that is
#: not an ``ODETerm``, and ``diffeqsolve`` wraps every term in a ``WrapTerm`` before it asks:
#: Hairer's starting step is never taken (diffrax 0.7.2; ``tests/test_native.py`` checks it).
FIRST_STEP = 0.01


@njit(cache=True)
def _margin(margin, inputs, t, y, scratch):
    kernel_call(margin, 0, t, y, inputs, scratch)
    return scratch[0]


@njit(cache=True)
def _sign(x):
    if x > 0:
        return 1.0
    if x < 0:
        return -1.0
    return x  # 0 or NaN, as jnp.sign


@njit(cache=True)
def solve(field, margin, inputs, y0, t0, t1, save_ts, n_out, jump_ts, rtol, atol, max_steps,
          a, c, b_error, coeffs, first_step0, f_fsal0, made_jump0):
    """Integrate from (t0, y0) to t1 as diffrax does with the package's set-up
    (``model.solve.solve``), y in the integrator's units.

    ``field`` and ``margin`` are kernel addresses (``margin`` 0: no event), ``inputs`` the
    addresses of their input arrays; ``save_ts`` the saved instants, its first ``n_out`` one
    non-decreasing series, the rest another; ``jump_ts`` sorted (+inf padded). The solver's
    state (``first_step0``, ``f_fsal0``: a fresh solve's True and anything) and
    ``made_jump0`` (False) carry on from an earlier solve, as diffrax's continuation does.

    Returns (saved instants, saved states (+inf where not reached), final instant, final
    state, status, steps, and the solver's state and made_jump to carry on from)."""
    n = y0.size
    n_save = save_ts.size
    out_ts = np.full(n_save, np.inf)
    out_ys = np.full((n_save, n), np.inf)
    k = np.zeros((STAGES, n))
    y = y0.copy()
    y_step0 = np.empty(n)
    y_stage = np.empty(n)
    y_err = np.empty(n)
    f_fsal = f_fsal0.copy()
    f_stage = np.empty(n)
    tmp = np.empty(n)
    scratch = np.empty(1)
    event_k = np.zeros((STAGES, n))
    event_y0 = np.empty(n)

    # Controller and solver initialisation (diffeqsolve, ClipStepSizeController.init).
    t1_floor = t1
    for _ in range(100):
        t1_floor = _prevbefore(t1_floor)
    dt0 = FIRST_STEP
    jump_index = np.searchsorted(jump_ts, t0, side="right")
    tprev = t0
    tnext = _minimum(_prevbefore(_jump_at(jump_ts, jump_index)), t0 + dt0)
    tnext = _minimum(tnext, t1)
    first_step = first_step0
    made_jump = made_jump0
    status = SUCCESSFUL
    steps = 0
    save_end = (n_out, n_save)
    out_i = 0
    grid_i = n_out
    event_value = _margin(margin, inputs, t0, y, scratch) if margin != 0 else 1.0
    event_t0 = event_t1 = t0
    had_event = False

    while tprev < t1 and steps < max_steps:
        dt = tnext - tprev
        # --- one Dopri8 step from (tprev, y) to tnext ------------------------------------
        if first_step or made_jump:
            kernel_call(field, 0, tprev, y, inputs, f_stage)
            for i in range(n):
                k[0, i] = dt * f_stage[i]
        else:
            for i in range(n):
                k[0, i] = dt * f_fsal[i]
        for s in range(1, STAGES):
            row = s - 1
            for i in range(n):
                acc = 0.0
                for j in range(s):
                    acc += a[row, j] * k[j, i]
                y_stage[i] = y[i] + acc
            ti = tnext if c[row] == 1.0 else tprev + c[row] * dt
            kernel_call(field, 0, ti, y_stage, inputs, f_stage)
            for i in range(n):
                k[s, i] = dt * f_stage[i]
        # y_stage now holds the last stage's point, the step's solution; f_stage its field.
        nan_y = False
        for i in range(n):
            acc = 0.0
            for j in range(STAGES):
                acc += b_error[j] * k[j, i]
            y_err[i] = math.inf if acc != acc else acc
            if y_stage[i] != y_stage[i]:
                nan_y = True
        # --- PID control ------------------------------------------------------------------
        error = _rms_scaled(y_err, y, y if nan_y else y_stage, rtol, atol)
        keep = error < 1.0
        # A zero error (a field that vanishes) gives diffrax an infinite factor, clipped.
        inv = math.inf if error == 0.0 else 1.0 / error
        factor = SAFETY * inv ** (1.0 / ERROR_ORDER)
        lo, hi = (1.0, FACTOR_MAX) if keep else (FACTOR_MIN, SAFETY)
        factor = _minimum(_maximum(factor, lo), hi)
        next_t0 = tnext if keep else tprev
        next_t1 = next_t0 + dt * factor
        # --- stepping over the jumps (ClipStepSizeController) -----------------------------
        after = _nextafter(next_t0)
        jump_after = _contains(jump_ts, after)
        jump_here = _contains(jump_ts, next_t0)
        bumped = next_t0
        if jump_after:
            bumped = _nextafter(after)
        if jump_here:
            bumped = after
        next_t0 = bumped
        next_t1 = _maximum(_nextafter(next_t0), next_t1)
        jump_index = _index_after(jump_ts, next_t0, jump_index)
        next_t1 = _minimum(_prevbefore(_jump_at(jump_ts, jump_index)), next_t1)
        # --- book-keeping of the loop (diffrax's loop) ------------------------------------
        new_tprev = _minimum(next_t0, t1)
        if next_t1 > t1_floor:
            next_t1 = t1 if keep else new_tprev + 0.5 * (t1 - new_tprev)
        steps += 1
        if keep:
            # Saves inside this step, read off its dense output.
            for sub in range(2):
                idx = out_i if sub == 0 else grid_i
                end = save_end[sub]
                while idx < end and save_ts[idx] <= tnext:
                    _dense(save_ts[idx], tprev, tnext, y, k, coeffs, tmp)
                    out_ts[idx] = save_ts[idx]
                    for i in range(n):
                        out_ys[idx, i] = tmp[i]
                    idx += 1
                if sub == 0:
                    out_i = idx
                else:
                    grid_i = idx
            for i in range(n):
                y_step0[i] = y[i]
                y[i] = y_stage[i]
                f_fsal[i] = f_stage[i]
            first_step = False
            made_jump = jump_after or jump_here
            if margin != 0:
                value = _margin(margin, inputs, new_tprev, y, scratch)
                if _sign(value) != _sign(event_value):
                    had_event = True
                    event_t0, event_t1 = tprev, tnext
                    for i in range(n):
                        event_y0[i] = y_step0[i]
                        for j in range(STAGES):
                            event_k[j, i] = k[j, i]
                event_value = value
        tprev, tnext = new_tprev, next_t1
        if had_event:
            status = EVENT
            break

    t_final, y_final = tprev, y.copy()
    if had_event:
        t_final, ok = _bisect(margin, inputs, event_t0, event_t1, event_y0, event_k, coeffs,
                              tmp, scratch)
        if steps > 0:
            _dense(t_final, event_t0, event_t1, event_y0, event_k, coeffs, y_final)
        if not ok:
            status = FAILED
    # diffrax deletes the saves after the final instant.
    for idx in range(n_save):
        if out_ts[idx] > t_final:
            out_ts[idx] = np.inf
            for i in range(n):
                out_ys[idx, i] = np.inf
    if t0 == t1:
        for idx in range(n_save):
            out_ts[idx] = t0
            for i in range(n):
                out_ys[idx, i] = y_final[i]
    if status == SUCCESSFUL and tprev < t1:
        status = MAX_STEPS
    return out_ts, out_ys, t_final, y_final, status, steps, first_step, f_fsal, made_jump


@njit(cache=True)
def _bisect(margin, inputs, lower, upper, y0, k, coeffs, y, scratch):
    """optimistix's Bisection of the margin on the step's dense output over [lower,
    upper], from upper: (root, converged)."""
    t0, t1 = lower, upper
    _dense(lower, t0, t1, y0, k, coeffs, y)
    lower_value = _margin(margin, inputs, lower, y, scratch)
    _dense(upper, t0, t1, y0, k, coeffs, y)
    upper_value = _margin(margin, inputs, upper, y, scratch)
    flip = lower_value > upper_value
    t = upper
    for _ in range(ROOT_MAX_STEPS):
        _dense(t, t0, t1, y0, k, coeffs, y)
        value = _margin(margin, inputs, t, y, scratch)
        negative = flip != (value < 0)
        if negative:
            lower = t
        else:
            upper = t
        new_t = lower + 0.5 * (upper - lower)
        done = abs(lower - upper) < ROOT_ATOL + ROOT_RTOL * abs(t) and abs(value) < ROOT_ATOL
        t = new_t
        if not math.isfinite(t):
            return t, False
        if done:
            return t, True
    return t, False


@njit(cache=True)
def rows(kernel, mode, inputs, ts, ys, width):
    """Output group ``mode`` of the kernel at each row (ts[r], ys[r]): (rows, width)."""
    out = np.empty((ts.size, width))
    y = np.empty(ys.shape[1])
    for r in range(ts.size):
        for i in range(y.size):
            y[i] = ys[r, i]
        kernel_call(kernel, mode, ts[r], y, inputs, out[r])
    return out
