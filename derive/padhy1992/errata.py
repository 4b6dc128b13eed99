"""Errata of Padhy (1992): every printed equation compared with the derivation, the paper's
qualitative claims checked, and the closed forms rewritten in the paper's groupings x, y, Lambda.

The derivation, not the printed page, is the truth: a printed equation is correct when its
difference from the derived quantity (under the paper's assumptions) is identically zero.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from derive.algorithms.ik.scara import elbow, r2
from derive.algorithms.kinematics import Z0, frame_transforms, link_transforms, origin, rotation
from derive.ir import Dynamics, InverseKinematics
from derive.model import Robot
from derive.padhy1992 import paper
from derive.padhy1992.scara import g, paper_assumptions
from derive.simplification import normal_form, normal_matrix, to_trig_symbols, trig_pairs

MATCHES = "matches"
MISPRINT = "misprint"
STATIC_ONLY = "holds only for d3dd = 0"  # the paper's recursion drops the prismatic acceleration
OMITTED = "not printed"


@dataclass(frozen=True)
class Erratum:
    """One printed equation against the derivation: `status` is MATCHES, MISPRINT, STATIC_ONLY or
    OMITTED (a result the paper needs but never prints);
    `difference` is printed - derived (zero matrix when it matches; None when not printed)."""

    label: str
    section: str
    status: str
    printed: sp.Matrix | None
    derived: sp.Matrix
    difference: sp.Matrix | None
    note: str = ""


# What each misprint is, in words (tests/test_paper.py proves each reading by its corrected form).
NOTES = {
    "p_2^*": "l1 printed for l2: the origin of frame 2 lies l2 from the origin of frame 1",
    "R_0^4 vdot_4": "second component: (theta1d + theta1d)^2 printed for (theta1d + theta2d)^2 and "
                    "-(theta1dd - theta2dd) C4 for +(theta1dd + theta2dd) C4 (R_0^4 a_4 prints it right)",
    "R_0^3 n_3": "m2 printed for m3 in the factor d3 (m3 + m4) - m3 l3 / 2, and theta2dd for theta1dd in "
                 "the second component",
    "R_0^1 n_1": "gravity term of the second component: -l2 g (x + y C2 + m1/2) printed for "
                 "-g (l1 (x + m1/2) + l2 y C2)",
    "Gamma_1": "theta2dd printed for theta2d in the velocity term -l1 l2 S2 y theta2d (2 theta1d + theta2d) "
               "(R_0^1 n_1 prints it right)",
}
STATIC_NOTE = "the paper's recursion drops the prismatic joint's acceleration: z-components carry g - d3dd"


def derived_quantities(robot: Robot, dynamics: Dynamics) -> dict:
    """The derived counterpart of every quantity the paper prints, under the paper's assumptions,
    keyed by `paper.Printed.quantity` and in the paper's frames."""
    subs = paper_assumptions()
    frames, links = frame_transforms(robot), link_transforms(robot)
    rec = dynamics.recursion
    out = {f"A{i}": links[i - 1] for i in range(1, 5)}
    out.update(T=frames[4], R2_0=rotation(frames[2]), R4_0=rotation(frames[4]), R0_2=rotation(frames[2]).T)
    for i in range(1, 5):
        out[f"p{i}"] = origin(frames[i]) - origin(frames[i - 1])
        out[f"e{i}"] = rotation(frames[i]) * sp.Matrix(robot.links[i - 1].com)
        for name in ("omega", "omegad", "vdot", "acom", "f", "n"):
            out[f"{'a' if name == 'acom' else name}{i}"] = getattr(rec, name)[i - 1]
    axis3 = rotation(links[2]).T * Z0
    out.update(Gamma1=rec.tau[0:1, 0], Gamma2=rec.tau[1:2, 0], F3=rec.f[2].T * axis3, Gamma4=rec.tau[3:4, 0])
    return {k: normal_matrix(sp.Matrix(v).xreplace(subs), robot) for k, v in out.items()}


