"""Force-balance stability on open LP solvers: piqp (default), HiGHS, and any backend of
qpsolvers (plugin ``lp``).

All solve the same solver-independent LP that :mod:`p2p_core.physics` assembles; see
``docs/stability.md`` for the model and every constant.
"""

from p2p_plugins.stability_lp.highs_solver import HighsParams, HighsStability
from p2p_plugins.stability_lp.piqp_solver import PiqpParams, PiqpStability
from p2p_plugins.stability_lp.qpsolvers_solver import QpsolversParams, QpsolversStability

__all__ = [
    "HighsParams", "HighsStability", "PiqpParams", "PiqpStability", "QpsolversParams",
    "QpsolversStability",
]
