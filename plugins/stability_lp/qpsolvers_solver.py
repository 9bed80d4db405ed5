"""Any LP/QP backend that qpsolvers has installed (plugin ``lp``, param ``solver``).

qpsolvers is one front for piqp, HiGHS, Clarabel, OSQP, ProxQP...: the same LP goes to
whichever backend is named, and the core checks every answer the same way (constraint
violation against ``accuracy``, then the verdict). piqp, the default, keeps its own warm
native path (the ``piqp`` plugin's solve): qpsolvers' generic call is slower for it
(``docs/stability.md``). qpsolvers is imported only when another backend is named, since
importing it imports every backend it finds.
"""

from __future__ import annotations

import time
from typing import Any, ClassVar

import numpy as np
from pydantic import Field, ValidationInfo, field_validator
from scipy.sparse import csc_matrix

from p2p_core.physics.lp import LinearProgram, LPSolution
from p2p_plugins.stability_lp.base import LpParams, LpStability
from p2p_plugins.stability_lp.piqp_solver import PiqpParams, PiqpStability

DIRECT = "piqp"
OptionValue = bool | int | float | str
# The piqp plugin's own settings: what ``options`` may hold on piqp's direct path.
PIQP_OPTIONS = tuple(sorted(set(PiqpParams.model_fields) - set(LpParams.model_fields)))


def installed_backends() -> list[str]:
    """qpsolvers' installed backends (``qpsolvers.available_solvers``), sorted."""
    import qpsolvers  # imports every backend it finds: only when asked

    return sorted(qpsolvers.available_solvers)


class QpsolversParams(LpParams):
    solver: str = Field(
        default=DIRECT,
        description="a backend in qpsolvers.available_solvers (piqp, highs, clarabel, osqp, "
                    "proxqp...); piqp runs on its own native API unless piqp_direct is off")
    piqp_direct: bool = Field(
        default=True,
        description="solver piqp: piqp's native API (fast); off: through qpsolvers like "
                    "any other backend")
    options: dict[str, OptionValue] = Field(
        default_factory=dict,
        description="the backend's own settings, passed as they are (highs: time_limit, "
                    "primal_feasibility_tolerance...; piqp: " + ", ".join(PIQP_OPTIONS) + ")")

    @field_validator("solver")
    @classmethod
    def _installed(cls, name: str) -> str:
        if name == DIRECT:  # a dependency of p2p: always there, no need to import qpsolvers
            return name
        installed = installed_backends()
        if name not in installed:
            raise ValueError(f"qpsolvers has no installed backend {name!r} "
                             f"(installed: {', '.join(installed) or 'none'})")
        return name

    @field_validator("options")
    @classmethod
    def _piqp_options_known(cls, options: dict[str, OptionValue], info: ValidationInfo
                            ) -> dict[str, OptionValue]:
        """On piqp's direct path the options are the piqp plugin's settings, checked by its
        model here; other backends take theirs unchecked (qpsolvers passes them on)."""
        direct = info.data.get("solver") == DIRECT and info.data.get("piqp_direct", True)
        unknown = sorted(set(options) - set(PIQP_OPTIONS))
        if direct and unknown:
            raise ValueError(f"{', '.join(unknown)}: not piqp settings "
                             f"(known: {', '.join(PIQP_OPTIONS)})")
        if direct:
            PiqpParams.model_validate(options)
        return options

    @property
    def uses_direct_piqp(self) -> bool:
        return self.solver == DIRECT and self.piqp_direct


class QpsolversStability(LpStability):
    """Stability LP solved by the qpsolvers backend named in ``params.solver`` (plugin ``lp``)."""

    name: ClassVar[str] = "lp"
    Params: ClassVar[type[LpParams]] = QpsolversParams
    params: QpsolversParams

    def __init__(self, params: LpParams | None = None):
        super().__init__(params)
        self._piqp = self._direct_piqp()

    @property
    def solver_label(self) -> str:
        return f"{self.name}:{self.params.solver}"

    def solve(self, lp: LinearProgram) -> LPSolution:
        if self._piqp is not None:
            return self._piqp.solve(lp)
        return solve_with_qpsolvers(lp, self.params.solver, self.params.options)

    def _direct_piqp(self) -> PiqpStability | None:
        """The piqp plugin with this plugin's shared params and ``options`` as its own."""
        if not self.params.uses_direct_piqp:
            return None
        shared = self.params.model_dump(include=set(LpParams.model_fields))
        return PiqpStability(PiqpParams(**shared, **self.params.options))


def solve_with_qpsolvers(lp: LinearProgram, backend: str,
                         options: dict[str, OptionValue]) -> LPSolution:
    """The LP as a qpsolvers ``Problem`` with ``P = 0``, solved by ``backend``."""
    import qpsolvers

    settings: dict[str, Any] = dict(options)  # each backend types its own keywords
    start = time.perf_counter()
    try:
        solution = qpsolvers.solve_problem(_problem(lp), solver=backend, **settings)
    except (qpsolvers.QPError, ValueError, RuntimeError, TypeError) as exc:
        return LPSolution(x=None, status="failed", message=f"{backend}: {exc}",
                          solve_time_s=time.perf_counter() - start)
    elapsed = time.perf_counter() - start
    x = None if solution.x is None else np.asarray(solution.x, dtype=np.float64)
    if not solution.found or x is None or not np.isfinite(x).all():
        return LPSolution(x=None, status="failed", message=f"{backend}: no solution found",
                          solve_time_s=elapsed)
    return LPSolution(x=x, status="solved", iterations=_iterations(solution.extras),
                      solve_time_s=elapsed)


def _problem(lp: LinearProgram) -> Any:
    import qpsolvers

    n = lp.n_variables
    has_ub, has_eq = bool(lp.b_ub.size), bool(lp.b_eq.size)
    return qpsolvers.Problem(
        csc_matrix((n, n)), lp.c,
        G=lp.a_ub if has_ub else None, h=lp.b_ub if has_ub else None,
        A=lp.a_eq if has_eq else None, b=lp.b_eq if has_eq else None,
        lb=lp.lower, ub=lp.upper)


def _iterations(extras: dict[str, Any]) -> int:
    """The iteration count where the backend reports one (piqp's ``info.iter``)."""
    info = extras.get("info")
    count = getattr(info, "iter", None)
    return int(count) if isinstance(count, int | np.integer) else 0