def compare(robot: Robot, printed: sp.Matrix, derived: sp.Matrix) -> tuple:
    """(status, printed - derived) for one printed equation."""
    printed_here = to_trig_symbols(paper.expand_abbreviations(printed), robot)
    difference = normal_matrix(printed_here - derived, robot)
    if difference.is_zero_matrix:
        return MATCHES, difference
    static = difference.xreplace({paper.d3dd: 0})
    return (STATIC_ONLY if static.is_zero_matrix else MISPRINT), difference


def errata(robot: Robot, derived: dict, ik: InverseKinematics) -> list:
    """Every printed equation of the paper, compared with the derivation (`derived_quantities`),
    in the paper's order."""
    entries = []
    for eq in paper.PRINTED:
        status, difference = compare(robot, eq.printed, derived[eq.quantity])
        note = NOTES.get(eq.label, "")
        if status == STATIC_ONLY or (status == MISPRINT and difference.has(paper.d3dd)):
            note = "; ".join(filter(None, (note, STATIC_NOTE)))
        entries.append(Erratum(eq.label, eq.section, status, eq.printed, derived[eq.quantity], difference, note))
    return entries + inverse_kinematics_errata(ik)


def inverse_kinematics_errata(ik: InverseKinematics) -> list:
    """Section 3.1's inverse kinematics against the derived one, compared as printed (tangents)."""
    steps = dict(ik.steps)
    c2, s2 = paper.C2, paper.S2
    theta1_args = steps[paper.q1].args  # atan2(y, x)
    derived = {
        "C2": steps[c2].subs(r2, steps[r2]),
        "tan theta2": steps[s2] / c2,
        "tan theta1": theta1_args[0] / theta1_args[1],
        "d3": steps[paper.q3],
    }
    notes = {
        "tan theta2": "the square root must cover 1 - C2^2 only: theta2 = atan2(elbow sqrt(1 - C2^2), C2); "
                      "a one-argument arctangent also loses the quadrant (theta2 beyond +-90 degrees)",
        "tan theta1": "correct as a tangent, but needs atan2(N py - M px, N px + M py) for the quadrant",
    }
    entries = []
    for label, printed in paper.PRINTED_IK.items():
        difference = sp.cancel(sp.together(printed - derived[label].subs(elbow, 1)))
        status = MATCHES if difference == 0 else MISPRINT
        entries.append(Erratum(label, "3.1", status, sp.Matrix([printed]), sp.Matrix([derived[label]]),
                               sp.Matrix([difference]), notes.get(label, "")))
    entries.append(Erratum("theta4", "3.1", OMITTED, None, sp.Matrix([steps[paper.q4]]), None,
                           "the paper never solves for theta4 (tool yaw phi = theta1 + theta2 + theta4)"))
    return entries


def in_paper_groups(expr: sp.Expr, robot: Robot) -> sp.Expr:
    """Rewrite a closed form under the paper's assumptions with x, y, Lambda and m_eff.

    Each coefficient of a kinematic monomial (lengths, C_i, S_i, rates) is linear in the masses;
    its m2 and m3 + m4 parts are proportional to one of x (1 : 1), y (1/2 : 1), Lambda (1/3 : 1) or
    to m_eff = m3 + m4 alone. Coefficients without that pattern are left as they are.
    """
    masses = (paper.m1, paper.m2, paper.m3, paper.m4)
    gens = sorted(sp.sympify(expr).free_symbols - set(masses), key=lambda s: s.name)
    if not gens:
        return expr
    poly = sp.Poly(sp.expand(expr), *gens)
    return sp.Add(*[sp.Mul(*[g ** k for g, k in zip(gens, monom)]) * _group(coeff)
                    for monom, coeff in poly.terms()])


