"""The derivation reduces to the paper's closed forms under its assumptions, and every misprint the
errata list names is confirmed by a hand-corrected form that matches the derivation exactly."""
import dataclasses

import pytest
import sympy as sp

from derive.padhy1992 import paper
from derive.padhy1992.errata import MATCHES, MISPRINT, OMITTED, STATIC_ONLY, claims, closed_forms, compare, errata
from derive.padhy1992.paper import (
    C2,
    C4,
    C12,
    C24,
    S2,
    S4,
    S12,
    S24,
    Lambda,
    d3,
    m1,
    m3,
    m4,
    m_eff,
    t1d,
    t1dd,
    t2d,
    t2dd,
    x,
    y,
)
from derive.padhy1992.scara import d2, g, l1, l2, l3, paper_assumptions
from derive.simplification import normal_form

w, a = t1d + t2d, t1dd + t2dd
STATIC = {paper.d3dd: 0}


def _matches(robot, printed, derived, subs=None):
    status, difference = compare(robot, sp.Matrix(printed), derived)
    return difference.xreplace(subs or {}).is_zero_matrix


def test_gamma1_gamma2_f3_gamma4_reduce_to_the_paper(robot, derived, dynamics):
    gamma1 = ((l1 ** 2 * (x + m1 / 3) + l2 ** 2 * Lambda + 2 * l1 * l2 * C2 * y) * t1dd
              + (l2 ** 2 * Lambda + l1 * l2 * C2 * y) * t2dd - l1 * l2 * S2 * y * t2d * (2 * t1d + t2d))
    gamma2 = (l1 * l2 * y * C2 + l2 ** 2 * Lambda) * t1dd + l2 ** 2 * Lambda * t2dd + l1 * l2 * y * S2 * t1d ** 2
    assert _matches(robot, [gamma1], derived["Gamma1"])
    assert _matches(robot, [gamma2], derived["Gamma2"])
    assert _matches(robot, [(m3 + m4) * g], derived["F3"], STATIC)
    assert derived["Gamma4"] == sp.Matrix([0])
    # contract: F3 (upward force on link 3, static) = -tau3 = (m3 + m4) g
    tau3 = normal_form(dynamics.tau[2].xreplace(paper_assumptions()).xreplace(STATIC), robot)
    assert sp.expand(-tau3 - (m3 + m4) * g) == 0


def test_tau3_is_the_contract_closed_form(robot, dynamics):
    s = {v.name: v for v in robot.parameters}
    d3dd, d3d = robot.qdd[2], robot.qd[2]
    expected = (s["m3"] + s["m4"]) * (d3dd - g) + s["Ia3"] * d3dd + s["fv3"] * d3d + s["fc3"] * sp.sign(d3d)
    assert sp.expand(dynamics.tau[2] - expected) == 0


def test_closed_forms_in_the_paper_groupings(robot, derived):
    forms = closed_forms(robot, derived)
    assert {m1, x, y, Lambda} <= forms["Gamma1"].free_symbols
    assert not forms["Gamma1"].free_symbols & {paper.m2, m3, m4}
    assert forms["F3"].free_symbols == {g, m_eff, paper.d3dd}
    for name, form in forms.items():
        assert sp.expand(form.xreplace(paper.GROUPS) - derived[name][0]) == 0, name


