"""Padhy (1992) as printed: every intermediate and final result of the paper transcribed as a sympy
expression, exactly as it appears on the page (misprints included), and the paper's own groupings
x, y, Lambda, Omega and m_eff.

Transcriptions use the paper's abbreviations C12 = cos(theta1 + theta2), S24, C124, ... as symbols,
so the printed forms read like the page; `expand_abbreviations` turns them into sin/cos of sums.
Vectors written R_0^i v_i in the paper are in frame i; p_i^* and e_i are printed in the base frame.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from derive.model.frames import rot_z
from derive.padhy1992.scara import d2, g, l1, l2, l3, q1, q2, q3, q4
from derive.padhy1992.scara import scara as _scara

m1, m2, m3, m4 = sp.symbols("m1 m2 m3 m4", real=True)
x, y, Lambda, Omega, m_eff = sp.symbols("x y Lambda Omega m_eff", real=True)
C1, S1, C2, S2, C4, S4 = sp.symbols("C1 S1 C2 S2 C4 S4", real=True)
C12, S12, C24, S24, C124, S124 = sp.symbols("C12 S12 C24 S24 C124 S124", real=True)
t1d, t2d, d3d, t4d = _scara().qd
t1dd, t2dd, d3dd, t4dd = _scara().qdd
d3 = q3  # the paper's d_3 is the contract's joint variable q3
px, py, pz = sp.symbols("p_x p_y p_z", real=True)

GROUPS = {
    x: m2 + m3 + m4,
    y: m2 / 2 + m3 + m4,
    Lambda: m2 / 3 + m3 + m4,
    Omega: d2 * (m3 + m4) + d3 * (m3 + m4) - m3 * l3 / 2,
    m_eff: m3 + m4,
}

_ABBREVIATIONS = {
    C1: sp.cos(q1), S1: sp.sin(q1), C2: sp.cos(q2), S2: sp.sin(q2), C4: sp.cos(q4), S4: sp.sin(q4),
    C12: sp.cos(q1 + q2), S12: sp.sin(q1 + q2), C24: sp.cos(q2 + q4), S24: sp.sin(q2 + q4),
    C124: sp.cos(q1 + q2 + q4), S124: sp.sin(q1 + q2 + q4),
}


def expand_abbreviations(expr: sp.Expr) -> sp.Expr:
    """Replace the paper's groupings and C_ijk, S_ijk abbreviations by their definitions."""
    return sp.sympify(expr).xreplace(GROUPS).xreplace(_ABBREVIATIONS)


@dataclass(frozen=True)
class Printed:
    """One equation as printed: a label in the paper's notation, the quantity it gives (a key of
    `derive.padhy1992.errata.derived_quantities`), where it is (section), and the printed right-hand side."""

    label: str
    quantity: str
    section: str
    printed: sp.Matrix


def _vec(*entries) -> sp.Matrix:
    return sp.Matrix(entries)


def _dh(c, s, a_c, a_s, d) -> sp.Matrix:
    return sp.Matrix([[c, -s, 0, a_c], [s, c, 0, a_s], [0, 0, 1, d], [0, 0, 0, 1]])


w12 = t1d + t2d  # shorthand for (theta1-dot + theta2-dot), not a new quantity
a12 = t1dd + t2dd

# The third component of every printed acceleration is the base acceleration g: the paper starts the
# recursion from vdot_0 = (0, 0, g).
_V3 = _vec(l1 * t1dd * S2 - l1 * t1d ** 2 * C2 - l2 * w12 ** 2, l1 * t1dd * C2 + l1 * t1d ** 2 * S2 + l2 * a12, g)
_A4 = _vec(l1 * t1dd * S24 - l1 * t1d ** 2 * C24 - l2 * (w12 ** 2 * C4 - a12 * S4),
           l1 * t1dd * C24 + l1 * t1d ** 2 * S24 + l2 * (w12 ** 2 * S4 + a12 * C4), g)

