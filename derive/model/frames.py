"""Rotations, Denavit-Hartenberg transforms and the folding of constant angles: the one home of
these formulas (the readers, the engine's placements and the paper's printed matrices use them).

Every constant is folded to a number at derive time: trigonometric values of numeric angles are
exact when they are rational (multiples of pi/2, and the halves of pi/6's), otherwise floats
correctly rounded to double, so generated code never calls sin or cos of a constant.
"""
from __future__ import annotations

import sympy as sp

from derive.model.robot import ModelError


class NotCustomizable(ValueError):
    """A chain the engine does not handle (a constant angle that is a parameter, not a number):
    the caller falls back to the expanded derivation."""


def folded(expr: sp.Expr) -> sp.Expr:
    """`expr` with every numeric subexpression evaluated: rationals stay exact, anything else
    (sqrt(3)/2, cos(1/10)) becomes the double nearest to its value."""
    expr = sp.sympify(expr)
    if expr.is_number:
        return _exact_or_double(expr)
    if expr.is_Atom:
        return expr
    return expr.func(*[folded(a) for a in expr.args])


def constant_cos_sin(angle: sp.Expr) -> tuple:
    """(cos, sin) of a constant angle, folded (see `folded`); a symbolic angle is not customizable."""
    angle = sp.sympify(angle)
    if angle.free_symbols:
        raise NotCustomizable(f"angle {angle} depends on parameters {sorted(s.name for s in angle.free_symbols)}")
    return _exact_or_double(sp.cos(angle)), _exact_or_double(sp.sin(angle))


def _exact_or_double(value):
    value = sp.sympify(value)
    if value.is_Rational or value.is_Float:
        return value
    exact = sp.N(value, 40)
    if not exact.is_real:
        raise ModelError(f"constant {value} is not real")
    return sp.Float(float(exact))


def rot_x(c: sp.Expr, s: sp.Expr) -> sp.Matrix:
    """Rotation about x with cosine c and sine s."""
    return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_z(c: sp.Expr, s: sp.Expr) -> sp.Matrix:
    """Rotation about z with cosine c and sine s."""
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def rot_x_angle(angle) -> sp.Matrix:
    """Rotation about x by `angle` (symbolic or numeric, not folded)."""
    return rot_x(sp.cos(angle), sp.sin(angle))


def dh_transform(theta, d, a, alpha) -> sp.Matrix:
    """Standard DH: A = Rot_z(theta) Trans_z(d) Trans_x(a) Rot_x(alpha)."""
    ct, st, ca, sa = sp.cos(theta), sp.sin(theta), sp.cos(alpha), sp.sin(alpha)
    return sp.Matrix([
        [ct, -st * ca, st * sa, a * ct],
        [st, ct * ca, -ct * sa, a * st],
        [0, sa, ca, d],
        [0, 0, 0, 1],
    ])
