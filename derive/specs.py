"""Function specs: what each generated function takes and returns, as sympy expressions, and the
one CSE pass per function over all of its outputs.

Expressions for code come from the recursion run without normal forms (its structure is already a
good evaluation order; expanding would multiply the operation count), except for small kinematic
results, whose normal forms are compact.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import sympy as sp

from derive import customized
from derive.dynamics import barycentric_robot, rnea
from derive.kinematics import arm_matrix, geometric_jacobian, link_transforms, origin
from derive.model import Robot
from derive.placement import is_right_angled
from derive.simplification import (distribute_constants, factor_common, gauss_products, hoist_constants, normal_form,
                                   operation_counts, scaled_trig, trig_pairs, trig_symbols)


@dataclass(frozen=True)
class Argument:
    """An input array: its name, the symbols of its entries in order, and what it is."""

    name: str
    symbols: tuple
    doc: str


@dataclass(frozen=True)
class Output:
    """An output array: its name, its value (a matrix; a column for vectors) and what it is."""

    name: str
    value: sp.Matrix
    doc: str


@dataclass(frozen=True)
class FunctionSpec:
    """One generated function: name (without the robot prefix), summary, inputs besides the
    parameter vector, and outputs. The parameter vector is the robot's `p` unless `vector` names
    another one (its entries `vector_symbols`), such as the grouped parameters `beta`."""

    name: str
    doc: str
    inputs: tuple
    outputs: tuple
    vector: str = "p"
    vector_symbols: tuple = ()
    alternatives: tuple = ()  # other output tuples with the same values (other recursion variants)


@dataclass(frozen=True)
class Program:
    """A spec after CSE: the trigonometric inputs it needs (symbol, function, joint variable), the
    entries of its parameter vector it reads (as (index, symbol), in vector order), temporaries
    (symbol, expr) in evaluation order, and each output's entries (row-major) in terms of them."""

    spec: FunctionSpec
    trig: tuple
    parameters: tuple
    temporaries: tuple
    outputs: tuple

    @property
    def used_symbols(self) -> set:
        """Every symbol the function reads: inputs, parameters, trig symbols' joint variables, temporaries."""
        return set().union(*(sp.sympify(e).free_symbols for _, es in self.outputs for e in es),
                           *(e.free_symbols for _, e in self.temporaries), *(q.free_symbols for _, _, q in self.trig))

    @property
    def unused_inputs(self) -> tuple:
        """Names of inputs the outputs do not depend on (C must say so to compile warning-free)."""
        used = self.used_symbols
        return tuple(a.name for a in self.spec.inputs if not used & set(a.symbols))


def _args(robot: Robot) -> dict:
    return {
        "q": Argument("q", robot.q, "joint positions (rad for revolute joints, m for prismatic)"),
        "qd": Argument("qd", robot.qd, "joint velocities (rad/s, m/s)"),
        "qdd": Argument("qdd", robot.qdd, "joint accelerations (rad/s^2, m/s^2)"),
    }


def wrists(robot: Robot) -> frozenset:
    """Links (0-based) whose frame origin coincides with the previous one (zero DH offset): their
    loads are cheaper in the previous frame (see `rnea`'s parent_frame)."""
    return frozenset(i for i, a in enumerate(link_transforms(robot))
                     if all(normal_form(x, robot) == 0 for x in origin(a)))


def function_specs(robot: Robot) -> tuple:
    """The generated functions of the contract (and a few more) for `robot`."""
    a = _args(robot)
    n = robot.n
    zeros = [0] * n
    wrist = wrists(robot)

    def raw(v):  # no per-step simplification: CSE does the sharing
        return v

    def dynamic(name, doc, inputs, output, doc_out, build):
        # the recursion with wrists in their parent frame, and without: cse_program keeps the cheaper
        if not expanded_pays(robot):  # only the customized recursion (cse_program) builds these
            shape = (n, n) if name == "mass_matrix" else (n, 1)
            return FunctionSpec(name, doc, inputs, (Output(output, sp.zeros(*shape), doc_out),))
        variants = [(Output(output, build(lambda **kw: rnea(robot, keep=raw, parent_frame=pf, **kw).tau), doc_out),)
                    for pf in ((wrist, frozenset()) if wrist else (frozenset(),))]
        return FunctionSpec(name, doc, inputs, variants[0], alternatives=tuple(variants[1:]))
    expanded = expanded_pays(robot)  # else placeholders of the right shape: cse_program builds them
    return (
        FunctionSpec("forward_kinematics", "Arm matrix T = A_1 ... A_n: tool pose in the base frame.", (a["q"],),
                     (Output("T", arm_matrix(robot) if expanded else sp.zeros(4, 4),
                             "4x4 homogeneous transform, row-major"),)),
        FunctionSpec("jacobian", "Geometric Jacobian of the tool-frame origin in the base frame.", (a["q"],),
                     (Output("J", geometric_jacobian(robot) if expanded else sp.zeros(6, n),
                             f"6x{n}: rows vx, vy, vz, wx, wy, wz; row-major"),)),
        dynamic("inverse_dynamics", "Joint forces tau = M(q) qdd + c(q, qd) + g(q) + friction(qd).",
                (a["q"], a["qd"], a["qdd"]), "tau", "generalized forces (N m, N)", lambda rec: rec()),
        dynamic("mass_matrix", "Joint-space mass matrix M(q), armature included.", (a["q"],), "M",
                f"{n}x{n} symmetric, row-major", lambda rec: _mass_matrix_by_columns(robot, rec)),
        dynamic("nonlinear_effects", "Bias forces h = c(q, qd) + g(q) + friction(qd) = tau at qdd = 0.",
                (a["q"], a["qd"]), "h", "N m, N", lambda rec: rec(qdd=zeros)),
        dynamic("gravity", "Gravity forces g(q) = tau(q, 0, 0) without friction.", (a["q"],), "tau_g", "N m, N",
                lambda rec: rec(qd=zeros, qdd=zeros, friction=False)),
    )


