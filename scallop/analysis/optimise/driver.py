"""The one optimisation driver: multi-start SLSQP on a problem's variables, scaled to [0, 1] by
their bounds where they have bounds, with explicit inequality constraints and their
Jacobians; every iteration logged as an ``Iteration``; the best feasible end wins.

A problem (``Problem``) names its variables and their bounds, evaluates a point with
derivatives (``Evaluation``: the objective maximised, the constraints, each >= 0 when
feasible, and their gradients by the variables in SI) and offers its default starts. The
stroke of the torque-driven scallop (``stroke.StrokeProblem``) and the imposed gait of an
overdamped chain (``gait.GaitProblem``) are its users. No JAX here.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import ClassVar, NamedTuple, Protocol

import numpy as np

from ...core.errors import SimulationError

#: SLSQP's stopping tolerance on the objective scaled to 1 at the start: 1e-10 stops within
#: 1e-9 relative of the optimum (the gait), at a KKT residual of about 1e-6.
FTOL = 1e-10
#: A constraint counts as met down to -FEASIBLE_TOL (SLSQP meets them to about 1e-10).
FEASIBLE_TOL = 1e-8
#: A constraint, or a scaled variable's distance to its bound, within ACTIVE_TOL of zero is
#: active in ``kkt_residual``.
ACTIVE_TOL = 1e-6


class Evaluation(NamedTuple):
    """One point of a problem: the objective and the constraints with their derivatives by
    the variables (in the variables' SI units)."""

    values: np.ndarray  #: (n,) the variables [SI]
    objective: float  #: the quantity maximised
    objective_gradient: np.ndarray  #: (n,)
    constraints: np.ndarray  #: (m,) each >= 0 when feasible
    constraint_jacobian: np.ndarray  #: (m, n)
    metrics: dict[str, float]  #: what the problem reports of the point, by name
    metric_gradients: dict[str, np.ndarray]  #: each metric's (n,) gradient, where known


class Problem(Protocol):
    """What the driver needs of a problem."""

    KIND: ClassVar[str]  #: 'stroke' or 'gait': names the pipeline's report of it
    max_iterations: int  #: SLSQP iterations per start

    @property
    def variable_names(self) -> tuple[str, ...]: ...

    def variable_bounds(self) -> np.ndarray:
        """(n, 2) lower and upper bound of each variable [SI]; (-inf, inf) where none."""

    def evaluate(self, values: Sequence[float]) -> Evaluation: ...

    def start_values(self) -> list[np.ndarray]:
        """The default starts [SI]."""

    def named_constraints(self, ev: Evaluation) -> dict[str, float]:
        """The constraints summarised for the history (a few named margins)."""

    def describe(self, ev: Evaluation) -> dict[str, float]:
        """Further columns of a start's end in the starts table."""


class Scaling(NamedTuple):
    """The driver's variables: u = (x - lower) / (upper - lower) in [0, 1] where a variable
    has bounds, u = x where it has none."""

    lower: np.ndarray  #: (n,) 0 where unbounded
    span: np.ndarray  #: (n,) upper - lower; 1 where unbounded
    bounded: np.ndarray  #: (n,) bool

    @classmethod
    def of(cls, problem: Problem) -> Scaling:
        bounds = np.asarray(problem.variable_bounds(), float).reshape(-1, 2)
        finite = np.isfinite(bounds)
        if np.any(finite[:, 0] != finite[:, 1]):
            raise ValueError("a variable is bounded on one side only: the driver scales "
                             "bounded variables to [0, 1] and needs both bounds")
        bounded = finite[:, 0]
        if np.any(bounds[bounded, 1] <= bounds[bounded, 0]):
            raise ValueError("a variable's upper bound is not above its lower bound")
        lower = np.where(bounded, bounds[:, 0], 0.0)
        return cls(lower, np.where(bounded, bounds[:, 1] - bounds[:, 0], 1.0), bounded)

    def to_scaled(self, values: Sequence[float]) -> np.ndarray:
        x = np.asarray(values, float)
        return np.where(self.bounded, (x - self.lower) / self.span, x)

    def from_scaled(self, u: Sequence[float]) -> np.ndarray:
        u = np.asarray(u, float)
        return np.where(self.bounded, self.lower + u * self.span, u)

    def clip(self, u: np.ndarray) -> np.ndarray:
        """``u`` within the unit box where bounded (SLSQP may step outside by rounding)."""
        return np.where(self.bounded, np.clip(u, 0.0, 1.0), u)

    def gradient(self, by_values: np.ndarray) -> np.ndarray:
        """A gradient (n,) or Jacobian (m, n) by the variables, by the scaled variables."""
        return np.asarray(by_values, float) * self.span

    def slsqp_bounds(self) -> list[tuple[float | None, float | None]] | None:
        if not np.any(self.bounded):
            return None
        return [(0.0, 1.0) if b else (None, None) for b in self.bounded]


def kkt_residual(problem: Problem, ev: Evaluation, tol: float = ACTIVE_TOL) -> float:
    """First-order optimality at ``ev``: the projected gradient, the smallest
    |grad f + sum_i lambda_i grad g_i| over lambda_i >= 0 of the active constraints g_i >= 0
    (those within ``tol`` of zero, and the bounds a scaled variable is within ``tol`` of),
    divided by max(|grad f|, |f|), in the driver's scaled variables. Zero at a KKT point.

    Why this quantity: at a maximum under g >= 0 every ascent direction of f is blocked by an
    active constraint, so grad f is a non-negative combination of the active -grad g_i; what
    no such combination absorbs is the first-order gain still open along the feasible set.
    Relative, so that the stroke and the gait problems report the same dimensionless number:
    divided by |grad f| it reads 1 at an interior point with nothing to balance the gradient;
    |f| takes over where the gradient itself vanishes, at an interior optimum, where |grad f|
    is rounding (1e-6 |f| at the Newtonian fluid's most efficient backward square wave) and
    divided by itself would read 1. In the scaled variables (the unit box where bounded) the
    gradient is the gain per whole range of each variable, and per radian for the gait's
    unbounded Fourier coefficients."""
    from scipy.optimize import nnls

    scaling = Scaling.of(problem)
    u = scaling.to_scaled(ev.values)
    grad = scaling.gradient(ev.objective_gradient)
    jacobian = scaling.gradient(np.asarray(ev.constraint_jacobian).reshape(-1, u.size))
    eye = np.eye(u.size)
    normals = [row for g, row in zip(ev.constraints, jacobian) if g <= tol]
    normals += [eye[i] for i in range(u.size) if scaling.bounded[i] and u[i] <= tol]
    normals += [-eye[i] for i in range(u.size) if scaling.bounded[i] and u[i] >= 1 - tol]
    scale = max(float(np.linalg.norm(grad)), abs(ev.objective), 1e-300)
    if not normals:
        return float(np.linalg.norm(grad) / scale)
    # min |A lambda - b| over lambda >= 0, A's columns the normals grad g_i, b = -grad f
    _, residual = nnls(np.array(normals).T, -grad)
    return float(residual / scale)


class Iteration(NamedTuple):
    """One logged SLSQP iteration (the history's row type)."""

    start: int  #: index of the start
    iteration: int  #: 1, 2, ... within the start
    objective: float
    min_constraint: float  #: the least constraint (>= 0 when feasible)
    step: float  #: |u - u_previous| in the driver's scaled variables
    values: dict[str, float]  #: the variables [SI]
    constraints: dict[str, float]  #: the problem's named constraints
    metrics: dict[str, float]  #: the problem's metrics

    def row(self) -> dict[str, float]:
        """The history table's columns: the numbers, the constraints, the variables and
        the metrics (``metric_<name>``)."""
        return {"start": self.start, "iteration": self.iteration, "objective": self.objective,
                "min_constraint": self.min_constraint, **self.constraints, "step": self.step,
                **self.values, **{f"metric_{k}": v for k, v in self.metrics.items()}}


class Start(NamedTuple):
    """Where one start went (the starts table's row type)."""

    start: int
    start_objective: float  #: nan if the start could not be evaluated
    objective: float  #: at the end; nan if a simulation failed
    feasible: bool
    success: bool  #: SLSQP's own verdict
    message: str
    iterations: int
    kkt_residual: float  #: at the end (``kkt_residual``)
    start_values: dict[str, float]  #: [SI]
    values: dict[str, float]  #: the end [SI]; empty if a simulation failed
    details: dict[str, float]  #: the problem's ``describe`` of the end

    def row(self) -> dict[str, object]:
        return {"start": self.start, "start_objective": self.start_objective,
                "objective": self.objective, "feasible": self.feasible,
                "success": self.success, "message": self.message,
                "iterations": self.iterations, "kkt_residual": self.kkt_residual,
                **self.details, **{f"start_{k}": v for k, v in self.start_values.items()},
                **self.values}


class Optimum(NamedTuple):
    """The best feasible end of every start, and how the search went."""

    problem: Problem
    evaluation: Evaluation  #: at the optimum
    history: list[Iteration]  #: every iteration of every start
    starts: list[Start]  #: one per start
    kkt_residual: float  #: at the optimum (``kkt_residual``)
    details: dict[str, float]  #: the problem's ``describe`` of the optimum

    @property
    def values(self) -> dict[str, float]:
        """The optimal variables by name [SI]."""
        return dict(zip(self.problem.variable_names, map(float, self.evaluation.values)))


def optimise(problem: Problem, starts: Sequence[Sequence[float]] | None = None,
             progress: Callable[[Iteration], None] | None = None,
             max_iterations: int | None = None) -> Optimum:
    """Maximise the problem's objective from each start (variables [SI]; default: the
    problem's own) by SLSQP in the scaled variables, the objective divided by its magnitude
    at the start; the best feasible end wins. ``progress`` receives each iteration as it is
    logged. A start whose simulation fails (``SimulationError``) is recorded as failed; if
    no start ends feasible, SimulationError."""
    from scipy.optimize import minimize

    scaling = Scaling.of(problem)
    names = problem.variable_names
    starts = problem.start_values() if starts is None else starts
    maxiter = problem.max_iterations if max_iterations is None else max_iterations
    cache: dict[bytes, tuple[Evaluation, np.ndarray, np.ndarray]] = {}

    def at(u) -> tuple[Evaluation, np.ndarray, np.ndarray]:
        """The evaluation at u, its objective gradient and constraint Jacobian by u."""
        u = scaling.clip(np.asarray(u, float))
        key = u.tobytes()
        if key not in cache:
            ev = problem.evaluate(scaling.from_scaled(u))
            jacobian = np.asarray(ev.constraint_jacobian).reshape(-1, u.size)
            cache[key] = (ev, scaling.gradient(ev.objective_gradient),
                          scaling.gradient(jacobian))
        return cache[key]

    def named(values) -> dict[str, float]:
        return dict(zip(names, map(float, values)))

    history: list[Iteration] = []
    rows: list[Start] = []
    best: Evaluation | None = None
    for index, start in enumerate(starts):
        u0 = scaling.to_scaled(start)
        state = {"iteration": 0, "previous": u0, "start_objective": math.nan}

        def log(u, start=index, state=state):
            ev = at(u)[0]
            state["iteration"] += 1
            row = Iteration(start, state["iteration"], ev.objective,
                            float(np.min(ev.constraints)),
                            float(np.linalg.norm(np.asarray(u) - state["previous"])),
                            named(ev.values), problem.named_constraints(ev), dict(ev.metrics))
            state["previous"] = np.asarray(u, float).copy()
            history.append(row)
            if progress is not None:
                progress(row)

        try:
            state["start_objective"] = at(u0)[0].objective
            scale = abs(state["start_objective"]) or 1.0
            result = minimize(
                lambda u, s=scale: (-at(u)[0].objective / s, -at(u)[1] / s),
                u0, jac=True, method="SLSQP", bounds=scaling.slsqp_bounds(),
                constraints=[{"type": "ineq", "fun": lambda u: at(u)[0].constraints,
                              "jac": lambda u: at(u)[2]}],
                options={"maxiter": maxiter, "ftol": FTOL}, callback=log)
            end = at(result.x)[0]
        except SimulationError as err:
            rows.append(Start(index, state["start_objective"], math.nan, False, False,
                              f"simulation failed: {err}", state["iteration"], math.nan,
                              named(start), {}, {}))
            continue
        feasible = bool(np.all(end.constraints >= -FEASIBLE_TOL))
        rows.append(Start(index, state["start_objective"], end.objective, feasible,
                          bool(result.success), str(result.message), int(result.nit),
                          kkt_residual(problem, end), named(start), named(end.values),
                          problem.describe(end)))
        if feasible and (best is None or end.objective > best.objective):
            best = end
    if best is None:
        raise SimulationError("no start reached a feasible point")
    return Optimum(problem, best, history, rows, kkt_residual(problem, best),
                   problem.describe(best))
