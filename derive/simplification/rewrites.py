"""Rewrites for code: straight-line programs made cheaper without changing their values.

Common factors pulled out of sums, constants distributed and hoisted into once-per-parameter-set
groups, complex products with a constant side in three multiplications (Gauss), scale factors
folded into C_i, S_i. Each rewrite is kept only where `derive.simplification.cost` says it saves.
"""
from __future__ import annotations

import itertools
from collections.abc import Iterable
from functools import lru_cache

import sympy as sp

from derive.simplification.cost import operation_counts


@lru_cache(maxsize=65536)
def factor_common(expr: sp.Expr) -> sp.Expr:
    """Pull common factors out of sums, greedily and recursively: a*x + b*x + c -> (a + b)*x + c.

    For generated code, not for people: each extraction of a factor shared by k terms saves k - 1
    multiplications, and the rewrite is an exact identity. Ties are broken by sympy's sort key so
    the result does not depend on hashing. Cached: raw recursion trees share their subtrees.
    """
    if expr.is_Atom or not expr.args:
        return expr
    expr = expr.func(*[factor_common(a) for a in expr.args])
    if not expr.is_Add:
        return expr
    terms = list(expr.args)
    while len(terms) > 1:
        best = _most_shared_factor(terms)
        if best is None:
            break
        inner, rest = [], []
        for term in terms:
            factors = list(sp.Mul.make_args(term))
            if best in factors:
                factors.remove(best)
                inner.append(sp.Mul(*factors))
            else:
                rest.append(term)
        terms = rest + [best * factor_common(sp.Add(*inner))]
    return sp.Add(*terms)


def _most_shared_factor(terms):
    counts = {}
    for term in terms:
        for factor in set(sp.Mul.make_args(term)):
            if not factor.is_number:
                counts[factor] = counts.get(factor, 0) + 1
    shared = [f for f, k in counts.items() if k >= 2]
    return max(shared, key=lambda f: (counts[f], sp.default_sort_key(f))) if shared else None


def distribute_constants(expr: sp.Expr, constants: set, eager: bool = False) -> sp.Expr:
    """c (a + x) -> c a + c x where c and a depend on `constants` only: exposes the product c a,
    a constant, to `hoist_constants` (and x's coefficient to merging with others). `eager` also
    distributes c over sums whose terms merely have a constant factor (c (b y + z) -> c b y + c z),
    so that c b becomes one constant; `factor_common` then takes c out of the rest again."""
    if expr.is_Atom:
        return expr
    expr = expr.func(*[distribute_constants(a, constants, eager) for a in expr.args])

    def exposes(term):
        return term.free_symbols <= constants or eager and any(f.free_symbols <= constants
                                                               for f in sp.Mul.make_args(term))

    if expr.is_Mul and any(f.free_symbols <= constants for f in expr.args):
        for factor in expr.args:
            if factor.is_Add and any(exposes(t) for t in factor.args):
                rest = sp.Mul(*[f for f in expr.args if f is not factor])
                return sp.Add(*[rest * t for t in factor.args])
    return expr


def hoist_constants(exprs: Iterable[sp.Expr], constants: set, prefix: str = "beta") -> tuple:
    """Replace every subexpression that depends on `constants` only by a new symbol beta0, beta1, ...
    (in order of first appearance), including the constant part of a sum or product with other
    terms (c1 c2 x -> beta0 x); returns (new exprs, [(symbol, expr)]). Parameter-only
    subexpressions can then be computed once per parameter set instead of per call."""
    table: dict[sp.Expr, sp.Symbol] = {}
    seen: dict[sp.Expr, sp.Expr] = {}

    def hoisted(e):
        if e not in table and -e in table:  # -x and x: one constant, not two
            return -table[-e]
        if e not in table:
            table[e] = sp.Symbol(f"{prefix}{len(table)}", real=True)
        return table[e]

    def constant(e):
        return bool(e.free_symbols) and e.free_symbols <= constants

    def visit(e):
        if e in seen:  # raw recursion trees share their subtrees: visit each once
            return seen[e]
        if e.is_Atom or (e.could_extract_minus_sign() and (-e).is_Atom):
            out = e
        elif constant(e):
            out = hoisted(e)
        else:
            args = [visit(a) for a in e.args]
            fixed = [a for a in e.args if constant(a)]
            if (e.is_Add or e.is_Mul) and len(fixed) >= 2:
                # the constant part of a sum or product with other terms: one hoisted constant
                part = e.func(*fixed)
                out = e.func(hoisted(part), *[visit(a) for a in e.args if not constant(a)])
            else:
                out = e.func(*args)
        seen[e] = out
        return out

    out = [visit(sp.sympify(e)) for e in exprs]
    return out, [(s, e) for e, s in table.items()]


