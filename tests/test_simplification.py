"""The code-size passes of derive.simplification: each must be an exact identity (checked by
evaluating both programs at random points, not by the passes' own algebra) and must save what
its docstring promises."""
import random

import sympy as sp

from derive.ir import FunctionSpec, Output, Program, operation_count
from derive.simplification import gauss_products, hoist_constants, scaled_trig

C, S, x, y, u, w, k = sp.symbols("C S x y u w k", real=True)
mx, my = sp.symbols("mx my", real=True)  # constants: a first moment


def values(assignments, point: dict) -> list:
    """The outputs (target None) of a straight-line program, evaluated numerically."""
    env, out = dict(point), []
    for target, expr in assignments:
        value = float(expr.xreplace(env))
        if target is None:
            out.append(value)
        else:
            env[target] = value
    return out


def multiplications(assignments) -> int:
    exprs = [e for _, e in assignments]
    spec = FunctionSpec("f", "", (), (Output("o", sp.Matrix(exprs), ""),))
    return operation_count(Program(spec, (), (), (), ((spec.outputs[0], tuple(exprs)),)))["mul"]


def agree(before, after, symbols, trials=20):
    rng = random.Random(3)
    for _ in range(trials):
        point = {s: rng.uniform(-2, 2) for s in symbols}
        assert max(abs(a - b) for a, b in zip(values(before, point), values(after, point))) < 1e-12


def test_operation_count_counts_a_subtraction_once():
    assert multiplications([(None, x - y * C)]) == 1
    spec = FunctionSpec("f", "", (), (Output("o", sp.Matrix([x - y * C, -x - y, -x * y]), ""),))
    counts = operation_count(Program(spec, (), (), (), ((spec.outputs[0], (x - y * C, -x - y, -x * y)),)))
    assert counts["add"] == 1 + 2 + 1  # x - yC; -x - y (negation and subtraction); -(x y)


def test_gauss_turns_a_rotated_constant_pair_into_three_multiplications():
    # a first moment (mx, my) turned by an angle, then used in two sums
    before = [(None, C * mx - S * my + x), (None, S * mx + C * my - y)]
    after = gauss_products(before, {mx, my})
    agree(before, after, (C, S, x, y, mx, my))
    hoisted, sums = hoist_constants([e for _, e in after], {mx, my}, prefix="_s")
    per_call = [(t, e) for (t, _), e in zip(after, hoisted)]
    assert multiplications(before) == 4 and multiplications(per_call) == 3
    assert len(sums) == 2  # mx + my and my - mx, once per parameter set


def test_gauss_handles_conjugate_and_negated_pairs():
    for s1, s2, s3, s4 in ((1, 1, 1, -1), (-1, 1, 1, 1), (1, -1, -1, -1), (-1, -1, 1, -1)):
        before = [(u, x * y), (None, s1 * C * mx + s2 * S * my + u), (None, s3 * C * my + s4 * S * mx)]
        after = gauss_products(before, {mx, my})
        agree(before, after, (C, S, x, y, mx, my))
        assert multiplications(after) == multiplications(before) - 1


def test_gauss_leaves_hyperbolic_and_varying_pairs_alone():
    hyperbolic = [(None, C * mx + S * my), (None, C * my + S * mx)]  # s1 s2 s3 s4 = +1: no complex product
    varying = [(None, C * x - S * y), (None, C * y + S * x)]  # neither side is constant
    assert gauss_products(hyperbolic, {mx, my}) == hyperbolic
    assert gauss_products(varying, {mx, my}) == varying


def test_scaled_trig_folds_a_length_into_the_rotation():
    # l1 (C a + S b), l1 (S a - C b), l1 (C f + S g): 9 multiplications, 8 with l1 C and l1 S once
    a, b, f, g = sp.symbols("a b f g", real=True)
    before = [(None, k * (C * a + S * b)), (None, k * (S * a - C * b)), (None, k * (C * f + S * g) + x)]
    after = scaled_trig(before, {C, S})
    agree(before, after, (C, S, a, b, f, g, k, x))
    assert multiplications(before) == 9 and multiplications(after) == 8


def test_scaled_trig_keeps_a_factor_that_scales_one_sum():
    before = [(None, k * (C * x + S * y))]
    assert scaled_trig(before, {C, S}) == before


def test_rewrites_that_would_cost_more_are_not_taken():
    # the review's cases: a k*(sum) nested in another, a pair nested in its partner, a negated constant side
    a, b, c, d, z, p1, p2 = sp.symbols("a b c d z p1 p2", real=True)
    nested = [(None, k * (C * (k * (C * x + S * y) + w) + S * (k * (C * u + S * a) + b)))]
    assert multiplications(scaled_trig(nested, {C, S})) <= multiplications(nested)
    agree(nested, scaled_trig(nested, {C, S}), (C, S, x, y, u, w, a, b, k))
    inner = [(None, a * c + b * d + y * (a * d - b * c + z))]
    assert gauss_products(inner, {c, d}) == inner
    negated = [(None, C * (-p1 - p2) - S * my + x), (None, S * (-p1 - p2) + C * my)]
    after = gauss_products(negated, {p1, p2, my})
    assert len(after) == len(negated) + 3  # rewritten: k1, k2, k3
    agree(negated, after, (C, S, x, p1, p2, my))
    hoisted, _ = hoist_constants([e for _, e in after], {p1, p2, my}, prefix="_s")
    assert not any(e.could_extract_minus_sign() for e in hoisted[:3] if e.is_Mul)  # no bare negation per call


def test_hoisting_shares_a_constant_with_its_negation_only_when_both_occur():
    p1, p2 = sp.symbols("p1 p2", real=True)
    one, table = hoist_constants([x * (p2 - p1)], {p1, p2})
    assert not one[0].could_extract_minus_sign() and len(table) == 1
    both, table = hoist_constants([x * (p1 - p2), y * (p2 - p1)], {p1, p2})
    assert len(table) == 1 and both[1] == -both[0].subs(x, y)
