"""Dense QP solvers with warm start behind one small interface: daqp and proxsuite.

Both solve ``min 0.5 x'Hx + g'x`` s.t. ``A x = b``, ``l <= C x <= u``, ``x_lo <= x <= x_hi``.
``benchmarks/bench_wbc.py`` compares them on the controller's problems (docs/paper-notes.md).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass

import daqp
import numpy as np
import proxsuite

from armswing.errors import ConfigError
from armswing.wbc.constraints import INFINITY
from armswing.wbc.solvers.reduced_qp import eliminate_equalities, expand_solution

DAQP_EQUALITY = 5
DAQP_ACTIVE = 1
DAQP_OPTIMAL = 1
DAQP_INFEASIBLE = -1
"""daqp's exit flag for a primal infeasible problem (a certificate, whatever the start)."""
_NO_BASIS = np.zeros(0, dtype=np.int64)
UNCONSTRAINED = "optimal: unconstrained minimizer feasible"
"""Status of a reduced solve that needed no solver call: no constraint is active."""
ACTIVE_SET_HELD = "optimal: last active set holds"
"""Status of a reduced solve that needed no solver call: the last tick's active set holds."""
_NO_SIDES = np.zeros(0)
_EMPTY_SENSE = np.zeros(0, dtype=np.int32)  # "no constraint active", of any length
PRIMAL_TOLERANCE = 1e-9
"""daqp's primal feasibility tolerance, also the compiled tick's for its KKT checks."""
INCONSISTENCY_TOLERANCE = 1e-9
"""Largest relative right-hand side left in redundant equality rows of a feasible QP."""


Stacked = tuple[np.ndarray, np.ndarray, np.ndarray]
"""``(rows, upper, lower)``: ``[A; C]``, ``[x_upper; b; upper]``, ``[x_lower; b; lower]``."""


@dataclass(slots=True)
class SolverResult:
    """What a solve gave: ``x`` (None on failure), success and a one-line status."""

    x: np.ndarray | None
    success: bool
    status: str
    iterations: int = 0
    infeasible: bool = False
    """The solver proved the problem infeasible (no start would solve it)."""


def _daqp_failure(flag: int, info: dict) -> SolverResult:
    """The result of a daqp solve that ended without a solution (``flag``: its exit flag)."""
    return SolverResult(
        None,
        False,
        f"daqp exitflag {flag}",
        int(info.get("iterations", 0)),
        infeasible=flag == DAQP_INFEASIBLE,
    )


class QpSolver(ABC):
    """A dense QP solver that warm-starts from its previous solve of the same shape."""

    name: str = "solver"

    @abstractmethod
    def solve(
        self,
        H: np.ndarray,
        g: np.ndarray,
        A: np.ndarray,
        b: np.ndarray,
        C: np.ndarray,
        lower: np.ndarray,
        upper: np.ndarray,
        x_lower: np.ndarray,
        x_upper: np.ndarray,
        stacked: Stacked | None = None,
    ) -> SolverResult:
        """Solve the QP (see module doc); never raises on a failed solve.

        ``stacked``, if given, is ``([A; C], [x_upper; b; upper], [x_lower; b; lower])``
        already in one piece (see :class:`~armswing.wbc.qp.QpProblem`), which a solver may
        use instead of stacking the blocks itself.
        """

    @abstractmethod
    def reset(self) -> None:
        """Forget the warm start."""