def gauss_products(assignments: list[tuple], constants: set) -> list:
    """Rotate-and-scale pairs in 3 multiplications instead of 4 (Gauss's complex product).

    A pair of sums holding s1 a c + s2 b d and s3 a d + s4 b c with s1 s2 s3 s4 = -1 is the real and
    imaginary part of a complex product (a + i b)(c + i d), up to conjugation and sign: a planar
    rotation, or a first moment turned by a joint angle. With k1 = c (a - s b), k2 = a (d - c) and
    k3 = b (c + d), where s = s1 s2, the pair is s1 (k1 + s k3) and s3 (k1 + k2). Only pairs whose
    side (c, d) depends on `constants` alone are rewritten: its two sums are then computed once per
    parameter set, so each rewrite trades one multiplication per call for one addition.

    `assignments` is a list of (symbol or None, expr) in evaluation order; each rewrite inserts
    its k1, k2, k3 (symbols _k0, _k1, ...) before the first assignment that reads the pair.
    """
    assignments = list(assignments)
    names = (sp.Symbol(f"_k{i}", real=True) for i in itertools.count())
    while True:
        # a rewrite that would cost more than it saves (nested sums, signs) is not taken
        candidates = (_rewrite_pair(assignments, m, names) for m in _complex_pairs(assignments, constants))
        better = next((c for c in candidates if _saves(c, assignments, constants, extra_adds=1)), None)
        if better is None:
            return assignments
        assignments = better


def _saves(new, old, constants, extra_adds: int) -> bool:
    # fewer multiplications per call, and at most `extra_adds` more additions per multiplication saved
    n = operation_counts([e for _, e in new], constants)
    o = operation_counts([e for _, e in old], constants)
    saved = o["mul"] - n["mul"]
    return saved > 0 and n["add"] - o["add"] <= extra_adds * saved


def _bilinear_terms(add, constants):
    # {frozenset((x, y)): (sign, term)} for the terms of `add` that are +-x*y, the constant
    # factors of a term taken together as one factor
    terms = {}
    for term in add.args:
        coeff, rest = term.as_coeff_Mul()
        if coeff not in (1, -1):
            continue
        factors = sp.Mul.make_args(rest)
        fixed = [f for f in factors if f.free_symbols <= constants]
        varying = [f for f in factors if not f.free_symbols <= constants]
        pair = varying + ([sp.Mul(*fixed)] if fixed else [])
        if len(pair) == 2 and pair[0] != pair[1] and not any(f.is_number for f in pair):
            terms[frozenset(pair)] = (int(coeff), term)
    return terms


def _complex_pairs(assignments, constants):
    # every pair of sums that holds a complex product with a constant side, in a deterministic order
    adds = []
    for _, expr in assignments:
        for node in sp.preorder_traversal(expr):
            if node.is_Add and node not in adds:
                adds.append(node)
    terms = [_bilinear_terms(a, constants) for a in adds]
    for i, first in enumerate(terms):
        keys = sorted(first, key=lambda k: sp.default_sort_key(sp.Mul(*k)))
        for u, v in ((u, v) for n, u in enumerate(keys) for v in keys[n + 1:] if not u & v):
            for j, second in enumerate(terms):
                match = i != j and _roles(u, v, first, second, constants)
                if match:
                    yield (adds[i], adds[j]) + match


def _roles(u, v, first, second, constants):
    # u = {a, c}, v = {b, d} in the first sum; {a, d}, {b, c} must be in the second, c and d constant
    for x in sorted(u, key=sp.default_sort_key):
        (y,) = u - {x}
        for w in sorted(v, key=sp.default_sort_key):
            (z,) = v - {w}
            a, c, b, d = x, y, w, z
            if not (c.free_symbols <= constants and d.free_symbols <= constants):
                continue
            ad, bc = frozenset((a, d)), frozenset((b, c))
            if ad in second and bc in second and first[u][0] * first[v][0] * second[ad][0] * second[bc][0] == -1:
                return (a, b, c, d, first[u], first[v], second[ad], second[bc])
    return None


def _rewrite_pair(assignments, match, names):
    first, second, a, b, c, d, (s1, ac), (s2, bd), (s3, ad), (_, bc) = match
    s = s1 * s2
    (k1, e1, u1), (k2, e2, u2), (k3, e3, u3) = [_signed_product(next(names), x, y) for x, y in
                                                ((c, a - s * b), (a, d - c), (b, c + d))]
    table = {first: first - ac - bd + s1 * (u1 * k1 + s * u3 * k3),
             second: second - ad - bc + s3 * (u1 * k1 + u2 * k2)}
    return _replaced(assignments, table, [(k1, e1), (k2, e2), (k3, e3)])


