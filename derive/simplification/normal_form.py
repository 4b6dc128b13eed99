"""The normal form: how two expressions are proved equal, and how the expanded closed forms are kept
small while they are built.

Every revolute joint angle enters through symbols C_i = cos(q_i), S_i = sin(q_i), so that the
derivation works on polynomials, never on trigonometric functions. The normal form of a polynomial
is its expansion with every S_i**2 replaced by 1 - C_i**2: unique, so two expressions are equal
exactly when their normal forms are identical. This is cheap (no `simplify`, no `trigsimp`) and is
applied at each step of the recursions that build closed forms.
"""
from __future__ import annotations

from functools import lru_cache

import sympy as sp
from sympy.polys.domains import QQ, RR
from sympy.polys.orderings import lex
from sympy.polys.polyerrors import CoercionFailed, PolynomialError
from sympy.polys.rings import PolyRing

from derive.model import REVOLUTE, Robot


def trig_pairs(robot: Robot) -> tuple:
    """(q_i, C_i, S_i) for every revolute joint of `robot`."""
    return tuple((link.q, sp.Symbol(f"C{_index(link.q)}", real=True), sp.Symbol(f"S{_index(link.q)}", real=True))
                 for link in robot.links if link.joint == REVOLUTE)


def trig_symbols(robot: Robot) -> set:
    """Every C_i and S_i of `robot`."""
    return {x for _, c, s in trig_pairs(robot) for x in (c, s)}


def _index(q: sp.Symbol) -> str:
    # q1 -> "1": the paper's C_1, S_1; a joint variable named otherwise keeps its whole name
    return q.name[1:] if q.name.startswith("q") and q.name[1:].isdigit() else q.name


def to_trig_symbols(expr: sp.Expr, robot: Robot) -> sp.Expr:
    """Rewrite sin/cos of joint angles (and of their sums and offsets) with the symbols C_i, S_i."""
    expr = sp.expand_trig(sp.sympify(expr))
    table = {}
    for q, c, s in trig_pairs(robot):
        table[sp.cos(q)] = c
        table[sp.sin(q)] = s
    return expr.xreplace(table)


def from_trig_symbols(expr: sp.Expr, robot: Robot) -> sp.Expr:
    """Replace C_i, S_i by cos(q_i), sin(q_i) (for numeric evaluation or differentiation in time)."""
    table = {}
    for q, c, s in trig_pairs(robot):
        table[c] = sp.cos(q)
        table[s] = sp.sin(q)
    return sp.sympify(expr).xreplace(table)


def normal_form(expr: sp.Expr, robot: Robot) -> sp.Expr:
    """The unique expanded form of a polynomial in C_i, S_i with S_i of degree at most one.

    Rational polynomials (all of the recursion) are reduced in a sparse polynomial ring by the
    Groebner basis {S_i**2 + C_i**2 - 1}, which is orders of magnitude faster than `expand`;
    anything else (floats, sign, sqrt) takes the slower expand-and-replace route.
    """
    expr = sp.sympify(expr)
    pairs = trig_pairs(robot)
    known = robot.parameters + robot.q + robot.qd + robot.qdd
    extra = expr.free_symbols - set(known) - trig_symbols(robot)
    symbols = known + tuple(sorted(extra, key=lambda x: x.name))
    floats = _irrational_constants(expr)
    if floats:  # calibrated angles: numbers in double precision, the ring over the reals
        expr = expr.xreplace(floats)
    ring, basis = _trig_ring(tuple((c, s) for _, c, s in pairs), symbols, bool(floats) or bool(expr.atoms(sp.Float)))
    try:
        return ring.from_expr(expr).rem(basis).as_expr()
    except (PolynomialError, ValueError, TypeError, CoercionFailed):
        return _normal_form_by_expand(expr, pairs)


def _irrational_constants(expr) -> dict:
    # {cos(1/10): 0.995..., sqrt(3): 1.73...}: the constants that keep a polynomial out of QQ
    table = {}

    def visit(e):
        if e.is_Rational or e.is_Float or e.is_Symbol:
            return
        if e.is_Pow and e.exp.is_Integer:
            visit(e.base)
        elif e.is_number:
            table[e] = sp.Float(float(sp.N(e, 40)))
        else:
            for a in e.args:
                visit(a)

    visit(expr)
    return table


@lru_cache(maxsize=256)
def _trig_ring(trig: tuple, symbols: tuple, real: bool = False):
    # lex order with every S_i first makes S_i**2 the leading term of S_i**2 + C_i**2 - 1, so the
    # relations form a Groebner basis and the remainder is the unique normal form
    gens = tuple(s for _, s in trig) + tuple(c for c, _ in trig) + symbols
    ring = PolyRing(gens, RR if real else QQ, lex)
    basis = [ring(s) ** 2 + ring(c) ** 2 - 1 for c, s in trig]
    return ring, basis


def _normal_form_by_expand(expr, pairs):
    expr = sp.expand(expr)
    for _, c, s in pairs:
        if expr.has(s):
            expr = sp.expand(expr.replace(
                lambda e, s=s: e.is_Pow and e.base == s and e.exp.is_Integer and e.exp >= 2,
                lambda e, s=s, c=c: s ** (e.exp % 2) * (1 - c ** 2) ** (e.exp // 2)))
    return expr


def normal_matrix(matrix: sp.Matrix, robot: Robot) -> sp.Matrix:
    """`normal_form` applied to every entry."""
    return matrix.applyfunc(lambda e: normal_form(e, robot))


def equal(a: sp.Expr, b: sp.Expr, robot: Robot) -> bool:
    """True when a and b (which may use sin/cos of joint angles or C_i, S_i) are identically equal.

    Exact for joint angles with numeric offsets; a symbolic offset (theta = q + delta) leaves
    sin(delta)**2 + cos(delta)**2 unreduced, so such expressions may be reported unequal."""
    return normal_form(to_trig_symbols(sp.sympify(a) - sp.sympify(b), robot), robot) == 0


def diff_joint(expr: sp.Expr, robot: Robot, j: int) -> sp.Expr:
    """Partial derivative with respect to joint variable q_j (0-based) of an expression in C_i, S_i."""
    q = robot.links[j].q
    result = sp.diff(expr, q)
    for qi, c, s in trig_pairs(robot):
        if qi == q:
            result += sp.diff(expr, c) * (-s) + sp.diff(expr, s) * c
    return result


def time_derivative(expr: sp.Expr, robot: Robot) -> sp.Expr:
    """d/dt of an expression in q (through C_i, S_i) and qd: sum_j (d/dq_j) qd_j + (d/dqd_j) qdd_j."""
    result = sum(diff_joint(expr, robot, j) * qd for j, qd in enumerate(robot.qd))
    result += sum(sp.diff(expr, qd) * qdd for qd, qdd in zip(robot.qd, robot.qdd))
    return result