def _mass_matrix_by_columns(robot: Robot, recursion) -> sp.Matrix:
    # column j is the recursion at rest with qdd = e_j and no gravity (the armature enters through
    # the friction-and-armature term); the upper triangle mirrors the lower one, which is cheaper
    # to evaluate than the expanded closed form
    n = robot.n
    columns = [recursion(qd=[0] * n, qdd=[int(k == j) for k in range(n)], gravity=False) for j in range(n)]
    return sp.Matrix(n, n, lambda i, j: columns[min(i, j)][max(i, j)])


THOROUGH_JOINTS = 4  # up to this many joints, CSE also tries its slower 'basic' pre-optimizations


def expanded_pays(robot: Robot) -> bool:
    """Whether the expanded derivation (whole recursion trees, one CSE) is worth trying beside the
    customized recursion: on small chains with right angles only, where it is quick and sometimes
    cheaper (the SCARA). Elsewhere its cost in time grows exponentially, and so does its code."""
    chain = customized.customizable_chain(robot)
    return chain is None or (robot.n <= THOROUGH_JOINTS and is_right_angled(chain))


def _customized_programs(spec: FunctionSpec, robot: Robot) -> list:
    # the customized recursion's candidates for the dynamics functions, as Programs
    chain = customized.customizable_chain(robot)
    if chain is None:
        return []
    programs = []
    for temporaries, reduced in customized.function_candidates(spec.name, robot, chain):
        value = spec.outputs[0].value
        output = dataclasses.replace(spec.outputs[0], value=sp.Matrix(value.rows, value.cols, reduced))
        variant = dataclasses.replace(spec, outputs=(output,), alternatives=())
        programs.append(_program(variant, robot, temporaries, reduced))
    return programs


def cse_program(spec: FunctionSpec, robot: Robot) -> Program:
    """One CSE over all of the spec's outputs (temporaries _tmp0, _tmp1, ...), then common factors
    pulled out of every sum (`factor_common`), which CSE alone does not do. For small robots sympy's
    CSE runs with and without its 'basic' pre-optimizations (each wins on some functions) and the
    cheaper result is kept; for larger ones 'basic' costs minutes and is skipped."""
    candidates = []
    old_path = not (spec.name in customized.ENGINE_FUNCTIONS and not expanded_pays(robot))
    for outputs in (spec.outputs, *spec.alternatives) if old_path else ():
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
    if spec.name in customized.ENGINE_FUNCTIONS:  # after the expanded ones: a tie keeps those
        candidates += [(_cost(p), len(candidates) + k, p) for k, p in enumerate(_customized_programs(spec, robot))]
    return min(candidates, key=lambda c: c[:2])[2]


def _live(temporaries, reduced) -> list:
    # factoring can cancel terms (a x - a x), leaving temporaries nothing reads: drop them
    needed = set().union(*(e.free_symbols for e in reduced))
    live = []
    for t, e in reversed(temporaries):
        if t in needed:
            live.append((t, e))
            needed |= e.free_symbols
    return live[::-1]


def _renumbered(temporaries, reduced) -> tuple:
    # temporaries named _tmp0, _tmp1, ... in evaluation order, whichever passes made or dropped them
    table = {t: sp.Symbol(f"_tmp{k}") for k, (t, _) in enumerate(temporaries)}
    return [(table[t], e.xreplace(table)) for t, e in temporaries], [sp.sympify(e).xreplace(table) for e in reduced]