def _replaced(assignments, table: dict, definitions: list) -> list:
    # the assignments with `table` applied, and the new temporaries defined just before the first
    # assignment that reads one (every symbol they read is defined by then: it occurs there too)
    out, placed = [], False
    for target, expr in assignments:
        rewritten = expr.xreplace(table)
        if not placed and rewritten != expr:
            out += definitions
            placed = True
        out.append((target, rewritten))
    return out


def _signed_product(name, factor, total):
    # (name, value, sign) with name * sign = factor * total and no negation in value: a factor or
    # sum that would print with a leading minus is turned around and its sign carried to its uses
    sign = 1
    if factor.could_extract_minus_sign():
        factor, sign = -factor, -sign
    if total.could_extract_minus_sign():
        total, sign = -total, -sign
    return name, factor * total, sign


def scaled_trig(assignments: list[tuple], trig: set, constants: frozenset = frozenset()) -> list:
    """k (C x + S y) -> (k C) x + (k S) y wherever one factor k scales several sums in C_i, S_i.

    Hand derivations write l1 C2 and l1 S2 for the same reason: when k multiplies m sums whose terms
    each hold one trigonometric symbol, taking the t distinct products k C_i, k S_i once costs t
    multiplications and saves m. Rewrites the factor with the largest saving first, while any saves.
    `assignments` as for `gauss_products`; the products are inserted as _c0, _c1, ... A rewrite
    is kept only if it saves multiplications without adding additions (`constants` as there).
    """
    assignments = list(assignments)
    names = (sp.Symbol(f"_c{i}", real=True) for i in itertools.count())
    while (best := _best_scale(assignments, trig)) is not None:
        rewritten = _rewrite_scale(assignments, *best, names)
        if not _saves(rewritten, assignments, constants, extra_adds=0):
            return assignments
        assignments = rewritten
    return assignments


def _trig_factor(term, trig):
    # the one trigonometric symbol among the factors of `term`, and the term without it
    factors = list(sp.Mul.make_args(term))
    (x,) = [f for f in factors if f in trig]
    factors.remove(x)
    return x, sp.Mul(*factors)


def _scaled_sums(assignments, trig) -> dict:
    # {k: [k*(sum) nodes]} for the products of one symbol k and one sum whose every term holds one trig symbol
    found: dict[sp.Symbol, list[sp.Expr]] = {}
    for _, expr in assignments:
        for node in sp.preorder_traversal(expr):
            if node.is_Mul and len(node.args) == 2 and any(a.is_Add for a in node.args):
                k, total = sorted(node.args, key=lambda a: a.is_Add)
                if k.is_Symbol and all(len(trig & set(sp.Mul.make_args(t))) == 1 for t in total.args):
                    nodes = found.setdefault(k, [])
                    if node not in nodes:
                        nodes.append(node)
    return found


def _best_scale(assignments, trig) -> tuple[sp.Symbol, list, list] | None:
    # (k, nodes, used) of the factor whose rewrite saves the most multiplications, None if none saves
    best = None
    for k, nodes in sorted(_scaled_sums(assignments, trig).items(), key=lambda kv: kv[0].name):
        used = sorted({_trig_factor(t, trig)[0] for n in nodes for a in n.args if a.is_Add for t in a.args}, key=str)
        saving = len(nodes) - len(used)
        if saving > 0 and (best is None or saving > best[0]):
            best = (saving, k, nodes, used)
    return None if best is None else best[1:]


def _rewrite_scale(assignments, k, nodes, used, names):
    products = {x: next(names) for x in used}
    table = {}
    for node in nodes:
        (total,) = [a for a in node.args if a.is_Add]
        table[node] = sp.Add(*[products[x] * rest for x, rest in (_trig_factor(t, set(used)) for t in total.args)])
    return _replaced(assignments, table, [(products[x], k * x) for x in used])


def drop_dead(assignments, outputs) -> list:
    """The assignments (symbol, expr) that `outputs` read, directly or through one another, in their
    order: dead code elimination, after a rewrite or a factoring has cancelled a reader."""
    needed = set().union(*(sp.sympify(e).free_symbols for e in outputs))
    live = []
    for s, e in reversed(assignments):
        if s in needed:
            live.append((s, e))
            needed |= e.free_symbols
    return live[::-1]
