"""The lowering: each spec to its cheapest `Program`, one CSE per function over all of its
outputs. Candidates are the expanded path (small right-angled robots) and the customized
Newton-Euler engine (derive.customized), each with its variants (wrists in the parent frame, CSE
pre-optimizations); the operation count chooses. Inverse dynamics is also split into a
once-per-parameter-set part (grouped parameters beta) and a per-call part.
"""
from __future__ import annotations

import dataclasses

import sympy as sp

from derive.algorithms import customized
from derive.algorithms.dynamics import barycentric_robot, raw_tau
from derive.ir import Candidate, FunctionSpec, Output, Program, operation_count
from derive.lowering.catalogue import ENGINE, THOROUGH_JOINTS, TREE, arguments, expanded_pays, wrists
from derive.model import Robot
from derive.simplification import (
    distribute_constants,
    drop_dead,
    factor_common,
    gauss_products,
    hoist_constants,
    scaled_trig,
    trig_pairs,
    trig_symbols,
)


def _customized_programs(spec: FunctionSpec, robot: Robot) -> list:
    # the customized recursion's candidates for the dynamics functions, as Programs
    chain = customized.customizable_chain(robot)
    if chain is None:
        return []
    programs = []
    for candidate in (TREE if robot.is_tree else ENGINE)[spec.name](robot, chain):
        temporaries, reduced, method = candidate if isinstance(candidate, Candidate) else Candidate(*candidate)
        outputs, k = [], 0
        for out in spec.outputs:  # the reduced entries, output after output
            outputs.append(dataclasses.replace(out, value=sp.Matrix(out.rows, out.cols, reduced[k:k + out.size])))
            k += out.size
        variant = dataclasses.replace(spec, outputs=tuple(outputs), alternatives=())
        programs.append(dataclasses.replace(_program(variant, robot, temporaries, reduced), method=method))
    return programs


def cse_program(spec: FunctionSpec, robot: Robot) -> Program:
    """One CSE over all of the spec's outputs (temporaries _tmp0, _tmp1, ...), then common factors
    pulled out of every sum (`factor_common`), which CSE alone does not do. For small robots sympy's
    CSE runs with and without its 'basic' pre-optimizations (each wins on some functions) and the
    cheaper result is kept; for larger ones 'basic' costs minutes and is skipped."""
    candidates: list[tuple[tuple, int, Program]] = []
    # the spec's own values (the expanded path), where it has them; then the engine's candidates
    expanded = all(out.value is not None for out in spec.outputs)
    for outputs in (spec.outputs, *spec.alternatives) if expanded else ():
        variant = dataclasses.replace(spec, outputs=outputs, alternatives=())
        entries = [e for out in outputs for e in out.value]
        for optimizations in (None, "basic") if robot.n <= THOROUGH_JOINTS else (None,):
            temporaries, reduced = sp.cse(entries, symbols=sp.numbered_symbols("_tmp"), order="canonical",
                                          optimizations=optimizations)
            assignments = scaled_trig([(t, factor_common(e)) for t, e in temporaries]
                                      + [(None, factor_common(sp.sympify(e))) for e in reduced], trig_symbols(robot))
            program = _program(variant, robot, [a for a in assignments if a[0] is not None],
                               [e for t, e in assignments if t is None])
            candidates.append((_cost(program), len(candidates), program))
    if spec.name in (TREE if robot.is_tree else ENGINE):  # after the expanded ones: a tie keeps those
        candidates += [(_cost(p), len(candidates) + k, p) for k, p in enumerate(_customized_programs(spec, robot))]
    return min(candidates, key=lambda c: c[:2])[2]