PRINTED = (
    Printed("A_1^0", "A1", "3.1", _dh(C1, S1, l1 * C1, l1 * S1, 0)),
    Printed("A_2^1", "A2", "3.1", _dh(C2, S2, l2 * C2, l2 * S2, -d2)),
    Printed("A_3^2", "A3", "3.1", _dh(1, 0, 0, 0, -d3)),
    Printed("A_4^3", "A4", "3.1", _dh(C4, S4, 0, 0, 0)),
    Printed("T = A_4^0", "T", "3.1", _dh(C124, S124, l1 * C1 + l2 * C12, l1 * S1 + l2 * S12, -d2 - d3)),
    Printed("R_2^0", "R2_0", "3.2", rot_z(C12, S12)),
    Printed("R_4^0", "R4_0", "3.2", rot_z(C124, S124)),
    Printed("R_0^2", "R0_2", "3.2", rot_z(C12, S12).T),
    Printed("p_1^*", "p1", "3.2", _vec(l1 * C1, l1 * S1, 0)),
    Printed("p_2^*", "p2", "3.2", _vec(l1 * C12, l1 * S12, -d2)),
    Printed("p_3^*", "p3", "3.2", _vec(0, 0, -d3)),
    Printed("p_4^*", "p4", "3.2", _vec(0, 0, 0)),
    Printed("R_0^1 omega_1", "omega1", "3.2", _vec(0, 0, t1d)),
    Printed("R_0^2 omega_2", "omega2", "3.2", _vec(0, 0, t1d + t2d)),
    Printed("R_0^3 omega_3", "omega3", "3.2", _vec(0, 0, t1d + t2d)),
    Printed("R_0^4 omega_4", "omega4", "3.2", _vec(0, 0, t1d + t2d + t4d)),
    Printed("R_0^1 omegadot_1", "omegad1", "3.2", _vec(0, 0, t1dd)),
    Printed("R_0^2 omegadot_2", "omegad2", "3.2", _vec(0, 0, t1dd + t2dd)),
    Printed("R_0^3 omegadot_3", "omegad3", "3.2", _vec(0, 0, t1dd + t2dd)),
    Printed("R_0^4 omegadot_4", "omegad4", "3.2", _vec(0, 0, t1dd + t2dd + t4dd)),
    Printed("R_0^3 vdot_3", "vdot3", "3.2", _V3),
    Printed("R_0^4 vdot_4", "vdot4", "3.2",
            _vec(l1 * t1dd * S24 - l1 * t1d ** 2 * C24 - l2 * (w12 ** 2 * C4 - a12 * S4),
                 l1 * t1dd * C24 + l1 * t1d ** 2 * S24 + l2 * ((t1d + t1d) ** 2 * S4 - (t1dd - t2dd) * C4), g)),
    Printed("e_1", "e1", "3.2", _vec(-l1 * C1 / 2, -l1 * S1 / 2, 0)),
    Printed("e_2", "e2", "3.2", _vec(-l2 * C12 / 2, -l2 * S12 / 2, d2)),
    Printed("e_3", "e3", "3.2", _vec(0, 0, l3 / 2)),
    Printed("e_4", "e4", "3.2", _vec(0, 0, 0)),
    Printed("R_0^1 a_1", "a1", "3.2", _vec(-l1 * t1d ** 2 / 2, l1 * t1dd / 2, g)),
    Printed("R_0^2 a_2", "a2", "3.2",
            _vec(l1 * t1dd * S2 - l1 * t1d ** 2 * C2 - l2 * w12 ** 2 / 2, l1 * t1dd * C2 + l1 * t1d ** 2 * S2 + l2 * a12 / 2, g)),
    Printed("R_0^3 a_3", "a3", "3.2", _V3),
    Printed("R_0^4 a_4", "a4", "3.2", _A4),
    Printed("R_0^4 f_4", "f4", "3.2", m4 * _A4),
    Printed("R_0^3 f_3", "f3", "3.2", (m3 + m4) * _V3),
    Printed("R_0^2 f_2", "f2", "3.2",
            _vec(x * (l1 * t1dd * S2 - l1 * t1d ** 2 * C2) - y * l2 * w12 ** 2,
                 x * (l1 * t1dd * C2 + l1 * t1d ** 2 * S2) + y * l2 * a12, x * g)),
    Printed("R_0^1 f_1", "f1", "3.2",
            _vec(-l1 * t1d ** 2 * (x + m1 / 2) - y * l2 * (w12 ** 2 * C2 + a12 * S2),
                 l1 * t1dd * (x + m1 / 2) - y * l2 * (w12 ** 2 * S2 - a12 * C2), (x + m1) * g)),
    Printed("R_0^4 n_4", "n4", "3.2", _vec(0, 0, 0)),
    Printed("R_0^3 n_3", "n3", "3.2",
            (d3 * (m2 + m4) - m3 * l3 / 2)
            * _vec(l1 * t1dd * C2 + l1 * t1d ** 2 * S2 + l2 * a12, -l1 * t2dd * S2 + l1 * t1d ** 2 * C2 + l2 * w12 ** 2, 0)),
    Printed("R_0^2 n_2", "n2", "3.2",
            _vec(Omega * (l1 * t1dd * C2 + l1 * t1d ** 2 * S2 + l2 * a12),
                 Omega * (-l1 * t1dd * S2 + l1 * t1d ** 2 * C2 + l2 * w12 ** 2) - l2 * g * y,
                 l2 * y * (l1 * t1dd * C2 + l1 * t1d ** 2 * S2) + l2 ** 2 * Lambda * a12)),
    Printed("R_0^1 n_1", "n1", "3.2",
            _vec(Omega * (l1 * t1dd + l2 * a12 * C2 - l2 * w12 ** 2 * S2) + l2 * g * y * S2,
                 Omega * (l1 * t1d ** 2 + l2 * a12 * S2 + l2 * w12 ** 2 * C2) - l2 * g * (x + y * C2 + m1 / 2),
                 (l1 ** 2 * (x + m1 / 3) + l2 ** 2 * Lambda + 2 * l1 * l2 * C2 * y) * t1dd
                 + (l2 ** 2 * Lambda + l1 * l2 * C2 * y) * t2dd - l1 * l2 * S2 * y * t2d * (2 * t1d + t2d))),
    Printed("Gamma_1", "Gamma1", "3.2",
            _vec((l1 ** 2 * (x + m1 / 3) + l2 ** 2 * Lambda + 2 * l1 * l2 * C2 * y) * t1dd
                 + (l2 ** 2 * Lambda + l1 * l2 * C2 * y) * t2dd - l1 * l2 * S2 * y * t2d * (2 * t1d + t2dd))),
    Printed("Gamma_2", "Gamma2", "3.2",
            _vec((l1 * l2 * y * C2 + l2 ** 2 * Lambda) * t1dd + l2 ** 2 * Lambda * t2dd + l1 * l2 * y * S2 * t1d ** 2)),
    Printed("F_3", "F3", "3.2", _vec(m_eff * g)),
    Printed("Gamma_4", "Gamma4", "3.2", _vec(0)),
)

# Section 3.1 prints the inverse kinematics as tangents; atan loses the quadrant, so these are
# compared as tangents (and the quadrant noted) in derive.padhy1992.errata.
PRINTED_IK = {
    "C2": (px ** 2 + py ** 2 - l1 ** 2 - l2 ** 2) / (2 * l1 * l2),
    "tan theta2": sp.sqrt((1 - C2 ** 2) / C2),  # printed: tan^-1[ +- sqrt((1 - C2^2) / C2) ]
    "tan theta1": (-l2 * S2 * px + (l1 + l2 * C2) * py) / (l2 * S2 * py + (l1 + l2 * C2) * px),
    "d3": -d2 - pz,
}
