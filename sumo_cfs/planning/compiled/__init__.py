"""Compiled (numba) kernels of the planner, one module per numpy module whose array work they do.

Each kernel makes the floating-point operations of the numpy code it replaces in the same order
(no ``fastmath``: no reassociation, no fused multiply-adds), so its results are that code's to the
bit; the numpy code stays the reference in the tests (``tests/planning/compiled/``). Why: one
replanning made about 150 numpy calls on arrays of 20 to 200 elements, 1-2 us each, more than the
QP solve itself. Each kernel is compiled once per argument type and cached on disk
(``cache=True``).
"""

from . import geometry, neighbours, numeric, plans, profiles, qp_rows, reference, solvers

__all__ = ["geometry", "neighbours", "numeric", "plans", "profiles", "qp_rows", "reference",
           "solvers"]
