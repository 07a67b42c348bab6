"""Panel Derivation (ch. 3, 4, 5, 9): the symbolic models typeset the way the course writes them.

MGD: the T_{i-1,i}, the products from the right T_{k,n} with their intermediate variables D_i, T_{0,n}, X and
the generated "MGD algorithm" (Python source); Paul's method (ch. 4): the matrix equation of a split p and
the resolution step by step, each equation with its type (1–7) and how that type is solved; Jacobian: J,
det J and the singular configurations; dynamic model (n ≤ 3): K, V, A(q), c_ijk, C(q, q̇), g(q). Everything
comes from ``server.models.symbolic.derive`` (its bounded worker pool, answers as the dataclasses of
``symbolic.answers``), called from a background thread so the lab stays responsive; the MathML it returns is
shown with ``gui.add_html`` (Chromium renders MathML) and the LaTeX can be downloaded (Paul's method too).
Recomputed when the robot (a DHM cell) changes.

Modules: ``paul`` (Paul's method as HTML and LaTeX), ``panel`` (the wiring, ``build``).
"""
from web.panels.derivation.panel import build

__all__ = ["build"]
