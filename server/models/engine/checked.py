"""The public calls' edge check in the compiled layer: one compiled pass checks the joint vectors and, when they
pass, computes the pose (or the Jacobian) — so that a validated call costs one kernel call, not a
dozen Python steps per argument (on a 6-joint arm those steps cost more than the kernel).

Each kernel here says only *whether* its input is acceptable: a C-contiguous float64 vector of the chain's size
whose every value is within ±``bound`` (a NaN fails the comparison). The caller (``server.models.arm``) looks
closer only when it is not, and names the field and the fault itself (``geometric.check_configuration``).

:func:`homogeneous_fault` does the same for a target frame T (the numeric MGI's edge).

The signatures are explicit (compiled, or loaded from ``__pycache__``, at import): an argument of another type
(a list, an int or a strided array) raises TypeError instead of compiling a new version during a request, and
the callers then check and convert it in Python. The DHM product itself is ``kernels.tool_pose`` /
``kernels.tool_pose_jacobian`` (compiled in here: numba does not see a change of kernels.py from this file's
cache, so a change there must clear ``__pycache__``, as for ``closed_form``).
"""
from __future__ import annotations

import math
from typing import Any, Callable

import numba
import numpy as np
from numba import types

from server.models.core import spatial
from server.models.engine.kernels import compiled, tool_pose, tool_pose_jacobian

_matrix = types.float64[:, ::1]
_vector = types.float64[::1]


#: The SO(3) test of ``core.spatial`` (max |RᵀR − I| entry, det R), compiled.
so3_defect = compiled(spatial.so3_defect)


def _compiled(signature: Any) -> Callable[[Callable[..., Any]], Any]:
    """Compile with an explicit signature (at import, or loaded from ``__pycache__``)."""
    return numba.njit(signature, cache=True, fastmath=False)


@_compiled(types.boolean(_vector, types.int64, types.float64))
def within(v, n, bound):
    """v has n values, each within ±bound (False for a NaN)."""
    if v.size != n:
        return False
    for i in range(n):
        if not abs(v[i]) <= bound:
            return False
    return True


@_compiled(types.boolean(_vector, _vector, _vector, types.int64, types.float64))
def state_within(a, b, c, n, bound):
    """a, b and c (q, q̇, q̈ or q, q̇, τ) have n values each, every one within ±bound."""
    return within(a, n, bound) and within(b, n, bound) and within(c, n, bound)


@_compiled(types.boolean(_vector, _vector, _vector, _vector, types.int64, types.float64))
def motion_within_and_effort_finite(q, qd, qdd, tau, n, bound):
    """q, q̇ and q̈ have n values each, every one within ±bound, and τ has n finite values."""
    if not (within(q, n, bound) and within(qd, n, bound) and within(qdd, n, bound)) or tau.size != n:
        return False
    for i in range(n):
        if not abs(tau[i]) < math.inf:
            return False
    return True


@_compiled(types.boolean(_matrix, _matrix, _matrix, _vector, _matrix, types.float64))
def checked_tool_pose(C, base, tool, q, T, bound):
    """When q fits the chain C and is within ±bound: T (3, 4) ← world → R_{n+1} at q (``kernels.tool_pose``),
    True; else False, T untouched."""
    if not within(q, C.shape[0], bound):
        return False
    tool_pose(C, base, tool, q, T)
    return True


@_compiled(types.boolean(_matrix, _matrix, _matrix, _vector, _matrix, types.float64))
def checked_jacobian(C, base, tool, q, J, bound):
    """When q fits the chain C and is within ±bound: J (6, n) ← the tool point's geometric Jacobian, world axes
    (``kernels.tool_pose_jacobian``), True; else False, J untouched."""
    if not within(q, C.shape[0], bound):
        return False
    T = np.empty((3, 4))
    tool_pose_jacobian(C, base, tool, q, T, J)
    return True


#: Faults of :func:`homogeneous_fault`, the first one found (in this order).
NOT_FINITE, LAST_ROW, NOT_ROTATION, TOO_FAR = 1, 2, 3, 4


@_compiled(types.int64(_matrix, types.float64, types.float64))
def homogeneous_fault(T, rotation_tol, max_distance):
    """0 when T (4, 4) is a homogeneous transform: finite entries, last row [0, 0, 0, 1] within 1e-9, rotation block
    in SO(3) within ``rotation_tol`` (``spatial.so3_defect``), origin within ``max_distance`` of 0; else its first
    fault (NOT_FINITE, LAST_ROW, NOT_ROTATION, TOO_FAR)."""
    for i in range(4):
        for j in range(4):
            if not abs(T[i, j]) < math.inf:
                return NOT_FINITE
    if (abs(T[3, 0]) > 1e-9 or abs(T[3, 1]) > 1e-9 or abs(T[3, 2]) > 1e-9 or abs(T[3, 3] - 1.0) > 1e-9):
        return LAST_ROW
    defect, det = so3_defect(T[0, 0], T[0, 1], T[0, 2], T[1, 0], T[1, 1], T[1, 2], T[2, 0], T[2, 1], T[2, 2])
    if defect > rotation_tol or abs(det - 1.0) > rotation_tol:
        return NOT_ROTATION
    if math.hypot(math.hypot(T[0, 3], T[1, 3]), T[2, 3]) > max_distance:
        return TOO_FAR
    return 0
