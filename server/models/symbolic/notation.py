"""The course's notation for symbolic models: joint variables q_i, abbreviations c_i, s_i, c_{34}, s_{34}.

Expressions are kept in *course notation*: polynomials in the symbols ``c{i}`` = cos q_i,
``s{i}`` = sin q_i and, for a sum of joint angles, ``c{ij…}`` = cos(q_i + q_j + …), ``s{ij…}``
(c34 = cos(q3 + q4)), beside the joint variables ``q{i}`` (prismatic joints), the named table
parameters and the intermediate variables ``D{k}``. :class:`Notation` converts between this form and
ordinary trigonometric functions of q (``to_trig`` / ``from_trig``) and regroups consecutive rotations
(c3·c4 − s3·s4 → c34) with sympy's sum-of-angles rule (fu's TR10i).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp
from sympy.simplify.fu import TR10i


def _digits(indices: tuple[int, ...]) -> str:
    return "".join(str(i) for i in indices) if all(i < 10 for i in indices) else "_".join(map(str, indices))


@dataclass
class Notation:
    """The symbols of one derivation: q_1…q_n and the abbreviations met so far."""

    n: int
    q: tuple[sp.Symbol, ...] = field(init=False)
    _abbrev: dict[sp.Symbol, tuple[str, tuple[int, ...]]] = field(init=False, default_factory=dict)
    _by_key: dict[tuple[str, tuple[int, ...]], sp.Symbol] = field(init=False, default_factory=dict)

    def __post_init__(self) -> None:
        self.q = tuple(sp.Symbol(f"q{i}", real=True) for i in range(1, self.n + 1))

    # --- abbreviations -----------------------------------------------------------------------
    def cos(self, *indices: int) -> sp.Symbol:
        """c_{i…} = cos(q_i + …) (indices 1-based, sorted)."""
        return self._symbol("c", tuple(sorted(indices)))

    def sin(self, *indices: int) -> sp.Symbol:
        """s_{i…} = sin(q_i + …)."""
        return self._symbol("s", tuple(sorted(indices)))

    def _symbol(self, kind: str, indices: tuple[int, ...]) -> sp.Symbol:
        key = (kind, indices)
        if key not in self._by_key:
            symbol = sp.Symbol(f"{kind}{_digits(indices)}", real=True)
            self._by_key[key] = symbol
            self._abbrev[symbol] = key
        return self._by_key[key]

    def is_abbreviation(self, symbol: sp.Basic) -> bool:
        return symbol in self._abbrev

    def indices(self, symbol: sp.Symbol) -> tuple[int, ...]:
        return self._abbrev[symbol][1]

    def definition(self, symbol: sp.Symbol) -> sp.Expr:
        """A compound abbreviation in terms of shorter ones, as the course writes it:
        c_{34} = c3·c4 − s3·s4, s_{34} = s3·c4 + c3·s4 (first index split off)."""
        kind, idx = self._abbrev[symbol]
        if len(idx) == 1:
            return (sp.cos if kind == "c" else sp.sin)(self.q[idx[0] - 1])
        ci, si = self.cos(idx[0]), self.sin(idx[0])
        cr, sr = self.cos(*idx[1:]), self.sin(*idx[1:])
        return ci * cr - si * sr if kind == "c" else si * cr + ci * sr

    # --- conversions -------------------------------------------------------------------------
    def to_trig(self, expr: sp.Expr) -> sp.Expr:
        """Replace every abbreviation by its trigonometric function of q (D's and parameters stay)."""
        subs = {}
        for symbol, (kind, idx) in self._abbrev.items():
            angle = sum((self.q[i - 1] for i in idx), sp.Integer(0))
            subs[symbol] = sp.cos(angle) if kind == "c" else sp.sin(angle)
        return sp.sympify(expr).xreplace(subs)

    def from_trig(self, expr: sp.Expr) -> sp.Expr:
        """Trigonometric functions of joint angles → abbreviations; cos(Q + k) with a constant k is
        expanded (cos Q·cos k − sin Q·sin k); an angle that is not a plain sum of joint angles is
        expanded into single-joint c_i, s_i."""
        qset = set(self.q)

        def convert(node: sp.Basic) -> sp.Basic:
            if not isinstance(node, (sp.cos, sp.sin)) or not (node.args[0].free_symbols & qset):
                return node
            arg = sp.expand(node.args[0])
            q_part = sp.Add(*[t for t in sp.Add.make_args(arg) if t.free_symbols & qset])
            const = arg - q_part
            if const != 0:
                cq, sq = convert(sp.cos(q_part)), convert(sp.sin(q_part))
                if isinstance(node, sp.cos):
                    return cq * sp.cos(const) - sq * sp.sin(const)
                return sq * sp.cos(const) + cq * sp.sin(const)
            coeffs = sp.Poly(q_part, *self.q).as_dict() if q_part.is_polynomial(*self.q) else None
            plain = coeffs is not None and all(sum(m) == 1 and c == 1 for m, c in coeffs.items())
            if plain:
                idx = tuple(i + 1 for i, qi in enumerate(self.q) if q_part.coeff(qi) == 1)
                return self.cos(*idx) if isinstance(node, sp.cos) else self.sin(*idx)
            expanded = sp.expand_trig(node)
            return expanded.replace(lambda e: isinstance(e, (sp.cos, sp.sin)) and e.args[0] in qset,
                                    lambda e: (self.cos if isinstance(e, sp.cos) else self.sin)(
                                        self.q.index(e.args[0]) + 1))

        return sp.sympify(expr).replace(lambda e: isinstance(e, (sp.cos, sp.sin)), convert)

    def regroup(self, expr: sp.Expr) -> sp.Expr:
        """Expand, then regroup consecutive rotations into sum-of-angle abbreviations (c3·c4 − s3·s4
        → c34): the form in which the course writes each coefficient."""
        expanded = sp.expand(expr)
        if expanded.is_number:
            return sp.nsimplify(expanded) if expanded.is_Float else expanded
        return sp.expand(self.from_trig(TR10i(self.to_trig(expanded))))

    def expand_singles(self, expr: sp.Expr) -> sp.Expr:
        """Every compound abbreviation written with single-joint c_i, s_i only (c34 → c3·c4 − s3·s4)."""
        subs = {}
        for symbol, (kind, idx) in list(self._abbrev.items()):
            if len(idx) > 1:
                angle = sum((self.q[i - 1] for i in idx), sp.Integer(0))
                subs[symbol] = sp.expand_trig((sp.cos if kind == "c" else sp.sin)(angle))
        return self.from_trig(sp.sympify(expr).xreplace(subs))

    def reduce(self, expr: sp.Expr) -> sp.Expr:
        """A course-notation expression simplified: written in single-joint c_i, s_i, reduced modulo
        c_i² + s_i² = 1 (a canonical remainder), factored, each factor regrouped into sum angles."""
        poly = sp.expand(self.expand_singles(expr))
        pairs = sorted({self.indices(s)[0] for s in poly.free_symbols if self.is_abbreviation(s)})
        if pairs:
            relations = [self.cos(i) ** 2 + self.sin(i) ** 2 - 1 for i in pairs]
            gens = [self.sin(i) for i in pairs] + [self.cos(i) for i in pairs]
            _, poly = sp.reduced(poly, relations, *gens)
        factored = sp.factor(poly)
        return sp.Mul(*[sp.factor_terms(self.regroup(f)) for f in sp.Mul.make_args(factored)])

    def variables(self) -> set[sp.Symbol]:
        """Symbols that depend on q: the joint variables and the abbreviations."""
        return set(self.q) | set(self._abbrev)