class DaqpSolver(QpSolver):
    """daqp (dual active set); warm start from the previous active set.

    With ``eliminate_equalities`` (the default) the equalities are removed first by variable
    reduction (:func:`armswing.wbc.solvers.reduced_qp.eliminate_equalities`): daqp then solves a
    smaller problem with inequalities only (for the standing QP of Purple, 28 variables
    instead of 46 and no equality rows), and ``x`` is expanded back. The solution is the
    same QP's (``tests/wbc/test_solvers.py``); only the arithmetic differs.

    Args:
        primal_tol: daqp's primal feasibility tolerance.
        iter_limit: daqp's iteration limit.
        eliminate_equalities: Solve the reduced problem (else daqp gets the equalities).
    """

    name = "daqp"

    def __init__(
        self,
        primal_tol: float = PRIMAL_TOLERANCE,
        iter_limit: int = 1000,
        eliminate_equalities: bool = True,
    ) -> None:
        self.primal_tol = primal_tol
        self.iter_limit = iter_limit
        self.eliminate_equalities = eliminate_equalities
        self._sense: np.ndarray | None = None
        self._working_sense: np.ndarray | None = None
        self._active: np.ndarray | None = None
        self._basic = _NO_BASIS
        self._reduced_sense: np.ndarray | None = None
        self.active_guess, self.active_sides = _NO_BASIS, _NO_SIDES

    def reset(self) -> None:
        self._sense = None
        self._active = None
        self._basic = _NO_BASIS
        self._reduced_sense = None
        self.active_guess, self.active_sides = _NO_BASIS, _NO_SIDES

    def solve(self, H, g, A, b, C, lower, upper, x_lower, x_upper, stacked=None):
        n, m_eq, m_in = H.shape[0], A.shape[0], C.shape[0]
        if stacked is None:
            rows = np.vstack((A, C)) if m_in else A
            bu = np.concatenate((x_upper, b, upper))
            bl = np.concatenate((x_lower, b, lower))
        else:
            rows, bu, bl = stacked
        if not self.eliminate_equalities or m_eq == 0:
            return self._daqp(H, g, rows, bu, bl, n, m_eq)
        try:
            reduced = eliminate_equalities(H, g, rows, bu, bl, m_eq, INFINITY, self._basic)
        except Exception as e:  # malformed input (shapes, dtypes)
            self.reset()
            return SolverResult(None, False, f"equality elimination raised {type(e).__name__}: {e}")
        result = self.solve_reduced(*reduced)
        if result.x is not None:
            basic, nonbasic, W, t = reduced[5:9]
            result.x = expand_solution(result.x, basic, nonbasic, W, t)
        return result

    @property
    def basis_valid(self) -> bool:
        """Whether a warm start exists for the basis of the last reduced solve."""
        return self._reduced_sense is not None

    def kernel_solution(
        self, x: np.ndarray, basic: np.ndarray, same_basis: bool, how: int
    ) -> SolverResult:
        """Record a reduced solve that the compiled tick settled without daqp; ``x`` is its
        solution, expanded to the full variables.

        ``how`` is :func:`~armswing.wbc.solvers.reduced_qp.active_set_solution`'s code: 2, the last
        active set still holds (it stays the guess and the warm start); 1, no constraint is
        active (both become empty).
        """
        if not same_basis:
            self._basic = basic.copy()
        if how == 1:
            self._reduced_sense = _EMPTY_SENSE
            self.active_guess, self.active_sides = _NO_BASIS, _NO_SIDES
            return SolverResult(x, True, UNCONSTRAINED, 0)
        return SolverResult(x, True, ACTIVE_SET_HELD, 0)

    def solve_reduced(
        self,
        Hr: np.ndarray,
        gr: np.ndarray,
        rows: np.ndarray,
        upper: np.ndarray,
        lower: np.ndarray,
        basic: np.ndarray,
        nonbasic: np.ndarray,
        W: np.ndarray,
        t: np.ndarray,
        residual: float,
        same_basis: bool,
    ) -> SolverResult:
        """Solve a reduced problem from :func:`~armswing.wbc.solvers.reduced_qp.eliminate_equalities`.

        The result's ``x`` is the reduced variable y (expand it with ``basic``, ``W``, ``t``).
        The warm start is kept when the basis is the previous one (the same reduced rows).
        """
        if not residual <= INCONSISTENCY_TOLERANCE:
            self.reset()
            return SolverResult(None, False, f"equalities inconsistent (residual {residual:.3g})")
        sense = self._reduced_sense
        if not same_basis or sense is None or sense.shape[0] != upper.shape[0]:
            # (also after an unconstrained solution: no constraint was active)
            # Another basis: the reduced constraints are other rows, so start cold.
            sense = np.zeros(upper.shape[0], dtype=np.int32)
            self._basic = basic.copy()
        try:
            x, _, flag, info = daqp.solve(
                Hr,
                gr,
                rows,
                upper,
                lower,
                sense,
                primal_tol=self.primal_tol,
                iter_limit=self.iter_limit,
            )
        except Exception as e:  # the wrapper raises on malformed input
            self.reset()
            return SolverResult(None, False, f"daqp raised {type(e).__name__}: {e}")
        if flag != DAQP_OPTIMAL or not math.isfinite(x.sum()):  # NaN/inf anywhere
            self.reset()
            return _daqp_failure(flag, info)
        # Warm start of the next solve: the constraints active at this solution (sense 1),
        # and the compiled tick's guess of the next active set (sides: +1 upper, -1 lower).
        lam = info["lam"]
        self._reduced_sense = (lam != 0.0).astype(np.int32)
        self.active_guess = np.flatnonzero(lam)
        self.active_sides = np.sign(lam[self.active_guess])
        return SolverResult(x, True, "optimal", info["iterations"])

    def _daqp(
        self,
        H: np.ndarray,
        g: np.ndarray,
        rows: np.ndarray,
        bu: np.ndarray,
        bl: np.ndarray,
        n: int,
        m_eq: int,
    ) -> SolverResult:
        """daqp on the stacked problem whose rows ``n : n + m_eq`` are equalities."""
        m = bu.shape[0]
        if self._sense is None or self._sense.shape[0] != m:
            self._sense = np.zeros(m, dtype=np.int32)
            self._sense[n : n + m_eq] = DAQP_EQUALITY
            self._working_sense = np.empty_like(self._sense)
            self._active = None
        sense = self._working_sense
        assert sense is not None
        np.copyto(sense, self._sense)
        if self._active is not None:
            sense[self._active] = DAQP_ACTIVE
        try:
            x, _, flag, info = daqp.solve(
                H, g, rows, bu, bl, sense, primal_tol=self.primal_tol, iter_limit=self.iter_limit
            )
        except Exception as e:  # the wrapper raises on malformed input
            self._active = None
            return SolverResult(None, False, f"daqp raised {type(e).__name__}: {e}")
        if flag != DAQP_OPTIMAL or not math.isfinite(x.sum()):  # NaN/inf anywhere
            self._active = None
            return _daqp_failure(flag, info)
        active = np.flatnonzero(info["lam"])
        self._active = active[(active < n) | (active >= n + m_eq)] if m_eq else active
        return SolverResult(x, True, "optimal", int(info["iterations"]))