def cholesky_counts(n: int, solves: int = 1) -> dict:
    """Operations of the code templates' Cholesky path besides M and h: tau - h, M = L L^T (and n
    square roots, not counted), then `solves` pairs of triangular solves."""
    factor = sum(j * (n - j) for j in range(n))
    solve = n * (n - 1)
    return {"mul": factor + solves * solve, "add": factor + solves * solve + n,
            "div": n * (n - 1) // 2 + solves * 2 * n}


def cheapest_forward_dynamics(programs: list, robot: Robot) -> list:
    """`programs` without the forward_dynamics and forward_dynamics_derivatives kernels that cost
    more than the templates' Cholesky path over the generated mass_matrix and nonlinear_effects
    (for the derivatives, inverse_dynamics_derivatives and 3n more pairs of solves), which the
    templates then use instead: the cheapest method per robot, by the lowering's count."""
    named = {p.spec.name: p for p in programs}
    if "mass_matrix" not in named or "nonlinear_effects" not in named:
        return programs
    base = [operation_count(named[k]) for k in ("mass_matrix", "nonlinear_effects")]
    paths = {"forward_dynamics": (base, 1), "forward_dynamics_derivatives": (
        base + [operation_count(named["inverse_dynamics_derivatives"])] if "inverse_dynamics_derivatives" in named
        else [], 1 + 3 * robot.n)}
    dropped = set()
    for name, (parts, solves) in paths.items():
        if name in named and parts:
            total = {k: sum(c.get(k, 0) for c in parts + [cholesky_counts(robot.n, solves)]) for k in ("mul", "add", "div")}
            if (total["mul"] + total["div"], total["add"]) < _cost(named[name]):
                dropped.add(name)
    return [p for p in programs if p.spec.name not in dropped]


def _renumbered(temporaries, reduced) -> tuple:
    # temporaries named _tmp0, _tmp1, ... in evaluation order, whichever passes made or dropped them
    table = {t: sp.Symbol(f"_tmp{k}") for k, (t, _) in enumerate(temporaries)}
    return [(table[t], e.xreplace(table)) for t, e in temporaries], [sp.sympify(e).xreplace(table) for e in reduced]


def _power_bases(temporaries, reduced) -> tuple:
    # (a + b)**2 prints as (a + b)*(a + b): C compilers share the base, Python would add twice
    table: dict[sp.Expr, sp.Symbol] = {}
    out = []

    def named(e):
        for node in sp.postorder_traversal(e):  # inner bases first: an outer one may use them
            if node.is_Pow and node.exp.is_Integer and node.exp > 1 and not node.base.is_Atom and node.base not in table:
                value = node.base.xreplace(table)
                table[node.base] = sp.Symbol(f"_b{len(table)}")
                out.append((table[node.base], value))
        return e.xreplace(table)

    for t, e in temporaries:
        e = named(e)
        out.append((t, e))
    reduced = [named(sp.sympify(e)) for e in reduced]
    return out, reduced


def _program(spec, robot, temporaries, reduced) -> Program:
    temporaries, reduced = _renumbered(*_power_bases(drop_dead(temporaries, reduced), reduced))
    used = set().union(*(e.free_symbols for e in reduced), *(e.free_symbols for _, e in temporaries))
    trig = tuple((sym, fn, q) for q, c, s in trig_pairs(robot) for sym, fn in ((c, "cos"), (s, "sin")) if sym in used)
    vector = spec.vector_symbols or robot.parameters
    parameters = tuple((k, p) for k, p in enumerate(vector) if p in used)
    outputs, k = [], 0
    for out in spec.outputs:
        outputs.append((out, tuple(reduced[k:k + out.size])))
        k += out.size
    return Program(spec, trig, parameters, tuple(temporaries), tuple(outputs))


def grouped_inverse_dynamics(robot: Robot) -> tuple:
    """Inverse dynamics split into a once-per-parameter-set part and a per-call part.

    Every subexpression of parameters alone, found before and after CSE, is hoisted into the
    grouped vector beta, and so is every parameter the per-call part still reads. The recursion
    runs both in the robot's own parameters and in barycentric ones (first moments and inertias
    about the link origins, in which it is linear and usually cheaper when they are symbols); the
    cheaper per-call part is kept. Returns (grouped_parameters: p -> beta, inverse_dynamics_grouped:
    beta, q, qd, qdd -> tau).
    """
    variants: list[tuple[Robot, bool, dict, bool, frozenset]] = []
    if expanded_pays(robot):
        bary, definitions = barycentric_robot(robot)
        frames = (wrists(robot), frozenset()) if wrists(robot) else (frozenset(),)
        variants = [(model, barycentric, defs, prefactor, pf)
                    for model, barycentric, defs in ((robot, False, {}), (bary, True, definitions))
                    for prefactor in (False, True) for pf in frames]
    if robot.n > THOROUGH_JOINTS:
        # each variant costs seconds on a large robot: barycentric parameters only pay when the
        # inertial parameters are symbols, and factoring before CSE only on small robots
        symbolic = any(isinstance(link.m, sp.Symbol) for link in robot.links)
        variants = [v for v in variants if not v[3] and (not v[1] or symbolic)]
    candidates = [_grouped(robot, *variant) for variant in variants]
    chain = customized.customizable_chain(robot)
    if chain is not None:
        candidates.append(_grouped_customized(robot, chain))
    return min(candidates, key=lambda c: _cost(c[1]))


def _grouped_customized(robot, chain) -> tuple:
    # the customized recursion on regrouped barycentric parameters, each non-trivial one a group
    bodies = customized.body_variants(chain, robot)[0][1]  # regrouped barycentric
    groups: list[tuple[sp.Symbol, sp.Expr]] = []
    names: dict[sp.Expr, sp.Symbol] = {}

    def group(e):
        if e.is_number or e.is_Symbol:
            return e
        if -e in names:
            return -names[-e]
        if e not in names:
            names[e] = sp.Symbol(f"_q{len(names)}", real=True)
            groups.append((names[e], e))
        return names[e]

    bodies = tuple((group(m), h.applyfunc(group), i.applyfunc(group)) for m, h, i in bodies)
    recursion = customized.Recursion(chain, robot, barycentric=True, bodies=bodies)
    rec, tau = customized.inverse_dynamics(chain, robot, recursion)
    temporaries, reduced = customized.program_parts(rec, tau)
    constants = set(robot.parameters) | set(names.values())
    exprs, hoisted = hoist_constants([e for _, e in temporaries] + list(reduced), constants, prefix="_h")
    return _grouped_programs(robot, temporaries, exprs, set(robot.parameters), dict(groups + hoisted), {})


def _cost(program) -> tuple:
    counts = operation_count(program)
    return counts["mul"] + counts["div"], counts["add"]


def _grouped(robot, model, barycentric, definitions, prefactor, parent_frame) -> tuple:
    # prefactor: pull common factors out before CSE as well (it can expose parameter groups, or hide sharing)
    constants = set(model.parameters)
    recursion = raw_tau(model, barycentric=barycentric, parent_frame=parent_frame)
    tau = [factor_common(e) if prefactor else e for e in recursion]
    tau, first = hoist_constants(tau, constants, prefix="_g")
    temporaries, reduced = sp.cse(tau, symbols=sp.numbered_symbols("_tmp"), order="canonical")
    grouped = constants | {g for g, _ in first}
    exprs, second = min((_factored(temporaries, reduced, grouped, eager) for eager in (False, True)),
                        key=lambda c: _cost_of_exprs(robot, c[0], len(temporaries)))
    temporaries, exprs, third = _fewer_multiplications(robot, temporaries, exprs, grouped | {g for g, _ in first + second})
    return _grouped_programs(robot, temporaries, exprs, constants, dict(first + second + third), definitions)


def _grouped_programs(robot, temporaries, exprs, constants, groups, definitions) -> tuple:
    # (grouped_parameters, inverse_dynamics_grouped) from the per-call assignments and outputs (exprs:
    # the temporaries' values, then the outputs) and the groups they read
    used = set().union(*(e.free_symbols for e in exprs))
    kept = [g for g in groups if g in used] + sorted(used & constants, key=lambda p: p.name)
    beta = [sp.Symbol(f"beta{k}", real=True) for k in range(len(kept))]
    rename = dict(zip(kept, beta))
    exprs = [e.xreplace(rename) for e in exprs]
    values = [_in_parameters(g, groups, definitions) for g in kept]

    a, n = arguments(robot), len(temporaries)
    per_call = FunctionSpec(
        "inverse_dynamics_grouped", "Joint forces tau from the grouped parameters beta = grouped_parameters(p): the "
        "per-call part of inverse_dynamics.", (a["q"], a["qd"], a["qdd"]),
        (Output("tau", sp.Matrix(exprs[n:]), "generalized forces (N m, N)"),), vector="beta", vector_symbols=tuple(beta))
    once = FunctionSpec("grouped_parameters", "Grouped parameters beta of inverse_dynamics_grouped, computed once per "
                        "parameter set.", (), (Output("beta", sp.Matrix(values), f"{len(beta)} grouped parameters", ("NG",)),))
    per_call_program = _program(per_call, robot, [(t, e) for (t, _), e in zip(temporaries, exprs[:n])], exprs[n:])
    return cse_program(once, robot), per_call_program


def _factored(temporaries, reduced, grouped, eager) -> tuple:
    # after CSE: distribute constants, pull common factors out, hoist what depends on parameters only;
    # eagerly distributed products of constants are hoisted before factoring, which would undo them
    exprs = [distribute_constants(e, grouped, eager) for e in [e for _, e in temporaries] + list(reduced)]
    early = []
    if eager:
        exprs, early = hoist_constants(exprs, grouped, prefix="_e")
        grouped = grouped | {s for s, _ in early}
    exprs, late = hoist_constants([factor_common(e) for e in exprs], grouped, prefix="_h")
    return exprs, early + late


def _fewer_multiplications(robot, temporaries, exprs, constants) -> tuple:
    # complex products with a constant side in 3 multiplications (their new constant sums hoisted),
    # scale factors folded into C_i, S_i
    n = len(temporaries)
    assignments = gauss_products([(t, e) for (t, _), e in zip(temporaries, exprs[:n])] + [(None, e) for e in exprs[n:]],
                                 constants)
    assignments = scaled_trig(assignments, trig_symbols(robot), frozenset(constants))
    hoisted, sums = hoist_constants([e for _, e in assignments], constants, prefix="_s")
    temporaries = [(t, e) for (t, _), e in zip(assignments, hoisted) if t is not None]
    outputs = [e for (t, _), e in zip(assignments, hoisted) if t is None]
    return temporaries, [e for _, e in temporaries] + outputs, sums


def _cost_of_exprs(robot, exprs, n) -> tuple:
    spec = FunctionSpec("cost", "", (), (Output("x", sp.Matrix(exprs[n:]), ""),))
    return _cost(_program(spec, robot, [(sp.Symbol(f"_tmp{k}"), e) for k, e in enumerate(exprs[:n])], exprs[n:]))


def _in_parameters(symbol, groups: dict, definitions: dict):
    # a grouped symbol (or a barycentric parameter) in the robot's own parameters
    value = groups.get(symbol, symbol)
    while value.free_symbols & set(groups):
        value = value.xreplace(groups)
    return sp.expand(value.xreplace(definitions))