def _group(coeff):
    m1, m2, m3, m4 = paper.m1, paper.m2, paper.m3, paper.m4
    a = [coeff.coeff(m) for m in (m1, m2, m3, m4)]
    if sp.expand(coeff - sum(ai * m for ai, m in zip(a, (m1, m2, m3, m4)))) != 0 or a[2] != a[3]:
        return coeff
    rest = a[0] * m1
    if a[3] == 0:
        return rest + a[1] * m2
    for group, ratio in ((paper.x, 1), (paper.y, sp.Rational(1, 2)), (paper.Lambda, sp.Rational(1, 3)), (paper.m_eff, 0)):
        if sp.simplify(a[1] - ratio * a[3]) == 0:
            return rest + a[3] * group
    return coeff


def closed_forms(robot: Robot, derived: dict) -> dict:
    """Gamma1, Gamma2, F3 (= -tau3 at d3dd = 0) and Gamma4 under the paper's assumptions (from
    `derived_quantities`), in the paper's groupings."""
    return {k: in_paper_groups(derived[k][0], robot) for k in ("Gamma1", "Gamma2", "F3", "Gamma4")}


def _depends_on_angle(expr, robot, j) -> bool:
    q, c, s = next((q, c, s) for q, c, s in trig_pairs(robot) if q == robot.q[j])
    return bool(sp.sympify(expr).free_symbols & {q, c, s})


def claims(robot: Robot, dynamics: Dynamics) -> list:
    """The paper's qualitative claims, each with a verdict from the derived equations:
    dicts with `claim`, `holds` (bool) and `evidence`."""
    subs = paper_assumptions()
    tau_paper = normal_matrix(dynamics.tau.xreplace(subs), robot)
    tau = dynamics.tau
    t12 = [tau_paper[0], tau_paper[1]]
    on_theta1 = any(_depends_on_angle(t, robot, 0) for t in t12)
    on_theta2 = any(_depends_on_angle(t, robot, 1) for t in t12)
    m = dynamics.mass_matrix
    coupled = any(m[i, 2] != 0 for i in (0, 1, 3)) or any(
        sp.sympify(tau[i]).free_symbols & {robot.q[2], robot.qd[2], robot.qdd[2]} for i in (0, 1))
    m3, m4 = paper.m3, paper.m4
    merged = normal_matrix(tau_paper.xreplace({m3: paper.m_eff - m4}), robot)
    merged_general = normal_matrix(tau.xreplace({m3: paper.m_eff - m4}), robot)
    return [
        dict(claim="the torques are independent of the angular positions", holds=not (on_theta1 or on_theta2),
             evidence=f"Gamma1, Gamma2 (paper's assumptions) depend on theta1: {on_theta1}, on theta2: {on_theta2} "
                      "(through C2, S2); they are independent of theta1 only, by symmetry about the base axis"),
        dict(claim="there is no coupling between the second and third link", holds=not coupled,
             evidence="M[i, 3] = 0 for i != 3 and Gamma1, Gamma2 contain neither d3 nor its rates (general parameters)"),
        dict(claim="the mass of link 4 can be added to that of link 3", holds=m4 not in merged.free_symbols,
             evidence="with m3 = m_eff - m4 the torques under the paper's assumptions do not contain m4; with "
                      f"general parameters they still do: {m4 in merged_general.free_symbols}"),
        dict(claim="no torque drives link 3, a force F3 = (m3 + m4) g does", holds=_f3_is_weight(robot, tau_paper),
             evidence="tau3 = (m3 + m4)(d3dd - g) + Ia3 d3dd + friction: F3 = -tau3 only at d3dd = 0 "
                      "(the paper drops the prismatic acceleration)"),
    ]


def _f3_is_weight(robot: Robot, tau_paper) -> bool:
    # F3 = -tau3 at rest (qd = qdd = 0, the paper's static reading) against (m3 + m4) g
    rest = {v: 0 for v in robot.qd + robot.qdd}
    f3 = -tau_paper[2].xreplace(rest)
    return normal_form(f3 - (paper.m3 + paper.m4) * g, robot) == 0