def _power_bases(temporaries, reduced) -> tuple:
    # (a + b)**2 prints as (a + b)*(a + b): C compilers share the base, Python would add twice
    table, out = {}, []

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
    temporaries, reduced = _renumbered(*_power_bases(_live(temporaries, reduced), reduced))
    used = set().union(*(e.free_symbols for e in reduced), *(e.free_symbols for _, e in temporaries))
    trig = tuple((sym, fn, q) for q, c, s in trig_pairs(robot) for sym, fn in ((c, "cos"), (s, "sin")) if sym in used)
    vector = spec.vector_symbols or robot.parameters
    parameters = tuple((k, p) for k, p in enumerate(vector) if p in used)
    outputs, k = [], 0
    for out in spec.outputs:
        size = out.value.rows * out.value.cols
        outputs.append((out, tuple(reduced[k:k + size])))
        k += size
    return Program(spec, trig, parameters, tuple(temporaries), tuple(outputs))


def grouped_inverse_dynamics(robot: Robot) -> tuple:
    """Inverse dynamics split into a once-per-parameter-set part and a per-call part.

    Every subexpression of parameters alone, found before and after CSE, is hoisted into the
    grouped vector beta, and so is every parameter the per-call part still reads. The recursion
    runs both in the robot's own parameters and in barycentric ones (first moments and inertias
    about the link origins, in which it is linear and usually cheaper when they are symbols); the
    cheaper per-call part is kept. Returns (base_parameters: p -> beta, inverse_dynamics_grouped:
    beta, q, qd, qdd -> tau).
    """
    bary, definitions = barycentric_robot(robot)
    frames = (wrists(robot), frozenset()) if wrists(robot) else (frozenset(),)
    variants = [(model, barycentric, defs, prefactor, pf)
                for model, barycentric, defs in ((robot, False, {}), (bary, True, definitions))
                for prefactor in (False, True) for pf in frames]
    if not expanded_pays(robot):
        variants = []
    elif robot.n > THOROUGH_JOINTS:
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
    groups, names = [], {}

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
    recursion = rnea(model, keep=lambda v: v, barycentric=barycentric, parent_frame=parent_frame).tau
    tau = [factor_common(e) if prefactor else e for e in recursion]
    tau, first = hoist_constants(tau, constants, prefix="_g")
    temporaries, reduced = sp.cse(tau, symbols=sp.numbered_symbols("_tmp"), order="canonical")
    grouped = constants | {g for g, _ in first}
    exprs, second = min((_factored(temporaries, reduced, grouped, eager) for eager in (False, True)),
                        key=lambda c: _cost_of_exprs(robot, c[0], len(temporaries)))
    temporaries, exprs, third = _fewer_multiplications(robot, temporaries, exprs, grouped | {g for g, _ in first + second})
    return _grouped_programs(robot, temporaries, exprs, constants, dict(first + second + third), definitions)


def _grouped_programs(robot, temporaries, exprs, constants, groups, definitions) -> tuple:
    # (base_parameters, inverse_dynamics_grouped) from the per-call assignments and outputs (exprs:
    # the temporaries' values, then the outputs) and the groups they read
    used = set().union(*(e.free_symbols for e in exprs))
    kept = [g for g in groups if g in used] + sorted(used & constants, key=lambda p: p.name)
    beta = [sp.Symbol(f"beta{k}", real=True) for k in range(len(kept))]
    rename = dict(zip(kept, beta))
    exprs = [e.xreplace(rename) for e in exprs]
    values = [_in_parameters(g, groups, definitions) for g in kept]

    a, n = _args(robot), len(temporaries)
    per_call = FunctionSpec(
        "inverse_dynamics_grouped", "Joint forces tau from the grouped parameters beta = base_parameters(p): the "
        "per-call part of inverse_dynamics.", (a["q"], a["qd"], a["qdd"]),
        (Output("tau", sp.Matrix(exprs[n:]), "generalized forces (N m, N)"),), vector="beta", vector_symbols=tuple(beta))
    once = FunctionSpec("base_parameters", "Grouped parameters beta of inverse_dynamics_grouped, computed once per "
                        "parameter set.", (), (Output("beta", sp.Matrix(values), f"{len(beta)} grouped parameters"),))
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


def operation_count(program: Program) -> dict:
    """Floating-point operations of a generated function as printed (see
    `derive.simplification.operation_counts`), its sin/cos calls included."""
    exprs = [e for _, e in program.temporaries] + [e for _, es in program.outputs for e in es]
    return operation_counts(exprs + [sp.Function(fn)(q) for _, fn, q in program.trig])