CORRECTED = {
    # label: (hand-corrected form, substitution under which it holds)
    "p_2^*": ([l2 * C12, l2 * S12, -d2], {}),
    "R_0^4 vdot_4": ([l1 * t1dd * S24 - l1 * t1d ** 2 * C24 - l2 * (w ** 2 * C4 - a * S4),
                      l1 * t1dd * C24 + l1 * t1d ** 2 * S24 + l2 * (w ** 2 * S4 + a * C4), g], STATIC),
    "R_0^3 n_3": ((d3 * (m3 + m4) - m3 * l3 / 2) * sp.Matrix(
        [l1 * t1dd * C2 + l1 * t1d ** 2 * S2 + l2 * a, -l1 * t1dd * S2 + l1 * t1d ** 2 * C2 + l2 * w ** 2, 0]), {}),
    "R_0^1 n_1": ([paper.Omega * (l1 * t1dd + l2 * a * C2 - l2 * w ** 2 * S2) + l2 * g * y * S2,
                   paper.Omega * (l1 * t1d ** 2 + l2 * a * S2 + l2 * w ** 2 * C2) - g * (l1 * (x + m1 / 2) + l2 * y * C2),
                   (l1 ** 2 * (x + m1 / 3) + l2 ** 2 * Lambda + 2 * l1 * l2 * C2 * y) * t1dd
                   + (l2 ** 2 * Lambda + l1 * l2 * C2 * y) * t2dd - l1 * l2 * S2 * y * t2d * (2 * t1d + t2d)], STATIC),
    "Gamma_1": ([(l1 ** 2 * (x + m1 / 3) + l2 ** 2 * Lambda + 2 * l1 * l2 * C2 * y) * t1dd
                 + (l2 ** 2 * Lambda + l1 * l2 * C2 * y) * t2dd - l1 * l2 * S2 * y * t2d * (2 * t1d + t2d)], {}),
}


@pytest.fixture(scope="module")
def entries(robot, derived, ik):
    return {e.label: e for e in errata(robot, derived, ik)}


def test_errata_names_exactly_the_misprints(entries):
    misprints = {label for label, e in entries.items() if e.status == MISPRINT}
    assert misprints == set(CORRECTED) | {"tan theta2"}
    assert entries["theta4"].status == OMITTED
    assert all(entries[label].note for label in misprints)


@pytest.mark.parametrize("label", sorted(CORRECTED))
def test_each_misprint_is_confirmed_by_its_correction(robot, entries, label):
    corrected, holds_under = CORRECTED[label]
    e = entries[label]
    assert not _matches(robot, e.printed, e.derived), "the printed form must differ"
    assert _matches(robot, corrected, e.derived, holds_under)


def test_static_only_entries_hold_when_d3_does_not_accelerate(robot, entries):
    static = [e for e in entries.values() if e.status == STATIC_ONLY]
    assert {e.label for e in static} >= {"R_0^3 vdot_3", "R_0^3 f_3", "F_3", "R_0^2 n_2"}
    for e in static:
        assert _matches(robot, e.printed, e.derived, STATIC)
        assert "d3dd" in e.note


def test_gamma1_misprint_is_theta2_dd_for_theta2_d(entries):
    difference = entries["Gamma_1"].difference[0]
    expected = paper.expand_abbreviations(-l1 * l2 * S2 * y * t2d * (t2dd - t2d)).xreplace({sp.sin(paper.q2): S2})
    assert sp.expand(difference - expected) == 0


def test_printed_inverse_kinematics(entries):
    assert entries["C2"].status == MATCHES
    assert entries["tan theta1"].status == MATCHES
    assert entries["d3"].status == MATCHES
    assert entries["tan theta2"].status == MISPRINT


def test_paper_claims(robot, dynamics):
    verdicts = {c["claim"]: c["holds"] for c in claims(robot, dynamics)}
    assert verdicts == {
        "the torques are independent of the angular positions": False,
        "there is no coupling between the second and third link": True,
        "the mass of link 4 can be added to that of link 3": True,
        "no torque drives link 3, a force F3 = (m3 + m4) g does": True,
    }


def test_f3_claim_is_computed_from_the_joint_forces(robot, dynamics):
    # a static force on link 3 that is not its weight (here, twice the weight) must refute the claim
    tau = dynamics.recursion.tau.copy()
    tau[2] = tau[2] - (m3 + m4) * g
    wrong = dataclasses.replace(dynamics, recursion=dataclasses.replace(dynamics.recursion, tau=tau))
    verdicts = {c["claim"]: c["holds"] for c in claims(robot, wrong)}
    assert verdicts["no torque drives link 3, a force F3 = (m3 + m4) g does"] is False
