"""Symbolic derivations with sympy, in the course's notation (ch. 3, 4, 5, 9).

- :mod:`.table`     the DHM table in sympy, cells named as symbols on request (naming rules there)
- :mod:`.notation`  q_i, c_i, s_i, c_{34} and the conversions to and from trigonometric functions
- :mod:`.fk`        T_{i-1,i}, T_{0,n} from the right with the D_i, X, the generated MGD algorithm
- :mod:`.jacobian`  the geometric Jacobian, its determinant, the singular configurations
- :mod:`.lagrange`  K, V, A(q), c_ijk, C(q, q̇), g(q) (≤ 3 joints)
- :mod:`.paul`      Paul's method: the matrix equation of a split p, its equations and their types
- :mod:`.render`    plain text, LaTeX, presentation MathML
- :mod:`.bounds`    the joint bound of each derivation (a larger robot is refused before any work)
- :mod:`.answers`   what the derivations answer, as plain data (sympy-free, pickled across the workers' pipes)
- :mod:`.bounded`   :func:`derive`, the time-bounded worker every caller goes through (:func:`start_workers` at start-up)
"""
from server.models.symbolic.answers import (
    BoundedAnswer,
    DynamicsAnswer,
    ForwardAnswer,
    Intermediate,
    JacobianAnswer,
    PaulAnswer,
    PaulEquationAnswer,
    PaulSystem,
    SingularConfiguration,
)
from server.models.symbolic.bounded import derive, start_workers

__all__ = ["BoundedAnswer", "DynamicsAnswer", "ForwardAnswer", "Intermediate", "JacobianAnswer", "PaulAnswer",
           "PaulEquationAnswer", "PaulSystem", "SingularConfiguration", "derive", "start_workers"]