class ProxsuiteSolver(QpSolver):
    """proxsuite ProxQP dense with box constraints; warm start from the previous result."""

    name = "proxsuite"

    def __init__(self, eps_abs: float = 1e-9, max_iter: int = 1000) -> None:
        self.eps_abs = eps_abs
        self.max_iter = max_iter
        self._qp: proxsuite.proxqp.dense.QP | None = None
        self._shape: tuple[int, int, int] | None = None

    def reset(self) -> None:
        self._qp = None
        self._shape = None

    def solve(self, H, g, A, b, C, lower, upper, x_lower, x_upper, stacked=None):
        shape = (H.shape[0], A.shape[0], C.shape[0])
        try:
            if self._qp is None or self._shape != shape:
                qp = proxsuite.proxqp.dense.QP(shape[0], shape[1], shape[2], True)
                qp.settings.eps_abs = self.eps_abs
                qp.settings.eps_rel = 0.0
                qp.settings.max_iter = self.max_iter
                qp.settings.verbose = False
                qp.init(H, g, A, b, C, lower, upper, x_lower, x_upper)
                qp.solve()
                # Warm start only once a previous result exists (proxsuite 0.8 segfaults
                # when WARM_START_WITH_PREVIOUS_RESULT is set before the first solve).
                qp.settings.initial_guess = (
                    proxsuite.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
                )
                self._qp, self._shape = qp, shape
            else:
                self._qp.update(H, g, A, b, C, lower, upper, x_lower, x_upper)
                self._qp.solve()
        except Exception as e:
            self.reset()
            return SolverResult(None, False, f"proxsuite raised {type(e).__name__}: {e}")
        info = self._qp.results.info
        x = np.array(self._qp.results.x)
        if info.status != proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED or not np.all(
            np.isfinite(x)
        ):
            self.reset()
            return SolverResult(None, False, f"proxsuite status {info.status}", int(info.iter))
        return SolverResult(x, True, "optimal", int(info.iter))


SOLVERS = ("daqp", "daqp_full", "proxsuite")
"""Solver names: daqp on the equality-reduced QP (default), daqp on the full QP, proxsuite."""


def make_solver(name: str) -> QpSolver:
    """A solver by name, one of :data:`SOLVERS`."""
    if name == "daqp":
        return DaqpSolver()
    if name == "daqp_full":
        return DaqpSolver(eliminate_equalities=False)
    if name == "proxsuite":
        return ProxsuiteSolver()
    expected = ", ".join(f"'{s}'" for s in SOLVERS)
    raise ConfigError(f"unknown QP solver '{name}': expected one of {expected}")
